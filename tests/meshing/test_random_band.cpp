// meshing::random_band_nodes and make_fem_mesh with a random band (solver.fem.band_mesh = random):
//  - the nodes keep d_min from each other and the clearance from the boundary, lie in the
//    material, and their number is rho A_usable (the triangular lattice's density at edge s);
//  - one seed gives the same nodes, another seed another set;
//  - the FEM mesh of a slit sheet with a random band is a valid mesh of the sheet (positive
//    triangles, the sheet's area, the slit cut: each slit node's faces on one side), its band has a mean edge within 5 % of the band
//    size and gmsh's own band's node count within 5 %, and two seeds give two meshes.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "meshing/fem_mesh.hpp"
#include "meshing/random_band.hpp"
#include "slit_sheet.hpp"

namespace msh = tearlab::meshing;

namespace {

msh::RandomBandOptions box(std::uint64_t seed) {
  msh::RandomBandOptions o;
  o.x_min = 0;
  o.x_max = 60;
  o.y_min = -10;
  o.y_max = 10;
  o.spacing = 2;
  o.seed = seed;
  return o;
}

const std::vector<msh::Segment2> kSlit = {{{0.0, 0.0}, {20.0, 0.0}}, {{0.0, -10.0}, {60.0, -10.0}}};

msh::TriMesh slit_sheet(bool random, std::uint64_t seed) {
  return msh::testing::slit_sheet({60, 30, 15, 4, 2, 8}, random, seed);
}
using msh::testing::signed_area;

// mean edge of the triangles whose centroid lies in |y| < 6, x > 12 (inside the band)
double band_mean_edge(const msh::TriMesh& m) {
  double sum = 0;
  int n = 0;
  for (const auto& t : m.F) {
    const Eigen::Vector3d c = (m.V.col(t[0]) + m.V.col(t[1]) + m.V.col(t[2])) / 3.0;
    if (std::abs(c.y()) >= 6 || c.x() <= 12) continue;
    for (int k = 0; k < 3; ++k) {
      sum += (m.V.col(t[static_cast<std::size_t>((k + 1) % 3)]) - m.V.col(t[static_cast<std::size_t>(k)])).norm();
      ++n;
    }
  }
  return sum / n;
}

}  // namespace

TEST(RandomBand, NodesKeepTheirSpacingAndClearanceAtTheTriangularLatticesDensity) {
  const auto inside = [](double x, double y) { return x > 0 && x < 60 && y > -10 && y < 10; };
  const auto o = box(3);
  const auto p = msh::random_band_nodes(o, kSlit, inside);
  double dmin = 1e300;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
      dmin = std::min(dmin, std::hypot(p[i][0] - p[j][0], p[i][1] - p[j][1]));
  EXPECT_GE(dmin, o.min_spacing * o.spacing);
  // usable: the box less the clearance strips (1 h) of the two segments
  const double area = 60.0 * 20.0 - 1.0 * 60.0 /* along y = -10 */ - (2 * 1.0 * 20.0 + 0.5 * M_PI * 1.0 * 1.0) /* slit */;
  const double expected = 2.0 / (std::sqrt(3.0) * 4.0) * area;
  EXPECT_NEAR(static_cast<double>(p.size()), expected, 0.02 * expected);
  for (const auto& q : p) {
    EXPECT_TRUE(inside(q[0], q[1]));
    EXPECT_GE(q[1], -10.0 + o.clearance * o.spacing);
    const double to_slit = std::hypot(std::max(0.0, q[0] - 20.0), q[1]);  // the slit y = 0, 0 <= x <= 20
    EXPECT_GE(to_slit, o.clearance * o.spacing) << q[0] << " " << q[1];
  }
}

TEST(RandomBand, OneSeedGivesOneSetAndAnotherSeedAnother) {
  const auto inside = [](double x, double y) { return x > 0 && x < 60 && y > -10 && y < 10; };
  const auto a = msh::random_band_nodes(box(1), kSlit, inside), b = msh::random_band_nodes(box(1), kSlit, inside),
             c = msh::random_band_nodes(box(2), kSlit, inside);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]);
  ASSERT_FALSE(c.empty());
  EXPECT_NE(a[0], c[0]);
}

TEST(RandomBand, BadOptionsOrJammingAreErrors) {
  const auto inside = [](double, double) { return true; };
  auto o = box(1);
  o.x_max = o.x_min;
  EXPECT_THROW(msh::random_band_nodes(o, {}, inside), std::invalid_argument);
  o = box(1);
  o.spacing = 0;
  EXPECT_THROW(msh::random_band_nodes(o, {}, inside), std::invalid_argument);
  for (double bad : {0.0, -1.0, 5.0}) {
    o = box(1);
    o.min_spacing = bad;
    EXPECT_THROW(msh::random_band_nodes(o, {}, inside), std::invalid_argument) << bad;
  }
  for (double bad : {0.0, -1.0}) {
    o = box(1);
    o.density = bad;
    EXPECT_THROW(msh::random_band_nodes(o, {}, inside), std::invalid_argument) << bad;
  }
  o = box(1);
  o.max_attempts_per_node = -1;
  EXPECT_THROW(msh::random_band_nodes(o, {}, inside), std::invalid_argument);
  o = box(1);
  o.min_spacing = 1.2;  // covered fraction 1.3: beyond any packing
  o.max_attempts_per_node = 50;
  EXPECT_THROW(msh::random_band_nodes(o, {}, inside), std::runtime_error);
}

TEST(FemMesh, ARandomBandIsAValidMeshOfTheSlitSheetWithItsOwnRowsPerSeed) {
  const msh::TriMesh frontal = slit_sheet(false, 1);
  const msh::TriMesh a = slit_sheet(true, 1), a2 = slit_sheet(true, 1), b = slit_sheet(true, 2);
  for (const msh::TriMesh* m : {&a, &b}) {
    double area = 0;
    for (const auto& t : m->F) {
      const double s = signed_area(*m, t);
      EXPECT_GT(s, 0.0);
      area += s;
    }
    EXPECT_NEAR(area, 60.0 * 30.0, 1e-9 * 1800.0);
    // the slit is cut along its own line: every face touching a slit node lies on one side of it
    // (the node's copy for that side), and no other node sits near the line, where a seeded node
    // would have been taken for a slit node and cut
    int on_slit = 0;
    std::vector<int> side(static_cast<std::size_t>(m->num_nodes()), 0);
    for (int v = 0; v < m->num_nodes(); ++v) {
      const double x = m->V(0, v), y = m->V(1, v);
      if (std::abs(y) < 1e-9 && x < 15 - 1e-9) {
        ++on_slit;
      } else if (x < 15) {
        EXPECT_GT(std::abs(y), 0.25 * 2.0) << "node " << v << " at " << x << " " << y;
      }
    }
    for (const auto& t : m->F) {
      const double yc = (m->V(1, t[0]) + m->V(1, t[1]) + m->V(1, t[2])) / 3.0;
      for (int v : t)
        if (std::abs(m->V(1, v)) < 1e-9 && m->V(0, v) < 15 - 1e-9) {
          const int s = yc > 0 ? 1 : -1;
          EXPECT_NE(side[static_cast<std::size_t>(v)], -s) << "slit node " << v << " has faces on both sides";
          side[static_cast<std::size_t>(v)] = s;
        }
    }
    EXPECT_GT(on_slit, 10);
    EXPECT_NEAR(band_mean_edge(*m), 2.0, 0.05 * 2.0);
    EXPECT_NEAR(m->num_nodes(), frontal.num_nodes(), 0.05 * frontal.num_nodes());
  }
  ASSERT_EQ(a.num_nodes(), a2.num_nodes());
  EXPECT_EQ(a.V, a2.V);
  EXPECT_FALSE(a.num_nodes() == b.num_nodes() && a.V == b.V);
}
