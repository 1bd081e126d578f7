#pragma once
// tearlab::contact — implicit penalty contact of a point against any SDF (contact/sdf.hpp).
//
// Energy (one point x, rigid obstacle with signed distance phi(x), contact offset delta):
//   E(x) = kappa/2 (delta - phi(x))^2   if phi(x) < delta,   else 0.
// With g = grad phi and Hs = hess phi (from the SdfEval at x):
//   dE/dx   = -kappa (delta - phi) g                         (= minus the contact force)
//   d2E/dx2 =  kappa g g^T - kappa (delta - phi) Hs           (EXACT)
// The Hs term (curvature of the obstacle) is what makes the Hessian exact: without it the
// Newton model would treat the obstacle as its tangent plane. HessianMode::PSD returns the
// Gauss–Newton matrix kappa g g^T. For the convex shapes of contact/sdf.hpp Hs is PSD with
// Hs g = 0, so the EXACT Hessian has eigenvalue kappa along g and <= 0 across it, and the
// Gauss–Newton matrix is exactly its PSD projection.
// E is C^1 at phi = delta (E and dE/dx vanish there; the Hessian jumps by kappa g g^T).
//
// Units: kappa [force/length] (= energy/length^2), delta and phi [length], E [energy].
// delta: contact offset, e.g. half the sheet thickness (the surface of the shell is at
// distance h/2 from its mid-surface node). This is a quadratic penalty, not IPC's log barrier
// (Li et al., ACM TOG 39(4) 49 (2020)): it admits a small penetration ~ f/kappa but needs no
// continuous collision detection; the friction potential of friction_potential.hpp uses the
// lagged normal force lambda_n = kappa (delta - phi) from penalty_normal_force().

#include <Eigen/Core>

#include "contact/local_potential.hpp"
#include "contact/sdf.hpp"

namespace tearlab::contact {

/// Penalty energy, gradient and Hessian (see the file comment).
///   sdf:   SDF of the obstacle at x (world frame).
///   kappa: penalty stiffness > 0. delta: contact offset >= 0.
///   mode:  EXACT (with the SDF curvature term) or PSD (Gauss–Newton).
PointPotential penalty_energy(const SdfEval& sdf, double kappa, double delta,
                              HessianMode mode = HessianMode::EXACT);

/// Magnitude of the penalty contact force, lambda_n = kappa max(0, delta - phi) [force].
/// The force on the point is lambda_n grad phi.
double penalty_normal_force(double phi, double kappa, double delta);

}  // namespace tearlab::contact
