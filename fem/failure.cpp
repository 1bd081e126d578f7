#include "fem/failure.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

namespace tearlab::fem {

int face_failure(const ThicknessQuadrature& q, const Voigt& em, const Voigt& k, double gamma, double* score) {
  int failed = 0, mid_mode = 0;
  double best = 0;
  const std::size_t mid = q.z.size() / 2;
  for (std::size_t i = 0; i < q.z.size(); ++i) {
    const auto [e1, e2] = principal_strains(em + q.z[i] * k);
    const double rt = e1 / gamma, rs = 0.5 * (e1 - e2) / gamma;
    best = std::max({best, rt, rs});
    if (rt > 1 || rs > 1) {
      ++failed;
      if (i == mid) mid_mode = rt > 1 ? 1 : 2;
    }
  }
  *score = best;
  if (2 * failed <= static_cast<int>(q.z.size())) return 0;
  return mid_mode == 1 ? 1 : 2;
}

double failure_ratio(const ThicknessQuadrature& q, const Voigt& em, const Voigt& k, double gamma) {
  std::vector<double> r(q.z.size());
  for (std::size_t i = 0; i < q.z.size(); ++i) {
    const auto [e1, e2] = principal_strains(em + q.z[i] * k);
    r[i] = std::max(e1, 0.5 * (e1 - e2)) / gamma;
  }
  const std::size_t m = q.z.size() / 2;  // more than half fail <=> the (m + 1)-th largest fails
  std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(m), r.end(), std::greater<>());
  return r[m];
}

double max_failure_ratio(const ShellSolver& solver, const ShellModel& model, const std::vector<double>& gamma) {
  std::vector<Voigt> em, k;
  solver.face_fields(em, k);
  double best = 0;
  for (int f = 0; f < model.faces(); ++f)
    if (model.alive(f)) best = std::max(best, failure_ratio(model.quadrature(), em[f], k[f], gamma[f]));
  return best;
}

std::vector<double> failure_strains(const ShellModel& m, double gamma_s, bool crack_band) {
  std::vector<double> g(static_cast<std::size_t>(m.faces()));
  const double h = m.params().thickness;
  for (int f = 0; f < m.faces(); ++f) g[f] = crack_band ? gamma_s * std::sqrt(h / m.reference(f).size) : gamma_s;
  return g;
}

DeletionReport delete_failed_faces(ShellSolver& solver, ShellModel& model, const std::vector<double>& gamma,
                                   int max_passes, int per_pass, const std::function<void(int, int)>& on_delete,
                                   bool resolve) {
  DeletionReport rep;
  for (int pass = 0; pass < max_passes; ++pass) {
    std::vector<Voigt> em, k;
    solver.face_fields(em, k);
    std::vector<std::pair<double, int>> failing;
    std::vector<int> mode(static_cast<std::size_t>(model.faces()), 0);
    for (int f = 0; f < model.faces(); ++f) {
      if (!model.alive(f)) continue;
      double score = 0;
      mode[f] = face_failure(model.quadrature(), em[f], k[f], gamma[f], &score);
      if (mode[f] != 0) failing.push_back({-score, f});
    }
    if (failing.empty()) break;
    std::sort(failing.begin(), failing.end());
    if (failing.size() > static_cast<std::size_t>(per_pass)) failing.resize(static_cast<std::size_t>(per_pass));
    std::vector<int> del;
    for (const auto& [sc, f] : failing) {
      del.push_back(f);
      if (on_delete) on_delete(f, mode[f]);
    }
    solver.delete_faces(del);
    rep.deleted += static_cast<int>(del.size());
    ++rep.passes;
    if (!resolve) break;
    const StepReport rr = solver.resolve();
    rep.newton_iterations += rr.newton_iterations;
    if (rr.relaxed_only) ++rep.relaxed_only;
    if (!rr.converged) {
      rep.converged = false;
      rep.message = rr.message;
      break;
    }
  }
  return rep;
}

}  // namespace tearlab::fem
