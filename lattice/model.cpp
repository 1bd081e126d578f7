#include "lattice/model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "meshing/types.hpp"

namespace tearlab::lattice {

Calibration default_calibration() {
  // Measured on 160h x 160h periodic-free sheets, seeds 1 and 2 (tests/lattice/test_calibration.cpp);
  // see docs/lattice.md for the figures.
  Calibration c;
  c.C_n = 1.0;
  c.C_b = 1.0;
  c.C_p = 1.0;
  return c;
}

Model build_model(const meshing::Lattice& lat, const SheetMaterial& mat, std::uint8_t clamp_mask,
                  const Calibration& cal) {
  if (!(mat.nu > -1.0 && mat.nu <= 1.0 / 3.0 + 1e-12))
    throw std::invalid_argument("the beam lattice represents Poisson ratios in (-1, 1/3] only; material.nu = " +
                                std::to_string(mat.nu));
  Model m;
  m.n = lat.num_sites();
  m.material = mat;
  m.limits.yield_strain = mat.yield_strain;
  m.limits.fracture_strain = mat.fracture_strain;
  m.X = lat.X;
  m.X_ref = lat.X;
  m.V = Eigen::Matrix3Xd::Zero(3, m.n);
  m.W = Eigen::Matrix3Xd::Zero(3, m.n);
  m.Q = Eigen::Matrix4Xd::Zero(4, m.n);
  m.Q.row(0).setOnes();
  m.R.resize(9, m.n);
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

  const double r = (1 - 3 * mat.nu) / (1 + mat.nu);
  m.r_ratio = r;
  const double alpha = (3 + r) / (2 * (1 + r));
  const double beta = 1.0 / (3 * (1 - mat.nu * mat.nu) * (3 + r));
  const double sigma_y = mat.yield_strain * mat.E;
  const double mp_coef = cal.C_p / (4 * (1 + 2 / M_PI));
  m.bonds.resize(lat.bonds.size());
  for (std::size_t b = 0; b < lat.bonds.size(); ++b) {
    Bond& bd = m.bonds[b];
    bd.i = lat.bonds[b][0];
    bd.j = lat.bonds[b][1];
    const Vec3 d = lat.X.col(bd.j) - lat.X.col(bd.i);
    const double L = d.norm();
    const double l = lat.bond_dual_length[b];
    const double w = l / L;
    bd.L0 = bd.L0_ref = L;
    bd.n0 = d / L;
    bd.d_i = bd.d_j = bd.n0;
    bd.e_i = bd.e_j = Vec3::UnitZ();
    bd.k_n = cal.C_n * alpha * mat.E * h * w;
    bd.k_s = r * bd.k_n;
    bd.k_b = cal.C_b * beta * mat.E * h * h * h * w;
    bd.k_t = r * bd.k_b;
    bd.M_p = std::isfinite(sigma_y) ? mp_coef * sigma_y * h * h * l : std::numeric_limits<double>::infinity();
  }
  update_rotation_cache(m);
  return m;
}

void update_rotation_cache(Model& m) {
#pragma omp parallel for schedule(static)
  for (int k = 0; k < m.n; ++k) {
    const double w = m.Q(0, k), x = m.Q(1, k), y = m.Q(2, k), z = m.Q(3, k);
    double* R = m.R.col(k).data();  // column-major 3x3
    R[0] = 1 - 2 * (y * y + z * z);
    R[1] = 2 * (x * y + w * z);
    R[2] = 2 * (x * z - w * y);
    R[3] = 2 * (x * y - w * z);
    R[4] = 1 - 2 * (x * x + z * z);
    R[5] = 2 * (y * z + w * x);
    R[6] = 2 * (x * z + w * y);
    R[7] = 2 * (y * z - w * x);
    R[8] = 1 - 2 * (x * x + y * y);
  }
}

double critical_time_step(const Model& m, double extra_stiffness) {
  Eigen::VectorXd kt = Eigen::VectorXd::Constant(m.n, extra_stiffness);
  Eigen::VectorXd kr = Eigen::VectorXd::Zero(m.n);
  for (const Bond& b : m.bonds) {
    const double t = 2 * (b.k_n + b.k_s);
    const double rr = 4 * (b.k_b + b.k_t) + b.k_s * b.L0 * b.L0;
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
