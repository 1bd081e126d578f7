#pragma once
// tearlab::lattice — the dashpot of a bond: viscous damping of the bond's deformation rate
// (solver.lattice.bond_damping), the alternative to the sites' absolute viscous drag.
//
// A dashpot in parallel with each bond, as in the bonded-particle models of LAMMPS' BPM package
// (bond style bpm/rotational: normal, sliding, rolling and twisting dashpots), here with one rate
// gamma_b for every mode. For a bond from site i to site j, r = X_j - X_i, the rates
//   u  = V_j - V_i + r x (W_i + W_j) / 2        (relative velocity less the pair's rigid rotation)
//   dw = W_j - W_i                              (relative rotation rate)
// vanish for every rigid motion of the pair (V = v0 + w x X, W = w for both). The Rayleigh
// dissipation function
//   R = gamma_b (mu |u|^2 + mu_I |dw|^2) / 2,   mu = m_i m_j / (m_i + m_j), mu_I = I_i I_j / (I_i + I_j)
// (a clamped site is one of infinite mass and inertia: 1/m = 1/I = 0) gives the loads as minus its
// derivatives with respect to the velocities:
//   F_i = gamma_b mu u,  F_j = -F_i,
//   T_i = gamma_b (mu (r x u) / 2 + mu_I dw),  T_j = gamma_b (mu (r x u) / 2 - mu_I dw).
// They carry no net force and no net torque about any point (x_i x F_i + x_j x F_j + T_i + T_j = 0),
// and their power is -2R <= 0. With the reduced mass, an isolated pair's relative velocity decays
// at exactly gamma_b (du/dt = -gamma_b u for r || u).

#include "lattice/model.hpp"

namespace tearlab::lattice {

struct DashpotLoad {
  Vec3 f_i, f_j, tau_i, tau_j;
};

/// 1 / mu and 1 / mu_I from the two ends' inverse masses and inertias (0 for a clamped end).
struct DashpotPair {
  double inv_mass = 0, inv_inertia = 0;  ///< 1/m_i + 1/m_j, 1/I_i + 1/I_j
};

inline Vec3 dashpot_rate(const Vec3& r, const Vec3& v_i, const Vec3& v_j, const Vec3& w_i, const Vec3& w_j) {
  return v_j - v_i + 0.5 * r.cross(w_i + w_j);
}

/// R of the file comment.
inline double dashpot_rayleigh(double gamma_b, const DashpotPair& p, const Vec3& r, const Vec3& v_i, const Vec3& v_j,
                               const Vec3& w_i, const Vec3& w_j) {
  const Vec3 u = dashpot_rate(r, v_i, v_j, w_i, w_j);
  return 0.5 * gamma_b * (u.squaredNorm() / p.inv_mass + (w_j - w_i).squaredNorm() / p.inv_inertia);
}

/// The loads of the file comment (minus the derivatives of dashpot_rayleigh).
inline DashpotLoad dashpot_load(double gamma_b, const DashpotPair& p, const Vec3& r, const Vec3& v_i,
                                const Vec3& v_j, const Vec3& w_i, const Vec3& w_j) {
  const Vec3 u = dashpot_rate(r, v_i, v_j, w_i, w_j);
  const Vec3 f = (gamma_b / p.inv_mass) * u;
  const Vec3 tr = 0.5 * r.cross(f);
  const Vec3 tw = (gamma_b / p.inv_inertia) * (w_j - w_i);
  return {f, -f, tr + tw, tr - tw};
}

}  // namespace tearlab::lattice
