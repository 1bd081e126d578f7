#include "validation/toughness.hpp"

#include <fmt/format.h>

namespace tearlab::validation {

ToughnessFit steady_toughness(const std::vector<TearSample>& s, const TrouserTear& t, double h) {
  ToughnessFit f;
  int first = -1, last = -1;
  for (int k = 0; k < static_cast<int>(s.size()); ++k) {
    const double a = s[static_cast<std::size_t>(k)].tip;
    if (first < 0 && a > t.window_from) first = k;
    if (a <= t.window_to) last = k;
  }
  if (first < 0) {
    f.message = fmt::format("the tear never passed the window's start (tip at {:.3g} h, window {:.3g}-{:.3g} h)",
                            s.empty() ? 0.0 : s.back().tip, t.window_from, t.window_to);
    return f;
  }
  const TearSample& a = s[static_cast<std::size_t>(first)];
  const TearSample& b = s[static_cast<std::size_t>(std::max(first, last))];
  f.tip_from = a.tip;
  f.tip_to = b.tip;
  f.opening_from = a.opening;
  f.opening_to = b.opening;
  const double da = b.tip - a.tip;
  if (da < 0.5 * (t.window_to - t.window_from)) {
    f.message = fmt::format("the tear ran {:.3g} h through the window {:.3g}-{:.3g} h (less than half of it)", da,
                            t.window_from, t.window_to);
    return f;
  }
  double F = 0;
  for (int k = first; k <= last; ++k) F += s[static_cast<std::size_t>(k)].force;
  f.samples = last - first + 1;
  f.force_mean = F / f.samples;
  f.gamma_work = (b.work - a.work) / (h * da);
  f.gamma_dissipated = (b.dissipated - a.dissipated) / (h * da);
  f.gamma_book = (b.fracture + b.plastic - a.fracture - a.plastic) / (h * da);
  f.ok = true;
  return f;
}

}  // namespace tearlab::validation
