#include "fem/failure.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <vector>

namespace tearlab::fem {

int face_failure(const ThicknessQuadrature& q, const Voigt& em, const Voigt& k, double gamma, double* score,
                 double* ratio) {
  const std::size_t n = q.z.size(), mid = n / 2;
  std::array<double, 128> small{};  // the points' ratios (solver.fem.layers <= 99)
  std::vector<double> large(n > small.size() ? n : 0);
  double* r = n > small.size() ? large.data() : small.data();
  int failed = 0, mid_mode = 0;
  double best = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto [e1, e2] = principal_strains(em + q.z[i] * k);
    const double rt = e1 / gamma, rs = 0.5 * (e1 - e2) / gamma;
    r[i] = std::max(rt, rs);
    best = std::max(best, r[i]);
    if (r[i] > 1) {
      ++failed;
      if (i == mid) mid_mode = rt > 1 ? 1 : 2;
    }
  }
  *score = best;
  if (ratio != nullptr) {  // more than half fail <=> the (mid + 1)-th largest fails
    std::nth_element(r, r + mid, r + n, std::greater<>());
    *ratio = r[mid];
  }
  if (2 * failed <= static_cast<int>(n)) return 0;
  return mid_mode == 1 ? 1 : 2;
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
      double score = 0, ratio = 0;
      mode[f] = face_failure(model.quadrature(), em[f], k[f], gamma[f], &score, pass == 0 ? &ratio : nullptr);
      if (pass == 0) rep.max_ratio = std::max(rep.max_ratio, ratio);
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
