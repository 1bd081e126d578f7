// Blow-up guards of FEM runs (fem/guards.hpp).
#include "fem/guards.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace tearlab::fem {

namespace {

std::string vec_text(const Eigen::Vector3d& v) { return fmt::format("({:.4g}, {:.4g}, {:.4g})", v.x(), v.y(), v.z()); }

Eigen::Vector3d centroid(const ShellModel& m, const Eigen::VectorXd& x, int f) {
  const auto& t = m.face(f);
  return (x.segment<3>(3 * t[0]) + x.segment<3>(3 * t[1]) + x.segment<3>(3 * t[2])) / 3.0;
}

Eigen::Vector3d unit_normal(const ShellModel& m, const Eigen::VectorXd& x, int f) {
  const auto& t = m.face(f);
  const Eigen::Vector3d a = x.segment<3>(3 * t[0]);
  return (x.segment<3>(3 * t[1]) - a).cross(x.segment<3>(3 * t[2]) - a).normalized();
}

}  // namespace

FlatFold flattest_fold(const ShellModel& m, const Eigen::VectorXd& x) {
  FlatFold best;
  for (int f = 0; f < m.faces(); ++f) {
    if (!m.alive(f)) continue;
    const Eigen::Vector3d nf = unit_normal(m, x, f);
    const auto& t = m.face(f);
    for (int e = 0; e < 3; ++e) {
      const int g = m.topology(f).nb[static_cast<std::size_t>(e)];
      if (g <= f || !m.alive(g)) continue;  // each edge once
      const double d = nf.dot(unit_normal(m, x, g));
      if (d < best.dot) {
        // edge e of f is the one opposite its node e (ShellModel's topology)
        const int a = t[static_cast<std::size_t>((e + 1) % 3)], b = t[static_cast<std::size_t>((e + 2) % 3)];
        best = {f, g, d, 0.5 * (x.segment<3>(3 * a) + x.segment<3>(3 * b))};
      }
    }
  }
  return best;
}

std::string flat_fold_note(const ShellModel& m, const Eigen::VectorXd& x, const std::string& length_unit) {
  const FlatFold ff = flattest_fold(m, x);
  if (ff.face_a < 0 || ff.dot > -0.99) return "";
  return fmt::format("; faces {} and {} are folded flat onto each other (n_a.n_b = {:.6f}) at {} {}, where the "
                     "bending energy is singular (docs/fem.md)",
                     ff.face_a, ff.face_b, ff.dot, vec_text(ff.where), length_unit);
}

std::optional<FemBlowUp> FemGuard::check(const ShellModel& m, const ShellSolver& solver) {
  const Eigen::VectorXd& x = solver.x();
  const EnergyBook& b = solver.energy();
  // 1. non-finite
  for (int v = 0; v < m.nodes(); ++v)
    if (!x.segment<3>(3 * v).allFinite()) {
      FemBlowUp e;
      e.quantity = "non-finite position";
      e.value = std::numeric_limits<double>::quiet_NaN();
      e.node = v;
      e.where = m.mesh().X.col(v);
      e.message = fmt::format("non-finite position of node {} (reference position {} {})", v, vec_text(e.where),
                              lim_.length_unit);
      return e;
    }
  const double book[] = {b.elastic, b.plastic,        b.deleted, b.contact,       b.friction,
                         b.kinetic, b.regularisation, b.damping,  b.numerical, b.tool_work, b.external_work};
  for (double v : book)
    if (!std::isfinite(v)) {
      FemBlowUp e;
      e.quantity = "non-finite energy";
      e.value = v;
      e.message = "non-finite entry in the energy book";
      return e;
    }
  // 2. energy jump, with the shell's energy recomputed from the state: the incremental potential
  // from the committed states, psi(eps - eps_p) + D of the return map (at a committed state the
  // elastic energy; after a deletion it includes the flow that the next step books, as the book
  // does, ShellSolver::shell_elastic). A corrupted state cannot hide energy in plastic flow: the
  // flow's dissipation is in the sum. (The elastic copy psi(eps - eps_p) without the return map,
  // used before, exceeds the book by the flow's excess after every deletion next to a plastic face
  // and stopped the plastic D = 12 h cylinder at its first deletion, 3 h, with the book closed to
  // 4e-10.)
  double U = b.contact + b.kinetic, e_max = -1;
  int f_max = -1;
  for (int f = 0; f < m.faces(); ++f) {
    if (!m.alive(f)) continue;
    const double ef = m.face_value(f, x, solver.lambda(), m.params().material).U;
    U += ef;
    if (!(ef <= e_max)) {  // NaN-safe: a NaN face is the location
      e_max = ef;
      f_max = f;
    }
  }
  const double D = b.plastic + b.deleted + b.friction + b.regularisation + b.damping + b.numerical, W = b.tool_work + b.external_work;
  if (!std::isfinite(U)) {
    FemBlowUp e;
    e.quantity = "non-finite energy";
    e.value = U;
    e.face = f_max;
    if (f_max >= 0) e.where = centroid(m, x, f_max);
    e.message = fmt::format("non-finite elastic energy (face {} at {} {})", f_max, vec_text(e.where), lim_.length_unit);
    return e;
  }
  if (have_ref_) {
    const double excess = (U - U_) + (D - D_) - (W - W_);
    const double tol = lim_.energy_rel * (std::abs(U_) + std::abs(W - W_)) + lim_.energy_floor;
    if (excess > tol) {
      FemBlowUp e;
      e.quantity = "energy jump";
      e.value = excess;
      e.limit = tol;
      e.face = f_max;
      if (f_max >= 0) e.where = centroid(m, x, f_max);
      e.message = fmt::format(
          "energy jump: stored + dissipated energy rose by {:.4g} {} more than the work put in since the last check "
          "(limit {:.3g}); largest elastic energy {:.4g} {} in face {} at {} {}",
          excess, lim_.energy_unit, tol, e_max, lim_.energy_unit, f_max, vec_text(e.where), lim_.length_unit) +
          flat_fold_note(m, x, lim_.length_unit);
      return e;
    }
    margin_ = std::max(margin_, excess / tol);
  }
  // 3. runaway displacement
  double d_max = 0;
  int n_max = -1;
  for (int v = 0; v < m.nodes(); ++v) {
    const double d = (x.segment<3>(3 * v) - m.mesh().X.col(v)).norm();
    if (d > d_max) {
      d_max = d;
      n_max = v;
    }
  }
  if (d_max > lim_.displacement_bound) {
    FemBlowUp e;
    e.quantity = "runaway displacement";
    e.value = d_max;
    e.limit = lim_.displacement_bound;
    e.node = n_max;
    e.where = x.segment<3>(3 * n_max);
    e.message = fmt::format("runaway displacement: node {} moved {:.4g} {} (limit {:.3g}) to {} from {}", n_max, d_max,
                            lim_.length_unit, lim_.displacement_bound, vec_text(e.where),
                            vec_text(m.mesh().X.col(n_max)));
    return e;
  }
  have_ref_ = true;
  U_ = U;
  D_ = D;
  W_ = W;
  return std::nullopt;
}

FemFault parse_fem_fault(const std::string& text) {
  FemFault f;
  if (text.empty() || text == "none") return f;
  const auto at = text.find('@');
  auto bad = [&](const std::string& why) {
    return std::invalid_argument("TEARLAB_TEST_FAULT: '" + text + "' " + why +
                                 " (the FEM solver takes energy@STEP or nan@STEP, STEP a load step >= 0)");
  };
  if (text.rfind("dt_scale", 0) == 0) throw bad("has no meaning for the implicit FEM solver");
  if (at == std::string::npos) throw bad("is not a fault");
  const std::string kind = text.substr(0, at), num = text.substr(at + 1);
  if (kind == "energy")
    f.kind = FemFault::Kind::energy;
  else if (kind == "nan")
    f.kind = FemFault::Kind::nan_position;
  else
    throw bad("is not a fault");
  char* end = nullptr;
  f.step = std::strtol(num.c_str(), &end, 10);
  if (num.empty() || *end != '\0' || f.step < 0) throw bad("has no valid step");
  return f;
}

void apply_fem_fault(const FemFault& fault, const ShellModel& m, ShellSolver& solver, double sheet_size) {
  if (fault.kind == FemFault::Kind::none) return;
  const std::vector<char> mask = m.constrained_mask();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int v = 0; v < m.nodes(); ++v) c += m.mesh().X.col(v);
  c /= m.nodes();
  int best = -1;
  double d_best = std::numeric_limits<double>::infinity();
  for (int v = 0; v < m.nodes(); ++v) {
    if (m.orphan()[v] || mask[3 * v] || mask[3 * v + 1] || mask[3 * v + 2]) continue;
    const double d = (m.mesh().X.col(v) - c).norm();
    if (d < d_best) {
      d_best = d;
      best = v;
    }
  }
  if (best < 0) return;
  ShellSolverState s = solver.state();
  if (fault.kind == FemFault::Kind::nan_position)
    s.x[3 * best + 2] = std::numeric_limits<double>::quiet_NaN();
  else
    s.x[3 * best + 2] += sheet_size;
  solver.restore(s);
}

}  // namespace tearlab::fem
