#include "validation/force_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <utility>

#include "io/csv_writer.hpp"

namespace tearlab::validation {

History read_history(const std::filesystem::path& path) {
  const io::CsvTable t = io::read_csv(path);
  auto col = [&](const char* name) -> long {
    for (std::size_t i = 0; i < t.names.size(); ++i)
      if (t.names[i] == name) return static_cast<long>(i);
    return -1;
  };
  auto need = [&](const char* name) {
    const long c = col(name);
    if (c < 0)
      throw std::runtime_error("tearlab::validation::read_history: '" + path.string() + "' has no column '" + name +
                               "'");
    return c;
  };
  const long cu = need("tool_displacement"), cx = need("force_x"), cy = need("force_y"), cz = need("force_z");
  // the fracture account: E_fracture (lattice), E_deleted (FEM: the energy of the deleted elements)
  const long ct = col("time"), cf = col("E_fracture") >= 0 ? col("E_fracture") : col("E_deleted");
  const long cp = col("W_plastic"), cw = col("W_tool");
  History h;
  const Eigen::Index R = t.data.rows();
  h.time.resize(static_cast<std::size_t>(R));
  h.tool_displacement.resize(static_cast<std::size_t>(R));
  h.force.resize(static_cast<std::size_t>(R));
  for (Eigen::Index r = 0; r < R; ++r) {
    const auto i = static_cast<std::size_t>(r);
    h.time[i] = ct >= 0 ? t.data(r, ct) : static_cast<double>(r);
    h.tool_displacement[i] = t.data(r, cu);
    h.force[i] = Eigen::Vector3d(t.data(r, cx), t.data(r, cy), t.data(r, cz));
  }
  if (R > 0) {
    if (cf >= 0) h.E_fracture_end = t.data(R - 1, cf);
    if (cp >= 0) h.W_plastic_end = t.data(R - 1, cp);
    if (cw >= 0) h.W_tool_end = t.data(R - 1, cw);
  }
  return h;
}

PeriodEstimate dominant_period(const std::vector<double>& u, const std::vector<double>& f, double u_from,
                               double min_periodicity, double min_periods) {
  PeriodEstimate pe;
  // 1. window, sort, de-duplicate (keep the last row at a repeated u)
  std::vector<std::pair<double, double>> pts;
  for (std::size_t i = 0; i < std::min(u.size(), f.size()); ++i)
    if (std::isfinite(u[i]) && std::isfinite(f[i]) && u[i] >= u_from) pts.emplace_back(u[i], f[i]);
  std::stable_sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::pair<double, double>> uniq;
  for (const auto& p : pts) {
    if (!uniq.empty() && p.first == uniq.back().first)
      uniq.back() = p;
    else
      uniq.push_back(p);
  }
  if (uniq.size() < 8) return pe;
  std::vector<double> gaps;
  for (std::size_t i = 1; i < uniq.size(); ++i) gaps.push_back(uniq[i].first - uniq[i - 1].first);
  std::nth_element(gaps.begin(), gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2), gaps.end());
  const double du = gaps[gaps.size() / 2];
  const double u0 = uniq.front().first, u1 = uniq.back().first;
  if (!(du > 0.0)) return pe;
  const std::size_t M = static_cast<std::size_t>(std::floor((u1 - u0) / du + 1e-9)) + 1;
  pe.spacing = du;
  pe.window = u1 - u0;
  pe.samples = M;
  if (M < 8) return pe;
  std::vector<double> g(M);
  std::size_t j = 0;
  for (std::size_t i = 0; i < M; ++i) {
    const double x = u0 + static_cast<double>(i) * du;
    while (j + 2 < uniq.size() && uniq[j + 1].first < x) ++j;
    const auto& a = uniq[j];
    const auto& b = uniq[std::min(j + 1, uniq.size() - 1)];
    const double t = b.first > a.first ? std::clamp((x - a.first) / (b.first - a.first), 0.0, 1.0) : 0.0;
    g[i] = a.second + t * (b.second - a.second);
  }
  // 2. remove the least-squares line
  {
    const double n = static_cast<double>(M);
    double mx = 0.0, my = 0.0;
    for (std::size_t i = 0; i < M; ++i) {
      mx += static_cast<double>(i);
      my += g[i];
    }
    mx /= n;
    my /= n;
    double sxx = 0.0, sxy = 0.0;
    for (std::size_t i = 0; i < M; ++i) {
      sxx += (static_cast<double>(i) - mx) * (static_cast<double>(i) - mx);
      sxy += (static_cast<double>(i) - mx) * (g[i] - my);
    }
    const double slope = sxx > 0.0 ? sxy / sxx : 0.0;
    for (std::size_t i = 0; i < M; ++i) g[i] -= my + slope * (static_cast<double>(i) - mx);
  }
  // 3. normalised unbiased autocorrelation
  double var = 0.0;
  for (double v : g) var += v * v;
  var /= static_cast<double>(M);
  if (!(var > 0.0)) return pe;
  const std::size_t K = M / 2;
  std::vector<double> R(K + 1, 0.0);
  for (std::size_t k = 0; k <= K; ++k) {
    double acc = 0.0;
    for (std::size_t i = 0; i + k < M; ++i) acc += g[i] * g[i + k];
    R[k] = acc / static_cast<double>(M - k) / var;
  }
  // 4. the fundamental peak
  std::size_t k0 = 0;
  while (k0 <= K && R[k0] >= 0.0) ++k0;
  if (k0 >= K) return pe;
  const double rmax = *std::max_element(R.begin() + static_cast<std::ptrdiff_t>(k0), R.end());
  if (!(rmax > 0.0)) return pe;
  std::size_t ks = 0;
  for (std::size_t k = std::max<std::size_t>(k0, 1); k < K; ++k)
    if (R[k] >= R[k - 1] && R[k] >= R[k + 1] && R[k] >= 0.5 * rmax) {
      ks = k;
      break;
    }
  if (ks == 0) return pe;
  const double a = R[ks - 1], b = R[ks], c = R[ks + 1];
  const double den = a - 2.0 * b + c;
  const double delta = den < 0.0 ? std::clamp(0.5 * (a - c) / den, -0.5, 0.5) : 0.0;
  pe.period = (static_cast<double>(ks) + delta) * du;
  pe.periodicity = b;
  pe.periods_in_window = pe.window / pe.period;
  pe.periodic = pe.periodicity >= min_periodicity && pe.periods_in_window >= min_periods;
  return pe;
}

ForceMetrics force_metrics(const History& history, const Eigen::Vector3d& direction, double transient,
                           double min_periodicity, double min_periods) {
  ForceMetrics fm;
  const std::size_t R = history.rows();
  if (R == 0) return fm;
  std::vector<double> push(R), mag(R);
  for (std::size_t i = 0; i < R; ++i) {
    push[i] = 0.0 - history.force[i].dot(direction);  // (0.0 - x: no -0.0 for a zero force)
    mag[i] = history.force[i].norm();
    if (std::isfinite(push[i]) && (std::isnan(fm.peak_push_all) || push[i] > fm.peak_push_all))
      fm.peak_push_all = push[i];
  }
  const double from = std::isfinite(transient) ? transient : 0.0;
  double sum = 0.0, sum2 = 0.0, msum = 0.0;
  for (std::size_t i = 0; i < R; ++i) {
    const double u = history.tool_displacement[i];
    if (!(u >= from) || !std::isfinite(push[i])) continue;
    if (fm.samples == 0) {
      fm.window_from = fm.window_to = u;
      fm.peak_push = fm.min_push = push[i];
      fm.peak_magnitude = mag[i];
    }
    fm.window_from = std::min(fm.window_from, u);
    fm.window_to = std::max(fm.window_to, u);
    fm.peak_push = std::max(fm.peak_push, push[i]);
    fm.min_push = std::min(fm.min_push, push[i]);
    fm.peak_magnitude = std::max(fm.peak_magnitude, mag[i]);
    sum += push[i];
    sum2 += push[i] * push[i];
    msum += mag[i];
    ++fm.samples;
  }
  if (fm.samples > 0) {
    const double n = static_cast<double>(fm.samples);
    fm.mean_push = sum / n;
    fm.std_push = std::sqrt(std::max(0.0, sum2 / n - fm.mean_push * fm.mean_push));
    fm.mean_magnitude = msum / n;
  }
  fm.period = dominant_period(history.tool_displacement, push, from, min_periodicity, min_periods);
  return fm;
}

Toughness toughness(const History& history, double crack_length, double h) {
  Toughness t;
  t.E_fracture = history.E_fracture_end;
  t.W_plastic = std::isfinite(history.W_plastic_end) ? history.W_plastic_end : 0.0;
  t.crack_length = crack_length;
  t.dissipated = t.E_fracture + t.W_plastic;
  if (t.dissipated > 0.0) t.plastic_fraction = t.W_plastic / t.dissipated;
  if (crack_length > 0.0 && h > 0.0) {
    t.Gamma = t.dissipated / (crack_length * h);
    t.Gamma_fracture = t.E_fracture / (crack_length * h);
  }
  return t;
}

}  // namespace tearlab::validation
