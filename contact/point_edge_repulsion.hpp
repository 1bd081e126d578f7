#pragma once
// tearlab::contact — self-avoidance between a sheet point and a sheet edge: the repulsion of
// range rc of contact/pair_repulsion.hpp, acting across the line of a segment (a, b), faded out
// towards its ends, where the point-point repulsion with a and b takes over.
//
// With q = p - a, e = b - a, the position along the edge s = q.e / e.e and the squared distance to
// its line u = q.q - (q.e)^2 / e.e, d = sqrt(u):
//   E(p, a, b) = w(s) k/2 (rc - d)^2     for d < rc and 0 < s < 1, else 0,
//   w(s) = 16 s^2 (1 - s)^2              (1 at mid-edge, w = w' = 0 at both ends: E is C^1).
// Why: on a mesh whose nodes lie farther apart than the range, the point-point repulsion leaves
// gaps between the nodes of an edge through which a node can pass, or onto which it can collapse a
// face (its three nodes on one line, each pair the range apart); the weighted line distance closes
// them. It is a regularised form, not the exact point-segment distance of IPC (Li et al. 2020),
// whose piecewise types would double-count the ends with the point-point terms.
// Derivatives: forward-mode through the three invariants z = (q.q, q.e, e.e), each with a
// constant Hessian in x = (p, a, b):  grad E = sum_k E_k grad z_k,
//   Hess E = sum_k E_k Hess z_k + sum_kl E_kl grad z_k grad z_l^T.
// d = 0 (the point on the line): the direction is undefined; the functions return zero there,
// which a penalty of this stiffness never reaches. HessianMode::PSD: the 9 x 9 Hessian with its
// negative eigenvalues clamped at 0 (Eigen's SelfAdjointEigenSolver).
// Units: k [force/length], rc [length]. DOF order (p, a, b).

#include <Eigen/Core>

#include "contact/local_potential.hpp"

namespace tearlab::contact {

/// Value, 9-gradient and 9 x 9 Hessian of one point-edge repulsion.
struct PointEdgePotential {
  double value = 0.0;
  Eigen::Matrix<double, 9, 1> gradient = Eigen::Matrix<double, 9, 1>::Zero();
  Eigen::Matrix<double, 9, 9> hessian = Eigen::Matrix<double, 9, 9>::Zero();
};

/// E only (cheap: no derivatives).
double point_edge_repulsion_energy(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   double k, double range);

/// `hessian` false: value and gradient only (hessian left zero).
PointEdgePotential point_edge_repulsion(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                        const Eigen::Vector3d& b, double k, double range,
                                        HessianMode mode = HessianMode::EXACT, bool hessian = true);

}  // namespace tearlab::contact
