// tearlab::contact — implicit penalty contact (formulas in contact/penalty_potential.hpp).
#include "contact/penalty_potential.hpp"

#include <algorithm>

namespace tearlab::contact {

PointPotential penalty_energy(const SdfEval& sdf, double kappa, double delta, HessianMode mode) {
  PointPotential out;
  const double gap = delta - sdf.phi;  // > 0 in contact
  if (!(gap > 0.0)) return out;
  out.value = 0.5 * kappa * gap * gap;
  out.gradient = -kappa * gap * sdf.grad;
  out.hessian = kappa * sdf.grad * sdf.grad.transpose();
  if (mode == HessianMode::EXACT) out.hessian -= kappa * gap * sdf.hess;
  return out;
}

double penalty_normal_force(double phi, double kappa, double delta) {
  return kappa * std::max(0.0, delta - phi);
}

}  // namespace tearlab::contact
