#pragma once
// Inline definitions of the bond law (lattice/beam_bond.hpp), kept in a header so that the bulk
// kernel (forces.cpp) and single-bond callers compile the same code, inlined into their loops.

#include "lattice/beam_bond.hpp"

#include <algorithm>
#include <cmath>

namespace tearlab::lattice {

// The kinematics, energy and loads are forced inline into the bulk kernel (GCC kept them as calls,
// and inlining made the kernel 30 % faster); #undef'd at the end of this header.
#if defined(__GNUC__)
#define TEARLAB_HOT_INLINE inline __attribute__((always_inline))
#else
#define TEARLAB_HOT_INLINE inline
#endif

namespace detail {

// Rotates v by angle `ang` about the unit axis u (Rodrigues).
inline Vec3 rotate(const Vec3& v, const Vec3& u, double ang) {
  const double c = std::cos(ang), s = std::sin(ang);
  return v * c + u.cross(v) * s + u * (u.dot(v)) * (1 - c);
}

struct Kin {
  Vec3 r, n, ai, aj, ci, cj, m, s, b, cc;
  double L, t;
};

TEARLAB_HOT_INLINE Kin kinematics(const Bond& b, const Vec3& xi, const Mat3& Ri, const Vec3& xj, const Mat3& Rj) {
  Kin k;
  k.r = xj - xi;
  k.L = k.r.norm();
  k.n = k.r / k.L;
  k.ai = Ri * b.d_i;
  k.aj = Rj * b.d_j;
  k.ci = Ri * b.e_i;
  k.cj = Rj * b.e_j;
  k.m = 0.5 * (k.ai + k.aj);
  k.s = k.m.cross(k.n);
  k.b = k.ai.cross(k.aj);
  k.cc = k.ci.cross(k.cj);
  k.t = k.cc.dot(k.n);
  return k;
}

TEARLAB_HOT_INLINE BondEnergy energy_of(const Bond& b, const Kin& k) {
  BondEnergy e;
  const double dl = k.L - b.L0;
  e.axial = 0.5 * b.k_n * dl * dl;
  e.shear = 0.5 * b.k_s * b.L0 * b.L0 * k.s.squaredNorm();
  e.bending = 0.5 * b.k_b * k.b.squaredNorm();
  e.torsion = 0.5 * b.k_t * k.t * k.t;
  return e;
}

TEARLAB_HOT_INLINE BondLoad load_of(const Bond& b, const Kin& k) {
  BondLoad l;
  const double ks2 = b.k_s * b.L0 * b.L0;
  // dU/dn (unprojected), then g = k_n (L - L0) n + P dU/dn / L with P = I - n n^T.
  const Vec3 dn = ks2 * k.s.cross(k.m) + b.k_t * k.t * k.cc;
  const Vec3 g = b.k_n * (k.L - b.L0) * k.n + (dn - k.n * k.n.dot(dn)) / k.L;
  l.f_i = g;
  l.f_j = -g;
  const Vec3 ns = k.n.cross(k.s);
  const Vec3 bb = b.k_b * k.b;
  const double kt = b.k_t * k.t;
  l.tau_i = -(0.5 * ks2 * k.ai.cross(ns) + k.ai.cross(k.aj.cross(bb)) + kt * k.ci.cross(k.cj.cross(k.n)));
  l.tau_j = -(0.5 * ks2 * k.aj.cross(ns) + k.aj.cross(bb.cross(k.ai)) + kt * k.cj.cross(k.n.cross(k.ci)));
  return l;
}

}  // namespace detail

inline BondStrain bond_strain(const Bond& b, const Vec3& xi, const Mat3& Ri, const Vec3& xj, const Mat3& Rj) {
  const detail::Kin k = detail::kinematics(b, xi, Ri, xj, Rj);
  BondStrain st;
  st.eps = (k.L - b.L0) / b.L0;
  st.eps_total = (k.L - b.L0_ref) / b.L0_ref;
  st.s = k.s;
  st.b = k.b;
  st.t = k.t;
  st.shear_total = b.rotated ? (0.5 * (Ri * b.n0 + Rj * b.n0)).cross(k.n).norm() : k.s.norm();
  return st;
}

inline BondEnergy bond_energy(const Bond& b, const Vec3& xi, const Mat3& Ri, const Vec3& xj, const Mat3& Rj) {
  return detail::energy_of(b, detail::kinematics(b, xi, Ri, xj, Rj));
}

inline BondLoad bond_load(const Bond& b, const Vec3& xi, const Mat3& Ri, const Vec3& xj, const Mat3& Rj) {
  return detail::load_of(b, detail::kinematics(b, xi, Ri, xj, Rj));
}

inline BondUpdate bond_update(Bond& b, const BondLimits& lim, double time, const Vec3& xi, const Mat3& Ri,
                       const Vec3& xj, const Mat3& Rj) {
  return bond_update(b, lim, time, xi, Ri, xj, Rj, [] {});
}

template <class BeforeChange>
TEARLAB_HOT_INLINE BondUpdate bond_update(Bond& b, const BondLimits& lim, double time, const Vec3& xi, const Mat3& Ri,
                              const Vec3& xj, const Mat3& Rj, BeforeChange&& before_change) {
  BondUpdate u;
  detail::Kin k = detail::kinematics(b, xi, Ri, xj, Rj);

  // Fracture on total strains (tensile or shear), before any plastic update.
  const double eps_total = (k.L - b.L0_ref) / b.L0_ref;
  // |m_ref x n| with m_ref from the reference chord in both end frames (= |s| until plastic flow
  // has rotated the chord directors)
  const double shear_total = b.rotated ? (0.5 * (Ri * b.n0 + Rj * b.n0)).cross(k.n).norm() : k.s.norm();
  if (eps_total > lim.fracture_strain || shear_total > lim.fracture_strain) {
    before_change();
    u.fracture_energy = detail::energy_of(b, k).total();
    u.last_load = detail::load_of(b, k);
    b.mode = eps_total > lim.fracture_strain ? 1 : 2;
    b.break_time = time;
    u.broke = true;
    u.load.f_i.setZero();
    u.load.f_j.setZero();
    u.load.tau_i.setZero();
    u.load.tau_j.setZero();
    return u;
  }

  // Return mapping of the rest state (ideal elastic-plastic in each mode).
  const double ey = lim.yield_strain;
  const double eps_el = (k.L - b.L0) / b.L0;
  // The part of s that yields: all of it, or only its in-plane part s . c' (sway in the sheet's
  // tangent plane), c' the mean end normal made perpendicular to the chord. |s . c'| <= |s|, so
  // the projection is needed only when |s| itself exceeds the limit.
  Vec3 cp = Vec3::Zero();
  double s_yield = 0;
  bool shear_yields = k.s.squaredNorm() > ey * ey;
  if (shear_yields && lim.elastic_transverse_shear) {
    cp = k.ci + k.cj;
    cp -= k.n * k.n.dot(cp);
    cp.normalize();
    s_yield = k.s.dot(cp);
    shear_yields = std::abs(s_yield) > ey;
  }
  const bool yields = std::abs(eps_el) > ey || shear_yields ||
                      b.k_b * b.k_b * k.b.squaredNorm() > b.M_p * b.M_p || b.k_t * std::abs(k.t) > b.M_p;
  if (yields) {
    before_change();
    const double e_before = detail::energy_of(b, k).total();
    const BondLoad trial = detail::load_of(b, k);  // the elastic predictor's, before the return
    bool flowed = false;
    const double eps = (k.L - b.L0) / b.L0;
    if (eps > ey) { b.L0 = k.L / (1 + ey); flowed = true; }
    else if (eps < -ey) { b.L0 = k.L / (1 - ey); flowed = true; }

    if (lim.elastic_transverse_shear && shear_yields) {
      // rotate both chord directors about +-c' (the in-plane part of m turns towards n; the
      // transverse part of s, along n x c', is unchanged)
      const Vec3 ax = s_yield > 0 ? cp : Vec3(-cp);
      const double mt = std::abs(s_yield), mnn = k.m.dot(k.n);
      const double phi = std::atan2(mt, mnn);
      const double delta = phi - std::asin(std::min(1.0, ey / std::hypot(mt, mnn)));
      const Vec3 ai = detail::rotate(k.ai, ax, delta), aj = detail::rotate(k.aj, ax, delta);
      b.d_i = (Ri.transpose() * ai).normalized();
      b.d_j = (Rj.transpose() * aj).normalized();
      b.rotated = true;
      flowed = true;
    }
    const double sn = lim.elastic_transverse_shear ? 0.0 : k.s.norm();
    if (sn > ey) {
      const Vec3 ax = k.s / sn;
      const double mn = k.m.norm();
      const double phi = std::atan2(sn, k.m.dot(k.n));
      const double delta = phi - std::asin(std::min(1.0, ey / mn));
      const Vec3 ai = detail::rotate(k.ai, ax, delta), aj = detail::rotate(k.aj, ax, delta);
      b.d_i = (Ri.transpose() * ai).normalized();
      b.d_j = (Rj.transpose() * aj).normalized();
      b.rotated = true;
      flowed = true;
    }
    if (flowed) k = detail::kinematics(b, xi, Ri, xj, Rj);

    const double bn = k.b.norm();
    if (b.k_b * bn > b.M_p && bn > 0) {
      const Vec3 ax = k.b / bn;
      const double psi = std::atan2(bn, k.ai.dot(k.aj));
      const double delta = psi - std::asin(std::min(1.0, b.M_p / b.k_b));
      const Vec3 ai = detail::rotate(k.ai, ax, 0.5 * delta), aj = detail::rotate(k.aj, ax, -0.5 * delta);
      b.d_i = (Ri.transpose() * ai).normalized();
      b.d_j = (Rj.transpose() * aj).normalized();
      b.rotated = true;
      k = detail::kinematics(b, xi, Ri, xj, Rj);
      flowed = true;
    }
    if (b.k_t * std::abs(k.t) > b.M_p) {
      const double sg = k.t > 0 ? 1.0 : -1.0;
      const double delta = std::asin(std::min(1.0, std::abs(k.t))) - std::asin(std::min(1.0, b.M_p / b.k_t));
      const Vec3 ci = detail::rotate(k.ci, k.n, 0.5 * sg * delta), cj = detail::rotate(k.cj, k.n, -0.5 * sg * delta);
      b.e_i = (Ri.transpose() * ci).normalized();
      b.e_j = (Rj.transpose() * cj).normalized();
      k = detail::kinematics(b, xi, Ri, xj, Rj);
      flowed = true;
    }
    if (flowed) {
      u.plastic_work = e_before - detail::energy_of(b, k).total();
      u.flowed = true;
      u.last_load = trial;  // less the returned load, below
    }
  }
  u.energy = detail::energy_of(b, k);
  u.load = detail::load_of(b, k);
  if (u.flowed) {
    u.last_load.f_i -= u.load.f_i;
    u.last_load.f_j -= u.load.f_j;
    u.last_load.tau_i -= u.load.tau_i;
    u.last_load.tau_j -= u.load.tau_j;
  }
  return u;
}

}  // namespace tearlab::lattice

#undef TEARLAB_HOT_INLINE
