#pragma once
// tearlab::contact — lagged, smoothed friction potential of Incremental Potential Contact:
// Li, Ferguson, Schneider, Langlois, Zorin, Panozzo, Jiang, Kaufman, "Incremental Potential
// Contact", ACM TOG 39(4), article 49 (2020), the section on friction and its supplement;
// the mollifier and its derivative helpers are those of ipc-toolkit
// (src/ipc/friction/smooth_friction_mollifier.hpp: smooth_friction_f0, _f1, _f1_over_x,
// _f2_x_minus_f1_over_x3).
//
// One point x against a rigid obstacle, within one implicit time step:
//   u  = T^T (x - x_ref)               tangential displacement over the step (2-vector)
//   y  = |u|
//   D(x) = mu lambda_n f0(y)           friction dissipation potential [energy]
// lagged quantities (held fixed during the Newton solve, updated between lagging iterations or
// time steps, as in IPC):
//   T:        3 x 2 orthonormal tangent basis at the lagged contact normal n (T^T n = 0);
//   lambda_n: lagged normal force magnitude [force] (e.g. penalty_normal_force());
//   x_ref:    the point's position at the start of the step, SHIFTED by the obstacle's rigid
//             displacement over the step, x_ref = x_prev + (p_tool(t+dt) - p_tool(t)), so that
//             u is the slip relative to the obstacle surface (x_ref = x_prev for the substrate).
// Mollifier with eps = eps_v dt [length] (eps_v: the static/dynamic velocity threshold):
//   f0(y) = -y^3/(3 eps^2) + y^2/eps + eps/3   (y < eps),   f0(y) = y   (y >= eps)
//   f1(y) = f0'(y) = 2y/eps - y^2/eps^2        (y < eps),   f1(y) = 1   (y >= eps)
// f0 is C^2 at y = eps (f1 and f1' = 2/eps - 2y/eps^2 are both continuous there), and D is
// smooth at u = 0 (f0 = eps/3 + y^2/eps + O(y^3)); f1(0) = 0: no friction force at zero slip.
// Derivatives (gradient = MINUS the friction force):
//   dD/dx   = mu lambda_n T (f1(y)/y) u
//   d2D/dx2 = mu lambda_n T M T^T,  M = (f1(y)/y) I_2 + ((f1'(y) y - f1(y))/y^3) u u^T, i.e.
//     y <  eps: M = (2/eps - y/eps^2) I_2 - u u^T/(eps^2 y)       (M = (2/eps) I_2 at y = 0)
//     y >= eps: M = (I_2 - u u^T/y^2)/y
// |dD/dx| = mu lambda_n f1(y) <= mu lambda_n: the Coulomb bound, reached for y >= eps.
// PSD variant (HessianMode::PSD): M is replaced by its eigenvalue-clamped projection, as IPC
// does. For this mollifier M's eigenvalues are f1(y)/y > 0 (across u) and f1'(y) >= 0 (along u),
// so M is already PSD for y <= eps and y >= eps: the projection changes it only by rounding.
// It is kept so that callers can request a guaranteed-PSD matrix uniformly.
// Units: mu dimensionless, lambda_n [force], lengths [length], D [energy].

#include <Eigen/Core>

#include "contact/local_potential.hpp"
#include "contact/sdf.hpp"

namespace tearlab::contact {

/// IPC mollifier f0(y) (see the file comment); y >= 0, eps > 0. [length]
double friction_f0(double y, double eps);
/// f1(y) = f0'(y), in [0, 1]. [dimensionless]
double friction_f1(double y, double eps);
/// f1(y)/y, finite at y = 0 (= 2/eps). [1/length]
double friction_f1_over_y(double y, double eps);

/// Deterministic orthonormal tangent basis T = [t1 t2] (3 x 2) of the plane normal to n (unit):
/// t1 = the coordinate axis least aligned with n (first one on ties), made orthogonal to n and
/// normalised; t2 = n x t1; so (t1, t2, n) is right-handed. For n = z_hat: t1 = x_hat,
/// t2 = y_hat.
Eigen::Matrix<double, 3, 2> tangent_basis(const Eigen::Vector3d& n);

/// Lagged data of one friction contact (see the file comment).
struct FrictionLag {
  Eigen::Matrix<double, 3, 2> basis = Eigen::Matrix<double, 3, 2>::Zero();  ///< T
  double normal_force = 0.0;                                                ///< lambda_n >= 0
  Eigen::Vector3d x_ref = Eigen::Vector3d::Zero();                          ///< x_ref
};

/// Builds the lag from the obstacle's SDF at the lagged position (T = tangent_basis(grad)),
/// the lagged normal force and the reference position.
FrictionLag make_friction_lag(const SdfEval& lagged_sdf, double normal_force,
                              const Eigen::Vector3d& x_ref);

/// D(x) = mu lambda_n f0(|T^T (x - x_ref)|), with gradient and Hessian (EXACT or PSD).
///   x: current position (3). mu >= 0. eps = eps_v dt > 0 [length].
PointPotential friction_potential(const Eigen::Vector3d& x, const FrictionLag& lag, double mu,
                                  double eps, HessianMode mode = HessianMode::EXACT);

}  // namespace tearlab::contact
