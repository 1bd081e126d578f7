#include "lattice/model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "meshing/types.hpp"

namespace tearlab::lattice {

Calibration default_calibration() {
  // Measured by tests/lattice/test_calibration.cpp (lattice seeds 1 and 2, E = h = 1, nu = 0.3)
  // with k_n = E h w / (1 - nu), k_b = E h^3 w / (12 (1 - nu)) and r from random_lattice_shear_ratio():
  // E h 1.0053 / 0.9999, nu 0.2999 / 0.3032, D 1.016 / 1.019 (energy) and 1.006 / 1.006 (section
  // moment), all without correction (C_n = C_b = 1). C_p = 1.083 brings the moment of a strip bent
  // to kappa h = 0.3 (16 times first yield, sigma_y / E = 0.01) to sigma_y h^2 / 4.
  Calibration c;
  c.C_n = 1.0;
  c.C_b = 1.0;
  c.C_p = 1.083;
  return c;
}

double random_lattice_shear_ratio(double nu) {
  // Measured Poisson ratio of the random lattice (dual-length weights, C_n = 1) against
  // r = k_s/k_n = k_t/k_b (tests/lattice/test_calibration.cpp, 60h x 30h and 40h x 20h sheets,
  // seeds 1 and 2). The regular-lattice rule nu = (1 - r)/(3 + r) does not hold: the random
  // network's shear modulus relaxes non-affinely (by 22 % at r = 1/13) while its bulk modulus is
  // exact, so a larger r is needed for the same nu.
  static const double tab_r[] = {0.35, 0.25, 0.24, 0.22, 0.20, 0.15, 1.0 / 13.0};
  static const double tab_nu[] = {0.227, 0.282, 0.289, 0.3015, 0.315, 0.351, 0.415};
  const int n = 7;
  if (!(nu >= tab_nu[0] && nu <= tab_nu[n - 1]))
    throw std::invalid_argument("the random beam lattice represents Poisson ratios in [0.227, 0.415] only "
                                "(measured range); material.nu = " + std::to_string(nu));
  for (int k = 0; k + 1 < n; ++k)
    if (nu <= tab_nu[k + 1]) {
      const double f = (nu - tab_nu[k]) / (tab_nu[k + 1] - tab_nu[k]);
      return tab_r[k] + f * (tab_r[k + 1] - tab_r[k]);
    }
  return tab_r[n - 1];
}

Model build_model(const meshing::Lattice& lat, const SheetMaterial& mat, std::uint8_t clamp_mask,
                  const Calibration& cal) {
  Model m;
  m.n = lat.num_sites();
  m.material = mat;
  m.limits.yield_strain = mat.yield_strain;
  m.limits.fracture_strain = mat.fracture_strain;
  m.limits.elastic_transverse_shear = !mat.plastic_transverse_shear;
  m.X = lat.X;
  m.X_ref = lat.X;
  m.V = Eigen::Matrix3Xd::Zero(3, m.n);
  m.W = Eigen::Matrix3Xd::Zero(3, m.n);
  m.Q = Eigen::Matrix4Xd::Zero(4, m.n);
  m.Q.row(0).setOnes();
  m.area.resize(m.n);
  for (int k = 0; k < m.n; ++k) m.area[k] = lat.site_area[static_cast<std::size_t>(k)];
  m.mass.resize(m.n);
  m.inertia.resize(m.n);
  const double h = mat.h;
  for (int k = 0; k < m.n; ++k) {
    m.mass[k] = mat.rho * h * h * h;
    m.inertia[k] = m.mass[k] * h * h / 6.0;
  }
  m.edge_flags = lat.edge_flags;
  m.fixed.assign(static_cast<std::size_t>(m.n), 0);
  for (int k = 0; k < m.n; ++k)
    if (lat.edge_flags[static_cast<std::size_t>(k)] & clamp_mask) m.fixed[static_cast<std::size_t>(k)] = 1;

  const double r = random_lattice_shear_ratio(mat.nu);
  m.r_ratio = r;
  // = (3 + r)/(2 (1 + r)) and 1/(3 (1 - nu^2)(3 + r)) of the regular lattice written with nu: exact
  // for uniform dilation and spherical bending of the Voronoi-weighted network, independent of r.
  const double alpha = 1.0 / (1 - mat.nu);
  const double beta = 1.0 / (12 * (1 - mat.nu));
  const double sigma_y = mat.yield_strain * mat.E;
  const double mp_coef = cal.C_p / (4 * (1 + 2 / M_PI));
  m.bonds.resize(lat.bonds.size());
  for (std::size_t b = 0; b < lat.bonds.size(); ++b) {
    BondRecord& bd = m.bonds[b];  // reference directors (d = n0, e = z): no BondFrame
    bd.i = lat.bonds[b][0];
    bd.j = lat.bonds[b][1];
    const Vec3 d = lat.X.col(bd.j) - lat.X.col(bd.i);
    const double L = d.norm();
    const double l = lat.bond_dual_length[b];
    const double w = l / L;
    bd.L0 = bd.L0_ref = L;
    bd.n0 = d / L;
    bd.k_n = cal.C_n * alpha * mat.E * h * w;
    bd.k_b = cal.C_b * beta * mat.E * h * h * h * w;
    bd.M_p = std::isfinite(sigma_y) ? mp_coef * sigma_y * h * h * l : std::numeric_limits<double>::infinity();
  }
  return m;
}

namespace {
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
}  // namespace

std::size_t cut_bonds(Model& m, const std::vector<Cut>& cuts) {
  if (cuts.empty()) return 0;
  // orientation of c relative to the line a -> b (twice the signed area)
  auto orient = [](double ax, double ay, double bx, double by, double cx, double cy) {
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
  };
  auto crosses = [&](const Cut& c, double px, double py, double qx, double qy) {
    const double o1 = orient(c.x0, c.y0, c.x1, c.y1, px, py), o2 = orient(c.x0, c.y0, c.x1, c.y1, qx, qy);
    if (!(o1 * o2 < 0)) return false;
    const double o3 = orient(px, py, qx, qy, c.x0, c.y0), o4 = orient(px, py, qx, qy, c.x1, c.y1);
    return o3 * o4 <= 0;
  };
  std::vector<BondRecord> kept;
  kept.reserve(m.bonds.size());
  std::size_t removed = 0;
  for (const BondRecord& b : m.bonds) {
    const double px = m.X_ref(0, b.i), py = m.X_ref(1, b.i), qx = m.X_ref(0, b.j), qy = m.X_ref(1, b.j);
    bool cut = false;
    for (const Cut& c : cuts) cut = cut || crosses(c, px, py, qx, qy);
    if (!cut) {
      kept.push_back(b);
      continue;
    }
    ++removed;
    const double r = (m.X.col(b.i) - m.X.col(b.j)).norm();
    if (r < m.material.h) m.reduced_range[Model::pair_key(b.i, b.j)] = r;
  }
  m.bonds = std::move(kept);
  return removed;
}

void apply_imperfection(Model& m, double amplitude, std::uint64_t seed) {
  if (amplitude <= 0) return;
  const std::uint64_t base = splitmix64(seed ^ 0x696D70657266ull);
  for (int k = 0; k < m.n; ++k) {
    const double u = static_cast<double>(splitmix64(base + static_cast<std::uint64_t>(k)) >> 11) * 0x1.0p-53;
    m.X(2, k) += amplitude * (2 * u - 1);
  }
  m.X_ref = m.X;
  for (BondRecord& b : m.bonds) {
    const Vec3 d = m.X.col(b.j) - m.X.col(b.i);
    b.L0 = b.L0_ref = d.norm();
    b.n0 = d / b.L0;
    if (b.frame >= 0) {
      BondFrame& f = m.bond_frames[static_cast<std::size_t>(b.frame)];
      f.d_i = f.d_j = b.n0;
    }
    b.rotated = false;
  }
}

double critical_time_step(const Model& m, double extra_stiffness) {
  Eigen::VectorXd kt = Eigen::VectorXd::Constant(m.n, extra_stiffness);
  Eigen::VectorXd kr = Eigen::VectorXd::Zero(m.n);
  for (const BondRecord& b : m.bonds) {
    const double k_s = m.r_ratio * b.k_n, k_t = m.r_ratio * b.k_b;
    const double t = 2 * (b.k_n + k_s);
    const double rr = 4 * (b.k_b + k_t) + k_s * b.L0 * b.L0;
    kt[b.i] += t;
    kt[b.j] += t;
    kr[b.i] += rr;
    kr[b.j] += rr;
  }
  double w2 = 0;
  for (int k = 0; k < m.n; ++k) w2 = std::max({w2, kt[k] / m.mass[k], kr[k] / m.inertia[k]});
  return 2.0 / std::sqrt(w2);
}

}  // namespace tearlab::lattice
