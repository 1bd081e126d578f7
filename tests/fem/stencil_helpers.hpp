#pragma once
// Test helpers shared by the element-level FEM tests (tests/fem/test_kernels.cpp,
// tests/fem/test_bending_patch.cpp): a distorted flat 6-node stencil, edge rules, random
// perturbations and the flattening to the 18-vector of DOFs.
#include <array>
#include <random>

#include <Eigen/Core>

#include "fem/shell_geometry.hpp"

namespace tearlab::fem::testing {

/// A flat patch: face (0,0,0),(1,0,0),(0.2,0.9,0) and three neighbours' apexes, none of them
/// point-symmetric to the face about the shared edge's midpoint.
inline StencilPositions flat_stencil() {
  StencilPositions x;
  x[0] = {0, 0, 0};
  x[1] = {1, 0, 0};
  x[2] = {0.2, 0.9, 0};
  x[3] = {1.1, 0.95, 0};    // across edge 0 (v1 v2)
  x[4] = {-0.7, 0.5, 0};    // across edge 1 (v2 v0)
  x[5] = {0.55, -0.85, 0};  // across edge 2 (v0 v1)
  return x;
}

inline std::array<EdgeBC, 3> interior_bc() {
  std::array<EdgeBC, 3> bc;
  for (auto& e : bc) e.rule = EdgeRule::Interior;
  return bc;
}

/// The central-difference pairs of a DOF vector: visit(c, x0 + h e_c, x0 - h e_c) for every DOF c
/// (the caller differences whatever it evaluates at the two points by 2h).
template <class Vec, class Visit>
void for_each_central_pair(const Vec& x0, double h, Visit&& visit) {
  for (int c = 0; c < static_cast<int>(x0.size()); ++c) {
    Vec xp = x0, xm = x0;
    xp[c] += h;
    xm[c] -= h;
    visit(c, xp, xm);
  }
}

inline StencilPositions perturbed(const StencilPositions& x, double amp, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-amp, amp);
  StencilPositions y = x;
  for (auto& p : y) p += Eigen::Vector3d(u(rng), u(rng), u(rng));
  return y;
}

inline StencilVector flatten(const StencilPositions& x) {
  StencilVector v;
  for (int k = 0; k < 6; ++k) v.segment<3>(3 * k) = x[static_cast<std::size_t>(k)];
  return v;
}
inline StencilPositions unflatten(const StencilVector& v) {
  StencilPositions x;
  for (int k = 0; k < 6; ++k) x[static_cast<std::size_t>(k)] = v.segment<3>(3 * k);
  return x;
}

}  // namespace tearlab::fem::testing
