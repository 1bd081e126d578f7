// tearlab::contact — pair repulsion (formulas in contact/pair_repulsion.hpp).
#include "contact/pair_repulsion.hpp"

#include <cmath>
#include <stdexcept>

namespace tearlab::contact {

double pair_repulsion_energy(const Eigen::Vector3d& xi, const Eigen::Vector3d& xj, double k,
                             double range) {
  const double r = (xi - xj).norm();
  if (!(r < range)) return 0.0;
  const double g = range - r;
  return 0.5 * k * g * g;
}

Eigen::Vector3d pair_repulsion_force(const Eigen::Vector3d& xi, const Eigen::Vector3d& xj,
                                     double k, double range) {
  const Eigen::Vector3d d = xi - xj;
  const double r = d.norm();
  if (!(r < range) || r == 0.0) return Eigen::Vector3d::Zero();
  return (k * (range - r) / r) * d;
}

PairPotential pair_repulsion(const Eigen::Vector3d& xi, const Eigen::Vector3d& xj, double k,
                             double range, HessianMode mode) {
  PairPotential out;
  const Eigen::Vector3d d = xi - xj;
  const double r = d.norm();
  if (!(r < range)) return out;
  const double g = range - r;
  out.value = 0.5 * k * g * g;
  if (r == 0.0) return out;
  const Eigen::Vector3d n = d / r;
  const Eigen::Vector3d gi = -k * g * n;
  out.gradient.head<3>() = gi;
  out.gradient.tail<3>() = -gi;
  const Eigen::Matrix3d nn = n * n.transpose();
  Eigen::Matrix3d h = k * nn;
  if (mode == HessianMode::EXACT) h -= (k * g / r) * (Eigen::Matrix3d::Identity() - nn);
  out.hessian.topLeftCorner<3, 3>() = h;
  out.hessian.bottomRightCorner<3, 3>() = h;
  out.hessian.topRightCorner<3, 3>() = -h;
  out.hessian.bottomLeftCorner<3, 3>() = -h;
  return out;
}

double add_pair_repulsion_forces(const Eigen::Matrix3Xd& X, const std::vector<IndexPair>& pairs,
                                 double k, double range, Eigen::Matrix3Xd& F) {
  if (F.cols() != X.cols())
    throw std::invalid_argument("add_pair_repulsion_forces: F must be 3 x N like X");
  const double range2 = range * range;
  double energy = 0.0;
  for (const IndexPair& p : pairs) {
    const Eigen::Vector3d d = X.col(p.i) - X.col(p.j);
    const double r2 = d.squaredNorm();
    if (!(r2 < range2) || r2 == 0.0) continue;
    const double r = std::sqrt(r2);
    const double g = range - r;
    energy += 0.5 * k * g * g;
    const Eigen::Vector3d f = (k * g / r) * d;
    F.col(p.i) += f;
    F.col(p.j) -= f;
  }
  return energy;
}

}  // namespace tearlab::contact
