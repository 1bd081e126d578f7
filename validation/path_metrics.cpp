#include "validation/path_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace tearlab::validation {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// s of the zero crossing of n between samples j and j+1 (linear interpolation).
double zero_crossing(const FrontPoint& a, const FrontPoint& b) {
  const double dn = a.n - b.n;
  if (dn == 0.0) return 0.5 * (a.s + b.s);
  return a.s + (b.s - a.s) * (a.n / dn);
}

double wrap360(double deg) {
  double r = std::fmod(deg, 360.0);
  if (r < 0.0) r += 360.0;
  return r;
}

/// Circular distance between two angles [deg], in [0, 180].
double angle_distance(double a, double b) {
  const double d = std::abs(wrap360(a - b));
  return std::min(d, 360.0 - d);
}

}  // namespace

OscillationMetrics oscillation_metrics(const std::vector<FrontPoint>& path, double transient, double hysteresis,
                                       double D) {
  OscillationMetrics m;
  m.hysteresis = hysteresis;
  if (path.empty()) return m;
  const double s_window = path.front().s + (std::isfinite(transient) ? std::max(0.0, transient) : 0.0);

  // side changes over the whole path
  std::vector<double> all_crossings;
  int side = 0;
  std::size_t confirmed = 0;  // last index confirmed on the current side
  for (std::size_t i = 0; i < path.size(); ++i) {
    const double v = path[i].n;
    const int now = v > hysteresis ? 1 : (v < -hysteresis ? -1 : 0);
    if (now == 0) continue;
    if (side == 0 || now == side) {
      side = now;
      confirmed = i;
      continue;
    }
    // flip: zero crossings between `confirmed` and i
    double first = kNaN, last = kNaN;
    for (std::size_t j = confirmed; j < i; ++j) {
      const double a = path[j].n, b = path[j + 1].n;
      if ((a > 0.0 && b <= 0.0) || (a < 0.0 && b >= 0.0) || (a == 0.0 && b != 0.0)) {
        const double c = zero_crossing(path[j], path[j + 1]);
        if (std::isnan(first)) first = c;
        last = c;
      }
    }
    all_crossings.push_back(std::isnan(first) ? 0.5 * (path[confirmed].s + path[i].s) : 0.5 * (first + last));
    side = now;
    confirmed = i;
  }
  m.side_changes_total = static_cast<int>(all_crossings.size());
  for (double c : all_crossings)
    if (c >= s_window) m.crossings.push_back(c);
  m.side_changes = static_cast<int>(m.crossings.size());

  // window statistics
  double sum = 0.0, sum2 = 0.0, mx = 0.0;
  m.window_s_min = m.window_s_max = kNaN;
  for (const auto& p : path) {
    if (p.s < s_window) continue;
    if (m.samples == 0) m.window_s_min = p.s;
    m.window_s_max = p.s;
    ++m.samples;
    sum += p.n;
    sum2 += p.n * p.n;
    mx = std::max(mx, std::abs(p.n));
  }
  if (m.samples > 0) {
    m.mean_offset = sum / static_cast<double>(m.samples);
    m.rms_offset = std::sqrt(sum2 / static_cast<double>(m.samples));
    m.max_offset = mx;
  }

  const std::size_t nc = m.crossings.size();
  if (nc >= 2) {
    m.valid = true;
    m.wavelength = 2.0 * (m.crossings.back() - m.crossings.front()) / static_cast<double>(nc - 1);
    double asum = 0.0;
    for (std::size_t k = 0; k + 1 < nc; ++k) {
      double peak = 0.0;
      bool any = false;
      for (const auto& p : path)
        if (p.s > m.crossings[k] && p.s < m.crossings[k + 1] && (!any || std::abs(p.n) > std::abs(peak))) {
          peak = p.n;
          any = true;
        }
      if (any) {
        m.peaks.push_back(peak);
        asum += std::abs(peak);
      }
    }
    if (!m.peaks.empty()) m.amplitude = asum / static_cast<double>(m.peaks.size());
    if (D > 0.0) {
      m.wavelength_over_D = m.wavelength / D;
      m.amplitude_over_D = m.amplitude / D;
    }
  }
  return m;
}

TongueMetrics tongue_metrics(const std::vector<Crack>& cracks, double origin, double min_width) {
  TongueMetrics t;
  // bins occupied by any crack
  std::vector<long> all_bins;
  for (const auto& c : cracks)
    for (const auto& p : c.path) all_bins.push_back(p.bin);
  std::sort(all_bins.begin(), all_bins.end());
  all_bins.erase(std::unique(all_bins.begin(), all_bins.end()), all_bins.end());

  // distinct common bins of a pair: (index in a, index in b)
  auto common = [](const Crack& a, const Crack& b) {
    std::vector<std::pair<std::size_t, std::size_t>> out;
    std::size_t i = 0, j = 0;
    while (i < a.path.size() && j < b.path.size()) {
      if (a.path[i].bin < b.path[j].bin) {
        ++i;
      } else if (b.path[j].bin < a.path[i].bin) {
        ++j;
      } else {
        if (a.path[i].n != b.path[j].n || a.path[i].s != b.path[j].s) out.emplace_back(i, j);
        ++i;
        ++j;
      }
    }
    return out;
  };
  std::size_t best = 0;
  int bi = -1, bj = -1;
  for (std::size_t i = 0; i < cracks.size(); ++i)
    for (std::size_t j = i + 1; j < cracks.size(); ++j) {
      const std::size_t c = common(cracks[i], cracks[j]).size();
      if (c > best) {
        best = c;
        bi = static_cast<int>(i);
        bj = static_cast<int>(j);
      }
    }
  if (bi < 0 || best < 3) return t;
  if (cracks[static_cast<std::size_t>(bi)].mean_n > cracks[static_cast<std::size_t>(bj)].mean_n) std::swap(bi, bj);
  t.lower = bi;
  t.upper = bj;
  const Crack& lo = cracks[static_cast<std::size_t>(bi)];
  const Crack& up = cracks[static_cast<std::size_t>(bj)];
  const auto pairs = common(lo, up);
  t.common_bins = pairs.size();
  t.two_front_fraction = all_bins.empty() ? 0.0 : static_cast<double>(pairs.size()) / static_cast<double>(all_bins.size());
  t.origin = std::isfinite(origin) ? origin : std::min(lo.s_min, up.s_min);
  t.valid = true;

  double wsum = 0.0;
  t.max_width = 0.0;
  std::vector<double> lx, lw;
  for (const auto& [i, j] : pairs) {
    const double x = 0.5 * (lo.path[i].s + up.path[j].s) - t.origin;
    const double w = up.path[j].n - lo.path[i].n;
    t.x.push_back(x);
    t.w.push_back(w);
    wsum += w;
    t.max_width = std::max(t.max_width, w);
    if (x > 0.0 && w > 0.0 && w >= min_width) {
      lx.push_back(std::log(x));
      lw.push_back(std::log(w));
    }
  }
  t.mean_width = wsum / static_cast<double>(pairs.size());
  t.width_at_start = t.w.front();
  t.fit_points = lx.size();
  if (lx.size() >= 3) {
    const double n = static_cast<double>(lx.size());
    const double mx = std::accumulate(lx.begin(), lx.end(), 0.0) / n;
    const double my = std::accumulate(lw.begin(), lw.end(), 0.0) / n;
    double sxx = 0.0, sxy = 0.0, syy = 0.0, s34 = 0.0;
    for (std::size_t k = 0; k < lx.size(); ++k) {
      sxx += (lx[k] - mx) * (lx[k] - mx);
      sxy += (lx[k] - mx) * (lw[k] - my);
      syy += (lw[k] - my) * (lw[k] - my);
      s34 += lw[k] - 0.75 * lx[k];
    }
    t.prefactor_34 = std::exp(s34 / n);
    if (sxx > 0.0) {
      t.exponent = sxy / sxx;
      t.prefactor = std::exp(my - t.exponent * mx);
      t.r2 = syy > 0.0 ? (sxy * sxy) / (sxx * syy) : 1.0;
    }
  }
  return t;
}

PetalMetrics petal_metrics(const std::vector<CrackPoint>& points, const Eigen::Vector2d& axis, double h,
                           const Options& opt) {
  PetalMetrics pm;
  const int nb = std::max(8, opt.petal_bins);
  pm.histogram.assign(static_cast<std::size_t>(nb), 0.0);
  if (points.empty()) return pm;

  std::vector<double> r(points.size()), th(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double dx = points[i].x - axis.x(), dy = points[i].y - axis.y();
    r[i] = std::hypot(dx, dy);
    th[i] = wrap360(std::atan2(dy, dx) * 180.0 / kPi);
  }
  if (std::isfinite(opt.petal_r_min)) {
    pm.r_min = opt.petal_r_min;
  } else {
    std::vector<double> rs = r;
    const std::size_t q = static_cast<std::size_t>(0.95 * static_cast<double>(rs.size() - 1));
    std::nth_element(rs.begin(), rs.begin() + static_cast<std::ptrdiff_t>(q), rs.end());
    pm.r_min = std::max(3.0 * h, 0.2 * rs[q]);
  }
  std::vector<std::size_t> used;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (r[i] > pm.r_min) used.push_back(i);
  pm.points_used = used.size();
  if (used.empty()) return pm;

  // histogram and circular Gaussian smoothing (σ = 1 bin)
  const double bw = 360.0 / nb;
  std::vector<double> raw(static_cast<std::size_t>(nb), 0.0);
  for (std::size_t i : used) raw[static_cast<std::size_t>(std::min(nb - 1, static_cast<int>(th[i] / bw)))] += 1.0;
  for (int i = 0; i < nb; ++i) {
    double acc = 0.0, wsum = 0.0;
    for (int k = -3; k <= 3; ++k) {
      const double w = std::exp(-0.5 * k * k);
      acc += w * raw[static_cast<std::size_t>(((i + k) % nb + nb) % nb)];
      wsum += w;
    }
    pm.histogram[static_cast<std::size_t>(i)] = acc / wsum;
  }
  const auto& hs = pm.histogram;
  const double hmax = *std::max_element(hs.begin(), hs.end());
  std::vector<int> cand;
  for (int i = 0; i < nb; ++i) {
    const double c = hs[static_cast<std::size_t>(i)];
    const double l = hs[static_cast<std::size_t>((i + nb - 1) % nb)];
    const double rr = hs[static_cast<std::size_t>((i + 1) % nb)];
    if (c > l && c >= rr && c >= opt.petal_min_peak_fraction * hmax) cand.push_back(i);
  }
  std::stable_sort(cand.begin(), cand.end(),
                   [&](int a, int b) { return hs[static_cast<std::size_t>(a)] > hs[static_cast<std::size_t>(b)]; });
  std::vector<double> peaks;
  for (int i : cand) {
    const double a = (i + 0.5) * bw;
    bool ok = true;
    for (double p : peaks)
      if (angle_distance(a, p) < opt.petal_min_separation_deg) ok = false;
    if (ok) peaks.push_back(a);
  }
  std::sort(peaks.begin(), peaks.end());
  if (peaks.empty()) return pm;

  // assign points, refine angles, tip radii
  const double half = 0.5 * opt.petal_min_separation_deg;
  std::vector<std::vector<std::size_t>> members(peaks.size());
  for (std::size_t i : used) {
    std::size_t best = 0;
    double bd = 1e300;
    for (std::size_t k = 0; k < peaks.size(); ++k) {
      const double d = angle_distance(th[i], peaks[k]);
      if (d < bd) {
        bd = d;
        best = k;
      }
    }
    if (bd <= half) members[best].push_back(i);
  }
  struct Petal {
    double angle, tip;
    std::size_t n;
  };
  std::vector<Petal> petals;
  for (std::size_t k = 0; k < peaks.size(); ++k) {
    if (members[k].empty()) continue;
    double cs = 0.0, sn = 0.0;
    std::vector<Eigen::Vector2d> xy;
    std::size_t inner = 0;
    for (std::size_t q = 0; q < members[k].size(); ++q) {
      const std::size_t i = members[k][q];
      cs += std::cos(th[i] * kPi / 180.0);
      sn += std::sin(th[i] * kPi / 180.0);
      xy.emplace_back(points[i].x, points[i].y);
      if (r[i] < r[members[k][inner]]) inner = q;
    }
    // tip: outermost point linked (in 2D) to the innermost one
    const std::vector<int> comp = connected_components(xy, opt.link_distance);
    double tip = 0.0;
    for (std::size_t q = 0; q < members[k].size(); ++q)
      if (comp[q] == comp[inner]) tip = std::max(tip, r[members[k][q]]);
    petals.push_back({wrap360(std::atan2(sn, cs) * 180.0 / kPi), tip, members[k].size()});
  }
  std::sort(petals.begin(), petals.end(), [](const Petal& a, const Petal& b) { return a.angle < b.angle; });
  pm.count = static_cast<int>(petals.size());
  pm.valid = pm.count > 0;
  for (const auto& p : petals) {
    pm.angles_deg.push_back(p.angle);
    pm.tip_radius.push_back(p.tip);
    pm.petal_points.push_back(p.n);
  }
  if (pm.count >= 2) {
    pm.spacing_deviation_deg = 0.0;
    const double ideal = 360.0 / pm.count;
    for (int k = 0; k < pm.count; ++k) {
      const double a = pm.angles_deg[static_cast<std::size_t>(k)];
      const double b = pm.angles_deg[static_cast<std::size_t>((k + 1) % pm.count)];
      const double d = wrap360(b - a);
      pm.spacing_deviation_deg = std::max(pm.spacing_deviation_deg, std::abs(d - ideal));
    }
  }
  return pm;
}

TipLead tip_lead(const std::vector<CrackPoint>& points, const PathFrame& frame, double D, double from) {
  TipLead t;
  if (!(D > 0.0)) return t;
  std::vector<const CrackPoint*> near;
  for (const CrackPoint& p : points)
    if (std::abs(frame.n(p.x, p.y)) <= D && std::isfinite(p.tool_displacement)) near.push_back(&p);
  if (near.empty()) return t;
  std::stable_sort(near.begin(), near.end(),
                   [](const CrackPoint* a, const CrackPoint* b) { return a->tool_displacement < b->tool_displacement; });
  const double u0 = near.front()->tool_displacement, u1 = near.back()->tool_displacement;
  const double u_from = u0 + from * (u1 - u0);
  double tip = -std::numeric_limits<double>::infinity();
  std::vector<double> lead;
  for (const CrackPoint* p : near) {
    tip = std::max(tip, frame.s(p->x, p->y));
    if (p->tool_displacement >= u_from) lead.push_back(tip - (p->tool_displacement + 0.5 * D));
  }
  t.samples = lead.size();
  if (lead.size() < 10) return t;
  std::sort(lead.begin(), lead.end());
  auto q = [&](double f) { return lead[static_cast<std::size_t>(f * static_cast<double>(lead.size() - 1) + 0.5)]; };
  t.valid = true;
  t.median = q(0.5);
  t.p10 = q(0.1);
  t.p90 = q(0.9);
  t.median_over_D = t.median / D;
  return t;
}

}  // namespace tearlab::validation
