// Tests of the random lattice (meshing/random_lattice.hpp): density, coordination, spacing,
// notch/slit cuts, orientation, Voronoi identities, edge flags, determinism.
#include "meshing/detail/hilbert.hpp"
#include "meshing/random_lattice.hpp"
#include "meshing/stats.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <vector>

namespace msh = tearlab::meshing;
using msh::edge::NOTCH;
using msh::edge::X0;
using msh::edge::X1;
using msh::edge::Y0;
using msh::edge::Y1;

namespace {

constexpr double kH = 1.0;

// Lattices shared by several tests (built once per test binary).
const msh::Lattice& plain_sheet() {  // 200h x 100h, no notch
  static const msh::Lattice lat = msh::make_random_lattice({200.0, 100.0}, kH, 1);
  return lat;
}
msh::SheetGeometry notch_geometry() {  // 200h x 100h, notch 30h x 4h at y = 5h
  msh::SheetGeometry g{200.0, 100.0};
  g.notch_length = 30.0;
  g.notch_width = 4.0;
  g.notch_y = 5.0;
  return g;
}
const msh::Lattice& notched_sheet() {
  static const msh::Lattice lat = msh::make_random_lattice(notch_geometry(), kH, 7);
  return lat;
}
msh::SheetGeometry slit_geometry() {  // 200h x 100h, slit of length 40h at y = 0
  msh::SheetGeometry g{200.0, 100.0};
  g.notch_length = 40.0;
  g.notch_width = 0.0;
  g.notch_y = 0.0;
  return g;
}
const msh::Lattice& slit_sheet() {
  static const msh::Lattice lat = msh::make_random_lattice(slit_geometry(), kH, 3);
  return lat;
}

double bond_length(const msh::Lattice& lat, int b) {
  const auto [i, j] = lat.bonds[static_cast<std::size_t>(b)];
  return (lat.X.col(i) - lat.X.col(j)).norm();
}

// Does the open segment p-q cross the segment {y = y0, x0 <= x < x1}?
bool crosses_horizontal(const Eigen::Vector3d& p, const Eigen::Vector3d& q, double y0, double x0, double x1) {
  if ((p.y() - y0) * (q.y() - y0) >= 0.0) return false;  // both on one side (or touching)
  const double t = (y0 - p.y()) / (q.y() - p.y());
  const double x = p.x() + t * (q.x() - p.x());
  return x >= x0 && x < x1;
}

// Does the segment p-q have a point strictly inside the open rectangle?
bool enters_rectangle(const Eigen::Vector3d& p, const Eigen::Vector3d& q, double xa, double xb, double ya,
                      double yb) {
  for (int k = 1; k < 64; ++k) {
    const Eigen::Vector3d r = p + (q - p) * (k / 64.0);
    if (r.x() > xa && r.x() < xb && r.y() > ya && r.y() < yb) return true;
  }
  return false;
}

void check_common_invariants(const msh::Lattice& lat, double area, double dmin) {
  const int n = lat.num_sites();
  ASSERT_EQ(lat.site_area.size(), static_cast<std::size_t>(n));
  ASSERT_EQ(lat.edge_flags.size(), static_cast<std::size_t>(n));
  ASSERT_EQ(lat.bond_dual_length.size(), lat.bonds.size());
  // z = 0 plane.
  EXPECT_EQ(lat.X.row(2).cwiseAbs().maxCoeff(), 0.0);
  // Bonds: i < j, sorted, unique, not longer than 3h.
  for (std::size_t b = 0; b < lat.bonds.size(); ++b) {
    ASSERT_LT(lat.bonds[b][0], lat.bonds[b][1]);
    ASSERT_GE(lat.bonds[b][0], 0);
    ASSERT_LT(lat.bonds[b][1], n);
    if (b) {
      ASSERT_LT(lat.bonds[b - 1], lat.bonds[b]);
    }
    EXPECT_LT(bond_length(lat, static_cast<int>(b)), 3.0 * kH);
  }
  // Triangles: CCW with positive area, smallest index first, and their edges are the bonds.
  std::set<std::array<int, 2>> tri_edges;
  double tri_area = 0.0;
  for (const auto& t : lat.triangles) {
    ASSERT_LT(t[0], t[1]);
    ASSERT_LT(t[0], t[2]);
    const Eigen::Vector2d a = lat.X.col(t[0]).head<2>(), b = lat.X.col(t[1]).head<2>(), c = lat.X.col(t[2]).head<2>();
    const double a2 = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    ASSERT_GT(a2, 1e-6 * kH * kH);
    tri_area += 0.5 * a2;
    for (int k = 0; k < 3; ++k) {
      const int u = t[static_cast<std::size_t>(k)], v = t[static_cast<std::size_t>((k + 1) % 3)];
      tri_edges.insert({std::min(u, v), std::max(u, v)});
    }
  }
  EXPECT_EQ(tri_edges.size(), lat.bonds.size());
  EXPECT_TRUE(std::equal(tri_edges.begin(), tri_edges.end(), lat.bonds.begin()));
  // Minimum spacing between any two sites (brute force over a cell grid of size dmin).
  {
    const double cell = dmin;
    std::map<std::pair<int, int>, std::vector<int>> cells;
    for (int i = 0; i < n; ++i)
      cells[{static_cast<int>(std::floor(lat.X(0, i) / cell)), static_cast<int>(std::floor(lat.X(1, i) / cell))}]
          .push_back(i);
    double dmin_found = 1e300;
    for (const auto& [c, list] : cells)
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy) {
          auto it = cells.find({c.first + dx, c.second + dy});
          if (it == cells.end()) continue;
          for (int i : list)
            for (int j : it->second)
              if (i < j) dmin_found = std::min(dmin_found, (lat.X.col(i) - lat.X.col(j)).norm());
        }
    EXPECT_GE(dmin_found, dmin * (1.0 - 1e-12));
  }
  // Site areas positive and summing to the material area.
  double asum = 0.0;
  for (double a : lat.site_area) {
    EXPECT_GT(a, 0.0);
    asum += a;
  }
  EXPECT_NEAR(asum, area, 1e-9 * area);
  // Voronoi facets: > 0 for interior bonds, >= 0 (to round-off) for all bonds.
  for (std::size_t b = 0; b < lat.bonds.size(); ++b) {
    const auto [i, j] = lat.bonds[b];
    const bool interior = lat.edge_flags[static_cast<std::size_t>(i)] == 0 || lat.edge_flags[static_cast<std::size_t>(j)] == 0;
    if (interior)
      EXPECT_GT(lat.bond_dual_length[b], 0.0) << "bond " << b;
    else
      EXPECT_GE(lat.bond_dual_length[b], -1e-12) << "bond " << b;
  }
  (void)tri_area;
}

}  // namespace

TEST(Hilbert, ConsecutiveIndicesAreAdjacentCells) {
  const int order = 4, n = 1 << order;
  std::vector<std::array<int, 2>> cell_of(static_cast<std::size_t>(n * n), {-1, -1});
  for (int x = 0; x < n; ++x)
    for (int y = 0; y < n; ++y) {
      const auto d = msh::detail::hilbert_index(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y), order);
      ASSERT_LT(d, static_cast<std::uint64_t>(n * n));
      ASSERT_EQ(cell_of[d][0], -1) << "index used twice";
      cell_of[d] = {x, y};
    }
  for (std::size_t d = 1; d < cell_of.size(); ++d)
    EXPECT_EQ(std::abs(cell_of[d][0] - cell_of[d - 1][0]) + std::abs(cell_of[d][1] - cell_of[d - 1][1]), 1);
}

TEST(RandomLattice, PlainSheetStatistics) {
  const msh::Lattice& lat = plain_sheet();
  const double area = 200.0 * 100.0;
  check_common_invariants(lat, area, 0.7 * kH);
  const msh::LatticeStats s = msh::lattice_stats(lat, kH);
  // Density: one site per h^2 within 2 %, in the bulk and as area / N. Boundary sites are half
  // cells, so area / N = h^2 (1 - ~0.5 N_b / N) (= 0.985 here, 600 boundary sites).
  EXPECT_NEAR(area / s.sites, 1.0, 0.02);
  EXPECT_NEAR(area / s.sites, 1.0 - 0.5 * s.boundary_sites / s.sites, 0.003);
  EXPECT_NEAR(s.site_area_mean_interior, 1.0, 0.005);
  EXPECT_NEAR(s.site_area_mean_boundary, 0.5, 0.03);
  // Six neighbours on average in the bulk.
  EXPECT_GT(s.coordination_mean_interior, 5.8);
  EXPECT_LT(s.coordination_mean_interior, 6.2);
  EXPECT_GE(s.bond_min, 0.7 * (1 - 1e-12));
  EXPECT_LT(s.bond_max, 3.0);
  EXPECT_NEAR(s.bond_mean, 1.07, 0.1);  // regular lattice of the same density: 1.075 h
  // Delaunay/Voronoi identity: sum L*dual/2 = area (no strips without a slit).
  EXPECT_NEAR(s.dual_area, area, 1e-9 * area);
  EXPECT_EQ(s.nonpositive_duals, 0u);
}

TEST(RandomLattice, EdgeFlagsMarkBoundarySites) {
  const msh::Lattice& lat = plain_sheet();
  const double L = 200.0, W = 100.0, tol = 1e-9;
  int nx0 = 0, ny1 = 0;
  for (int i = 0; i < lat.num_sites(); ++i) {
    const double x = lat.X(0, i), y = lat.X(1, i);
    const auto f = lat.edge_flags[static_cast<std::size_t>(i)];
    EXPECT_EQ((f & X0) != 0, std::abs(x) < tol) << i;
    EXPECT_EQ((f & X1) != 0, std::abs(x - L) < tol) << i;
    EXPECT_EQ((f & Y0) != 0, std::abs(y + W / 2) < tol) << i;
    EXPECT_EQ((f & Y1) != 0, std::abs(y - W / 2) < tol) << i;
    EXPECT_EQ(f & NOTCH, 0);
    // Interior sites keep the clearance of 0.5 h from the boundary.
    if (f == 0) {
      EXPECT_GE(std::min({x, L - x, y + W / 2, W / 2 - y}), 0.5 - 1e-12);
    }
    nx0 += (f & X0) != 0;
    ny1 += (f & Y1) != 0;
  }
  // Straight rows with spacing h: 101 sites on the short edge (corners included), 201 on the long.
  EXPECT_EQ(nx0, 101);
  EXPECT_EQ(ny1, 201);
  // Exactly four corner sites with two bits.
  int corners = 0;
  for (auto f : lat.edge_flags) corners += (f == (X0 | Y0)) + (f == (X0 | Y1)) + (f == (X1 | Y0)) + (f == (X1 | Y1));
  EXPECT_EQ(corners, 4);
}

TEST(RandomLattice, NotchIsCutOut) {
  const msh::SheetGeometry g = notch_geometry();
  const msh::Lattice& lat = notched_sheet();
  check_common_invariants(lat, g.area(), 0.7 * kH);
  const double ylo = g.notch_y - g.notch_width / 2, yhi = g.notch_y + g.notch_width / 2;
  // No site inside the notch, no bond through it.
  for (int i = 0; i < lat.num_sites(); ++i) {
    const double x = lat.X(0, i), y = lat.X(1, i);
    EXPECT_FALSE(x < g.notch_length - 1e-9 && y > ylo + 1e-9 && y < yhi - 1e-9) << i;
    const bool on_notch = (std::abs(y - ylo) < 1e-9 || std::abs(y - yhi) < 1e-9) && x <= g.notch_length + 1e-9;
    const bool on_tip = std::abs(x - g.notch_length) < 1e-9 && y >= ylo - 1e-9 && y <= yhi + 1e-9;
    EXPECT_EQ((lat.edge_flags[static_cast<std::size_t>(i)] & NOTCH) != 0, on_notch || on_tip) << i;
  }
  for (const auto& [i, j] : lat.bonds)
    EXPECT_FALSE(enters_rectangle(lat.X.col(i), lat.X.col(j), 0.0, g.notch_length, ylo, yhi))
        << lat.X.col(i).transpose() << " -- " << lat.X.col(j).transpose();
  const msh::LatticeStats s = msh::lattice_stats(lat, kH);
  // The notch is wider than d_min, so its faces are exact and the identity holds with A.
  EXPECT_NEAR(s.dual_area, g.area(), 1e-9 * g.area());
  EXPECT_NEAR(s.site_area_mean_interior, 1.0, 0.02);
  EXPECT_GT(s.coordination_mean_interior, 5.8);
  EXPECT_LT(s.coordination_mean_interior, 6.2);
}

TEST(RandomLattice, SlitSeparatesTheTwoSides) {
  const msh::SheetGeometry g = slit_geometry();
  const msh::Lattice& lat = slit_sheet();
  check_common_invariants(lat, g.area(), 0.7 * kH);
  // No bond crosses the slit line y = 0 at x < notch_length.
  int crossing_ahead = 0;
  for (const auto& [i, j] : lat.bonds) {
    EXPECT_FALSE(crosses_horizontal(lat.X.col(i), lat.X.col(j), 0.0, 0.0, g.notch_length));
    crossing_ahead += crosses_horizontal(lat.X.col(i), lat.X.col(j), 0.0, g.notch_length, g.length);
  }
  // ... but the material ahead of the tip is connected (about one bond per h of length).
  EXPECT_GT(crossing_ahead, static_cast<int>(g.length - g.notch_length));
  // The face rows at y = +-0.35 h carry NOTCH, the sites between them do not exist.
  int notch_sites = 0;
  for (int i = 0; i < lat.num_sites(); ++i) {
    const double x = lat.X(0, i), y = lat.X(1, i);
    if (x < g.notch_length - 1e-9) {
      EXPECT_GE(std::abs(y), 0.35 - 1e-12) << i;
    }
    notch_sites += (lat.edge_flags[static_cast<std::size_t>(i)] & NOTCH) != 0;
  }
  EXPECT_EQ(notch_sites, 2 * 41);  // two rows of 41 sites (spacing 40h/40), tip included
  // Identity with the strips: sum L*dual/2 = A - 2 s_f x_t + t x_t (s_f = t = 0.35 h).
  const msh::LatticeStats s = msh::lattice_stats(lat, kH);
  EXPECT_NEAR(s.dual_area, g.area() - 0.35 * g.notch_length, 1e-9 * g.area());
}

TEST(RandomLattice, NarrowNotchUsesStrips) {
  // A notch narrower than d_min: face rows at +-0.35 h, strips of 0.35 - 0.2 = 0.15 h.
  const msh::SheetGeometry g{80.0, 40.0, 20.0, 0.4, -3.0};
  const msh::Lattice lat = msh::make_random_lattice(g, kH, 21);
  check_common_invariants(lat, g.area(), 0.7 * kH);
  for (const auto& [i, j] : lat.bonds)
    EXPECT_FALSE(crosses_horizontal(lat.X.col(i), lat.X.col(j), g.notch_y, 0.0, g.notch_length));
  const msh::LatticeStats s = msh::lattice_stats(lat, kH);
  // sum L*dual/2 = L W - 2 s_f x_t + t x_t.
  EXPECT_NEAR(s.dual_area, 80.0 * 40.0 - 2 * 0.35 * 20.0 + 0.15 * 20.0, 1e-9 * 3200.0);
}

TEST(RandomLattice, Determinism) {
  const msh::SheetGeometry g{60.0, 30.0, 10.0, 0.0, 2.0};
  const msh::Lattice a = msh::make_random_lattice(g, kH, 42);
  const msh::Lattice b = msh::make_random_lattice(g, kH, 42);
  const msh::Lattice c = msh::make_random_lattice(g, kH, 43);
  ASSERT_EQ(a.num_sites(), b.num_sites());
  EXPECT_EQ(a.X, b.X);  // bit-identical
  EXPECT_EQ(a.bonds, b.bonds);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.site_area, b.site_area);
  EXPECT_EQ(a.bond_dual_length, b.bond_dual_length);
  EXPECT_EQ(a.edge_flags, b.edge_flags);
  const bool same_size = a.num_sites() == c.num_sites();
  EXPECT_FALSE(same_size && a.X == c.X);
  // Reproducibility across platforms rests on std::mt19937_64 being bit-exact: the standard
  // fixes its 10000th output for the default seed ([rand.predef]).
  std::mt19937_64 eng;
  eng.discard(9999);
  EXPECT_EQ(eng(), 9981545732273789042ull);
}

TEST(RandomLattice, SitesAreOrderedForLocality) {
  const msh::Lattice& lat = plain_sheet();
  // Hilbert order: consecutive sites are close (mean step well below the sheet size).
  double step = 0.0;
  for (int i = 1; i < lat.num_sites(); ++i) step += (lat.X.col(i) - lat.X.col(i - 1)).norm();
  step /= lat.num_sites() - 1;
  EXPECT_LT(step, 2.0 * kH);
  // Bonds connect sites that are close in memory on average.
  double span = 0.0;
  for (const auto& [i, j] : lat.bonds) span += j - i;
  span /= static_cast<double>(lat.bonds.size());
  EXPECT_LT(span, 0.05 * lat.num_sites());
}

TEST(RandomLattice, MinSpacingOptionAndErrors) {
  msh::LatticeOptions opt;
  opt.min_spacing = 0.78;
  const msh::Lattice lat = msh::make_random_lattice({40.0, 30.0}, kH, 5, opt);
  check_common_invariants(lat, 1200.0, 0.78 * kH);
  opt.min_spacing = 0.95;  // beyond RSA jamming at this density
  opt.max_attempts_per_site = 20;
  EXPECT_THROW(msh::make_random_lattice({20.0, 20.0}, kH, 5, opt), std::runtime_error);
  EXPECT_THROW(msh::make_random_lattice({2.0, 20.0}, kH, 5), std::invalid_argument);
  EXPECT_THROW(msh::make_random_lattice({20.0, 20.0, 5.0, 1.0, 9.0}, kH, 5), std::invalid_argument);
  EXPECT_THROW(msh::make_random_lattice({20.0, 20.0}, 0.0, 5), std::invalid_argument);
}

TEST(RandomLattice, ScalesWithH) {
  // h = 0.5 on a 50 x 25 sheet gives the same statistics in units of h as h = 1 on 100 x 50.
  const msh::Lattice lat = msh::make_random_lattice({50.0, 25.0}, 0.5, 11);
  const msh::LatticeStats s = msh::lattice_stats(lat, 0.5);
  EXPECT_NEAR(s.site_area_mean_interior, 1.0, 0.03);
  EXPECT_GE(s.bond_min, 0.7 * (1 - 1e-12));
  EXPECT_NEAR(s.total_area, 50.0 * 25.0, 1e-9 * 1250.0);
}
