#pragma once
// tearlab::contact — self-avoidance: short-range elastic repulsion between two sheet points
// (Tallinen & Mahadevan, PRL 107, 245502 (2011): "elastic repulsion with range h between any two
// non-neighboring lattice sites").
//
// With d = x_i - x_j, r = |d|, n = d / r and range rc:
//   E(r)  = k/2 (rc - r)^2   for r < rc, else 0                               [energy]
//   f_i   = k (rc - r) n = -dE/dx_i,  f_j = -f_i   (repulsive, along the line of centres)
//   dE/dx = [ -k (rc - r) n ; +k (rc - r) n ]      (6-vector, DOF order (x_i, x_j);
//                                                   gradient = MINUS the force)
//   d2E/dx2 = [ H  -H ; -H  H ],   H = k n n^T - k (rc - r)/r (I - n n^T)    (6 x 6)
// H has eigenvalue k along n and -k (rc - r)/r (twice) across it: the EXACT Hessian is
// indefinite inside the range. HessianMode::PSD clamps H's eigenvalues at 0, giving
// H_psd = k n n^T; the 6 x 6 block matrix [H -H; -H H] has eigenvalues 2 eig(H) and 0, so this
// is exactly the PSD projection of the 6 x 6 Hessian.
// E is C^1 at r = rc. At r = 0 the direction is undefined: the functions return zero force
// (and a zero gradient/Hessian), which callers should never reach in practice.
// Units: k [force/length], rc and r [length].

#include <vector>

#include <Eigen/Core>

#include "contact/broad_phase.hpp"
#include "contact/local_potential.hpp"

namespace tearlab::contact {

/// E = k/2 (rc - |x_i - x_j|)^2 for |x_i - x_j| < rc, else 0.
double pair_repulsion_energy(const Eigen::Vector3d& xi, const Eigen::Vector3d& xj, double k,
                             double range);

/// Force on point i, k (rc - r) n with n = (x_i - x_j)/r (zero outside the range or at r = 0);
/// the force on j is its negative.
Eigen::Vector3d pair_repulsion_force(const Eigen::Vector3d& xi, const Eigen::Vector3d& xj,
                                     double k, double range);

/// Value, 6-gradient and 6 x 6 Hessian in DOF order (x_i, x_j).
PairPotential pair_repulsion(const Eigen::Vector3d& xi, const Eigen::Vector3d& xj, double k,
                             double range, HessianMode mode = HessianMode::EXACT);

/// Explicit solver helper: for every listed pair (a Verlet list may list pairs beyond the
/// range; they contribute nothing) adds f_i to F.col(i) and -f_i to F.col(j).
///   X: 3 x N positions, F: 3 x N forces (accumulated). Serial, in list order (deterministic).
/// Returns the total repulsion energy of the listed pairs.
double add_pair_repulsion_forces(const Eigen::Matrix3Xd& X, const std::vector<IndexPair>& pairs,
                                 double k, double range, Eigen::Matrix3Xd& F);

}  // namespace tearlab::contact
