#pragma once
// Random states of a bond for the lattice tests.
#include <Eigen/Geometry>
#include <random>

#include "lattice/beam_bond.hpp"

namespace tearlab::lattice::testing {

inline Mat3 rot(const Vec3& phi) {
  const double a = phi.norm();
  if (a == 0) return Mat3::Identity();
  return Eigen::AngleAxisd(a, phi / a).toRotationMatrix();
}

struct BondCase {
  Bond b;
  Vec3 xi, xj;
  Mat3 Ri, Rj;
};

/// A bond of reference length ~1 along a random in-plane direction, with stiffnesses of the
/// calibrated magnitude, deformed by a random stretch, random end rotations of up to
/// `ang` radians, and moved by a rigid rotation of up to `rigid` radians.
inline BondCase random_case(std::mt19937_64& g, double ang, double rigid, double stretch = 0.2) {
  std::uniform_real_distribution<double> U(-1, 1);
  BondCase c;
  const double th = 3.14159 * U(g);
  c.b.n0 = Vec3(std::cos(th), std::sin(th), 0);
  c.b.L0 = c.b.L0_ref = 1 + 0.2 * U(g);
  c.b.d_i = c.b.d_j = c.b.n0;
  c.b.e_i = c.b.e_j = Vec3::UnitZ();
  c.b.k_n = 0.8;
  c.b.k_s = 0.07;
  c.b.k_b = 0.06;
  c.b.k_t = 0.005;
  c.b.M_p = 1e9;
  const Mat3 Q = rot(rigid * Vec3(U(g), U(g), U(g)));
  const Vec3 x0(U(g), U(g), U(g));
  c.xi = x0;
  c.xj = x0 + Q * (c.b.L0 * (1 + stretch * U(g)) * c.b.n0 + 0.1 * Vec3(U(g), U(g), U(g)));
  c.Ri = Q * rot(ang * Vec3(U(g), U(g), U(g)));
  c.Rj = Q * rot(ang * Vec3(U(g), U(g), U(g)));
  return c;
}

}  // namespace tearlab::lattice::testing
