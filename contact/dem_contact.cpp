// tearlab::contact — explicit contact law (formulas in contact/dem_contact.hpp).
#include "contact/dem_contact.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace tearlab::contact {

DemContactResult dem_contact_force(const SdfEval& sdf, double radius,
                                   const Eigen::Vector3d& v_rel, double dt,
                                   const DemContactParams& p, Eigen::Vector3d& xi) {
  DemContactResult res;
  const double delta = radius - sdf.phi;
  if (!(delta > 0.0)) {
    // Contact open: release the tangential spring (its energy counts as dissipated).
    res.dissipation = 0.5 * p.kt * xi.squaredNorm();
    xi.setZero();
    return res;
  }
  const Eigen::Vector3d& n = sdf.grad;
  res.in_contact = true;
  res.overlap = delta;

  const double vn = v_rel.dot(n);
  const double fn = std::max(0.0, p.kn * delta - p.gamma_n * vn);
  res.normal_force = fn;
  res.force = fn * n;
  res.damping_dissipation = (p.kn * delta - fn) * vn * dt;

  if (p.kt > 0.0 && p.mu > 0.0) {
    // Rotate the history into the current tangent plane, keeping its length.
    const double len0 = xi.norm();
    xi -= xi.dot(n) * n;
    const double len1 = xi.norm();
    if (len1 > 0.0)
      xi *= len0 / len1;
    else
      xi.setZero();
    const Eigen::Vector3d vt = v_rel - vn * n;
    xi += vt * dt;
    Eigen::Vector3d ft = -p.kt * xi;
    const double ft_trial = ft.norm();
    const double cap = p.mu * fn;
    if (ft_trial > cap) {
      res.sliding = true;
      if (ft_trial > 0.0) ft *= cap / ft_trial;
      res.dissipation = (ft_trial - cap) * cap / p.kt;
      xi = -ft / p.kt;
    }
    res.force += ft;
  } else {
    // Frictionless: no tangential force; a stored history is released.
    res.dissipation = 0.5 * p.kt * xi.squaredNorm();
    xi.setZero();
    res.sliding = v_rel.squaredNorm() - vn * vn > 0.0;
  }
  res.stored_energy = 0.5 * p.kn * delta * delta + 0.5 * p.kt * xi.squaredNorm();
  return res;
}

void ToolReaction::begin_step() {
  force.setZero();
  contacts = 0;
  sliding = 0;
}

void ToolReaction::add(const DemContactResult& r) {
  friction_loss += r.dissipation;
  if (!r.in_contact) return;
  force -= r.force;
  damping_loss += r.damping_dissipation;
  ++contacts;
  if (r.sliding) ++sliding;
}

void ToolReaction::end_step(const Eigen::Vector3d& v_tool, double dt) {
  work += (-force).dot(v_tool) * dt;
}

long apply_tool_contact(const Tool& tool, double t, double dt, const Eigen::Matrix3Xd& X,
                        const Eigen::Matrix3Xd& V, double radius, const DemContactParams& params,
                        Eigen::Matrix3Xd& history, Eigen::Matrix3Xd& F, ToolReaction& reaction) {
  const Eigen::Index n = X.cols();
  if (V.cols() != n || F.cols() != n)
    throw std::invalid_argument("apply_tool_contact: X, V, F must all be 3 x N");
  if (history.cols() != n) history = Eigen::Matrix3Xd::Zero(3, n);

  const Eigen::Vector3d p = tool.position(t);
  const Eigen::Vector3d vt = tool.velocity(t);
  constexpr Eigen::Index kBlock = 4096;
  const Eigen::Index nblocks = (n + kBlock - 1) / kBlock;

  struct Partial {
    Eigen::Vector3d force = Eigen::Vector3d::Zero();  // sum of forces on points
    double loss = 0.0, damping = 0.0;
    long contacts = 0, sliding = 0;
  };
  std::vector<Partial> part(static_cast<std::size_t>(nblocks));

#pragma omp parallel for schedule(static) if (nblocks > 1)
  for (Eigen::Index b = 0; b < nblocks; ++b) {
    Partial& acc = part[static_cast<std::size_t>(b)];
    const Eigen::Index j0 = b * kBlock, j1 = std::min(n, (b + 1) * kBlock);
    // Cull a block that is far from the tool: phi is an exact distance (1-Lipschitz,
    // contact/sdf.hpp), so phi(x) >= phi(c) - |x - c| >= phi(c) - half-diagonal of the block's box
    // around its centre c. A block without history whose bound clears the radius (with a margin
    // for rounding) has no contact: the loop below would skip each of its points.
    Eigen::Vector3d lo = X.col(j0), hi = X.col(j0);
    bool history_in_block = false;
    for (Eigen::Index j = j0; j < j1; ++j) {
      lo = lo.cwiseMin(X.col(j));
      hi = hi.cwiseMax(X.col(j));
      history_in_block = history_in_block || history.col(j).squaredNorm() != 0.0;
    }
    if (!history_in_block) {
      const Eigen::Vector3d c = 0.5 * (lo + hi);
      const double bound = tool.eval_at(c, p).phi - 0.5 * (hi - lo).norm();
      if (bound > radius + 1e-9 * (1.0 + std::abs(bound))) continue;
    }
    for (Eigen::Index j = j0; j < j1; ++j) {
      const Eigen::Vector3d x = X.col(j);
      const SdfEval e = tool.eval_at(x, p);
      Eigen::Vector3d xi = history.col(j);
      if (!(e.phi < radius) && xi.squaredNorm() == 0.0) continue;  // far and no history
      const DemContactResult r = dem_contact_force(e, radius, V.col(j) - vt, dt, params, xi);
      history.col(j) = xi;
      acc.loss += r.dissipation;
      if (!r.in_contact) continue;
      acc.damping += r.damping_dissipation;
      F.col(j) += r.force;
      acc.force += r.force;
      ++acc.contacts;
      if (r.sliding) ++acc.sliding;
    }
  }

  reaction.begin_step();
  for (const Partial& q : part) {
    reaction.force -= q.force;
    reaction.friction_loss += q.loss;
    reaction.damping_loss += q.damping;
    reaction.contacts += q.contacts;
    reaction.sliding += q.sliding;
  }
  reaction.end_step(vt, dt);
  return reaction.contacts;
}

}  // namespace tearlab::contact
