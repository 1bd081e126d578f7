#pragma once
// tearlab::contact — result types of the local (single-stencil) contact potentials used by the
// implicit solver (contact/penalty_potential.hpp, friction_potential.hpp, pair_repulsion.hpp),
// and a small fixed-size PSD projection.
//
// Sign convention (all potentials): `gradient` = dE/dx = MINUS the force on the degrees of
// freedom; `hessian` = d^2E/dx^2 (symmetric). An explicit solver uses -gradient as the force.

#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace tearlab::contact {

/// Which second derivative a potential returns.
///   EXACT: the true Hessian (may be indefinite);
///   PSD:   a positive semi-definite substitute for Newton's method, documented per potential
///          (Gauss–Newton for the penalty, eigenvalue clamping for friction and repulsion).
enum class HessianMode { EXACT, PSD };

/// Energy of one point (3 DOFs): value [energy], gradient (3) [force], Hessian (3 x 3)
/// [force/length].
struct PointPotential {
  double value = 0.0;
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
  Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();
};

/// Energy of a pair of points (6 DOFs, ordered (x_i, x_j)): gradient (6), Hessian (6 x 6).
struct PairPotential {
  double value = 0.0;
  Eigen::Matrix<double, 6, 1> gradient = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 6> hessian = Eigen::Matrix<double, 6, 6>::Zero();
};

/// Projection of a symmetric 2 x 2 or 3 x 3 matrix onto the PSD cone (Frobenius-nearest):
/// A = V diag(l) V^T  ->  V diag(max(l, 0)) V^T.
///   2 x 2: closed form, l = m -+ d with m = (a00 + a11)/2, d = hypot((a00 - a11)/2, a01),
///          V = rotation by theta = atan2(2 a01, a00 - a11)/2 (accurate to rounding);
///   3 x 3: Eigen's iterative SelfAdjointEigenSolver (its closed-form computeDirect loses
///          ~1e-8 relative accuracy on rank-deficient input, too much for a PSD test).
/// The lower triangle is used. Larger stencils in this module have block structure and are
/// projected through their 3 x 3 blocks (see pair_repulsion.hpp).
template <int N>
Eigen::Matrix<double, N, N> project_to_psd(const Eigen::Matrix<double, N, N>& a) {
  static_assert(N == 2 || N == 3, "project_to_psd: 2 x 2 or 3 x 3 only");
  if constexpr (N == 2) {
    const double m = 0.5 * (a(0, 0) + a(1, 1));
    const double d = std::hypot(0.5 * (a(0, 0) - a(1, 1)), a(1, 0));
    const double th = 0.5 * std::atan2(2.0 * a(1, 0), a(0, 0) - a(1, 1));
    const Eigen::Vector2d v_hi(std::cos(th), std::sin(th)), v_lo(-std::sin(th), std::cos(th));
    return std::max(m + d, 0.0) * v_hi * v_hi.transpose() +
           std::max(m - d, 0.0) * v_lo * v_lo.transpose();
  } else {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(a);
    const Eigen::Vector3d l = es.eigenvalues().cwiseMax(0.0);
    return es.eigenvectors() * l.asDiagonal() * es.eigenvectors().transpose();
  }
}

}  // namespace tearlab::contact
