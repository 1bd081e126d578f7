// tearlab::contact — IPC lagged friction potential (formulas in contact/friction_potential.hpp).
#include "contact/friction_potential.hpp"

#include <cmath>

namespace tearlab::contact {

double friction_f0(double y, double eps) {
  if (y >= eps) return y;
  return -y * y * y / (3.0 * eps * eps) + y * y / eps + eps / 3.0;
}

double friction_f1(double y, double eps) {
  if (y >= eps) return 1.0;
  return 2.0 * y / eps - y * y / (eps * eps);
}

double friction_f1_over_y(double y, double eps) {
  if (y >= eps) return 1.0 / y;
  return 2.0 / eps - y / (eps * eps);
}

Eigen::Matrix<double, 3, 2> tangent_basis(const Eigen::Vector3d& n) {
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(n(i)) < std::abs(n(k))) k = i;
  Eigen::Vector3d t1 = Eigen::Vector3d::Unit(k);
  t1 -= t1.dot(n) * n;
  t1.normalize();
  Eigen::Matrix<double, 3, 2> t;
  t.col(0) = t1;
  t.col(1) = n.cross(t1);
  return t;
}

FrictionLag make_friction_lag(const SdfEval& lagged_sdf, double normal_force,
                              const Eigen::Vector3d& x_ref) {
  FrictionLag lag;
  lag.basis = tangent_basis(lagged_sdf.grad.normalized());
  lag.normal_force = normal_force;
  lag.x_ref = x_ref;
  return lag;
}

PointPotential friction_potential(const Eigen::Vector3d& x, const FrictionLag& lag, double mu,
                                  double eps, HessianMode mode) {
  PointPotential out;
  const double scale = mu * lag.normal_force;
  const Eigen::Vector2d u = lag.basis.transpose() * (x - lag.x_ref);
  const double y = u.norm();
  out.value = scale * friction_f0(y, eps);
  if (scale == 0.0) return out;
  const double f1y = friction_f1_over_y(y, eps);
  out.gradient = scale * f1y * (lag.basis * u);
  Eigen::Matrix2d m;
  if (y >= eps) {
    m = (Eigen::Matrix2d::Identity() - u * u.transpose() / (y * y)) / y;
  } else if (y > 0.0) {
    m = f1y * Eigen::Matrix2d::Identity() - u * u.transpose() / (eps * eps * y);
  } else {
    m = f1y * Eigen::Matrix2d::Identity();
  }
  if (mode == HessianMode::PSD) m = project_to_psd<2>(m);
  out.hessian = scale * lag.basis * m * lag.basis.transpose();
  return out;
}

}  // namespace tearlab::contact
