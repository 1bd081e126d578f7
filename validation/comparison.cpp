#include "validation/comparison.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "io/csv_writer.hpp"
#include "io/json_summary.hpp"

namespace tearlab::validation {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

struct Sample {
  Eigen::Vector2d p;
  double w;
};

std::vector<Sample> sample_trace(const std::vector<Polyline>& trace, double spacing) {
  std::vector<Sample> s;
  double total = 0.0;
  for (const auto& line : trace) {
    for (std::size_t i = 0; i < line.size(); ++i) {
      s.push_back({line[i], 0.0});
      if (i + 1 == line.size()) break;
      const Eigen::Vector2d a = line[i], b = line[i + 1];
      const double len = (b - a).norm();
      if (!(len > 0.0)) continue;
      const int n = std::max(1, static_cast<int>(std::ceil(len / spacing)));
      for (int k = 0; k < n; ++k) s.push_back({a + ((k + 0.5) / n) * (b - a), len / n});
      total += len;
    }
  }
  if (!(total > 0.0))
    for (auto& x : s) x.w = 1.0;
  return s;
}

double trace_length(const std::vector<Polyline>& trace) {
  double l = 0.0;
  for (const auto& line : trace)
    for (std::size_t i = 0; i + 1 < line.size(); ++i) l += (line[i + 1] - line[i]).norm();
  return l;
}

void directed(const std::vector<Sample>& a, const std::vector<Polyline>& b, double& mean, double& max) {
  double sw = 0.0, sd = 0.0;
  max = 0.0;
  for (const auto& s : a) {
    const double d = distance_to_trace(s.p, b);
    sw += s.w;
    sd += s.w * d;
    max = std::max(max, d);
  }
  mean = sw > 0.0 ? sd / sw : kNaN;
}

bool trace_empty(const std::vector<Polyline>& t) {
  for (const auto& l : t)
    if (!l.empty()) return false;
  return true;
}

ComparedRun side(const RunRecord& r) {
  ComparedRun c;
  const RunMetrics& m = r.metrics;
  c.dir = r.dir;
  c.label = r.solver;
  c.solver = r.solver;
  c.exit_status = r.exit_status;
  c.crack_count = m.crack_count;
  c.morphology = m.morphology.label;
  c.morphology_reason = m.morphology.reason;
  c.peak_force = m.force.peak_push;
  c.mean_force = m.force.mean_push;
  c.dissipated = m.toughness.dissipated;
  c.crack_length = m.total_crack_length;
  c.wavelength = m.oscillation.wavelength;
  c.amplitude = m.oscillation.amplitude;
  c.tongue_mean_width = m.tongue.mean_width;
  c.petals = m.petals.count;
  c.wall_time_s = r.wall_time_s;
  c.energies = summary_energies(r);
  c.trace = crack_trace(m);
  return c;
}

std::string fmt_num(double v, const char* spec = "{:.4g}") {
  return std::isfinite(v) ? fmt::format(fmt::runtime(spec), v) : std::string("—");
}

json trace_json(const std::vector<Polyline>& t) {
  json a = json::array();
  for (const auto& line : t) {
    json l = json::array();
    for (const auto& p : line) l.push_back(json::array({num(p.x()), num(p.y())}));
    a.push_back(std::move(l));
  }
  return a;
}

json side_json(const ComparedRun& c) {
  return {{"label", c.label},
          {"dir", c.dir.string()},
          {"solver", c.solver},
          {"exit_status", c.exit_status},
          {"crack_count", c.crack_count},
          {"morphology", to_string(c.morphology)},
          {"morphology_code", static_cast<int>(c.morphology)},
          {"morphology_reason", c.morphology_reason},
          {"peak_force", num(c.peak_force)},
          {"mean_force", num(c.mean_force)},
          {"dissipated", num(c.dissipated)},
          {"crack_length", num(c.crack_length)},
          {"wavelength", num(c.wavelength)},
          {"amplitude", num(c.amplitude)},
          {"tongue_mean_width", num(c.tongue_mean_width)},
          {"petals", c.petals},
          {"wall_time_s", num(c.wall_time_s)},
          {"energy", c.energies},
          {"trace", trace_json(c.trace)}};
}

double energy_value(const json& e, const std::string& k) {
  return e.contains(k) && e[k].is_number() ? e[k].get<double>() : kNaN;
}

std::vector<std::string> energy_keys(const Comparison& c) {
  std::vector<std::string> keys;
  for (const json* e : {&c.a.energies, &c.b.energies})
    for (const auto& [k, v] : e->items())
      if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  return keys;  // nlohmann::json objects iterate sorted; A's keys, then B's extra ones
}

}  // namespace

std::vector<Polyline> crack_trace(const RunMetrics& m) {
  std::vector<Polyline> t;
  if (m.perforation) {
    const Eigen::Vector2d axis(m.setup.tool_start.x(), m.setup.tool_start.y());
    const double r0 = std::isfinite(m.petals.r_min) ? m.petals.r_min : 0.0;
    for (std::size_t k = 0; k < m.petals.angles_deg.size() && k < m.petals.tip_radius.size(); ++k) {
      const double th = m.petals.angles_deg[k] * kPi / 180.0;
      const Eigen::Vector2d e(std::cos(th), std::sin(th));
      const double r1 = std::max(r0, m.petals.tip_radius[k]);
      t.push_back({axis + r0 * e, axis + r1 * e});
    }
    return t;
  }
  for (const auto& c : m.fronts.cracks) {
    Polyline line;
    for (const auto& p : c.path) line.emplace_back(p.x, p.y);
    if (!line.empty()) t.push_back(std::move(line));
  }
  return t;
}

double distance_to_trace(const Eigen::Vector2d& p, const std::vector<Polyline>& trace) {
  double best = kInf;
  for (const auto& line : trace) {
    if (line.size() == 1) best = std::min(best, (line[0] - p).norm());
    for (std::size_t i = 0; i + 1 < line.size(); ++i) best = std::min(best, segment_distance(p, line[i], line[i + 1]));
  }
  return best;
}

PathDistance path_distance(const std::vector<Polyline>& a, const std::vector<Polyline>& b, double spacing) {
  if (!(spacing > 0.0)) throw std::invalid_argument("tearlab::validation::path_distance: spacing must be positive");
  PathDistance d;
  d.length_a = trace_length(a);
  d.length_b = trace_length(b);
  const bool ea = trace_empty(a), eb = trace_empty(b);
  if (ea && eb) {
    d.mean = d.hausdorff = d.mean_ab = d.mean_ba = d.max_ab = d.max_ba = 0.0;
    return d;
  }
  if (ea || eb) return d;
  directed(sample_trace(a, spacing), b, d.mean_ab, d.max_ab);
  directed(sample_trace(b, spacing), a, d.mean_ba, d.max_ba);
  d.mean = 0.5 * (d.mean_ab + d.mean_ba);
  d.hausdorff = std::max(d.max_ab, d.max_ba);
  return d;
}

double ratio(double b, double a) {
  if (!std::isfinite(a) || !std::isfinite(b) || a == 0.0) return kNaN;
  return b / a;
}

Comparison compare_runs(const RunRecord& a, const RunRecord& b, double spacing) {
  const double ha = a.metrics.setup.thickness, hb = b.metrics.setup.thickness;
  if (!(std::abs(ha - hb) <= 1e-9 * std::max(std::abs(ha), std::abs(hb))))
    throw std::invalid_argument(fmt::format("the runs have different sheet thickness ({} in '{}', {} in '{}')", ha,
                                            a.dir.string(), hb, b.dir.string()));
  Comparison c;
  c.scenario = a.name == b.name ? a.name : a.name + " / " + b.name;
  c.h = ha;
  c.spacing = spacing;
  c.a = side(a);
  c.b = side(b);
  if (c.a.label == c.b.label) {
    c.a.label += " (" + a.dir.filename().string() + ")";
    c.b.label += " (" + b.dir.filename().string() + ")";
    if (c.a.label == c.b.label) {
      c.a.label += " A";
      c.b.label += " B";
    }
  }
  PathDistance d = path_distance(c.a.trace, c.b.trace, spacing * c.h);
  for (double* v : {&d.mean, &d.hausdorff, &d.mean_ab, &d.mean_ba, &d.max_ab, &d.max_ba, &d.length_a, &d.length_b})
    *v /= c.h;
  c.path = d;
  c.peak_force_ratio = ratio(c.b.peak_force, c.a.peak_force);
  c.mean_force_ratio = ratio(c.b.mean_force, c.a.mean_force);
  c.dissipated_ratio = ratio(c.b.dissipated, c.a.dissipated);
  return c;
}

json to_json(const Comparison& c) {
  json j;
  j["units"] = "distances in h; forces in E h^2; energies in E h^3; ratios B/A";
  j["scenario"] = c.scenario;
  j["thickness"] = c.h;
  j["sampling_spacing_h"] = c.spacing;
  j["a"] = side_json(c.a);
  j["b"] = side_json(c.b);
  j["path_distance"] = {{"mean", num(c.path.mean)},       {"hausdorff", num(c.path.hausdorff)},
                        {"mean_ab", num(c.path.mean_ab)}, {"mean_ba", num(c.path.mean_ba)},
                        {"max_ab", num(c.path.max_ab)},   {"max_ba", num(c.path.max_ba)},
                        {"length_a", num(c.path.length_a)}, {"length_b", num(c.path.length_b)}};
  j["peak_force_ratio"] = num(c.peak_force_ratio);
  j["mean_force_ratio"] = num(c.mean_force_ratio);
  j["dissipated_ratio"] = num(c.dissipated_ratio);
  json en = json::array();
  for (const auto& k : energy_keys(c)) {
    const double ea = energy_value(c.a.energies, k), eb = energy_value(c.b.energies, k);
    en.push_back({{"name", k}, {"a", num(ea)}, {"b", num(eb)}, {"ratio", num(ratio(eb, ea))}});
  }
  j["energies"] = std::move(en);
  return j;
}

std::string to_markdown(const Comparison& c) {
  std::string s;
  s += fmt::format("# Comparison: {}\n\n", c.scenario);
  s += fmt::format("A = {} (`{}`, exit status {})  \nB = {} (`{}`, exit status {})\n\n", c.a.label, c.a.dir.string(),
                   c.a.exit_status.empty() ? "unknown" : c.a.exit_status, c.b.label, c.b.dir.string(),
                   c.b.exit_status.empty() ? "unknown" : c.b.exit_status);
  s += fmt::format("| quantity | {} | {} | B/A |\n|---|---|---|---|\n", c.a.label, c.b.label);
  s += fmt::format("| morphology | {} | {} | |\n", to_string(c.a.morphology), to_string(c.b.morphology));
  s += fmt::format("| crack count | {} | {} | |\n", c.a.crack_count, c.b.crack_count);
  s += fmt::format("| crack length [h] | {} | {} | {} |\n", fmt_num(c.a.crack_length), fmt_num(c.b.crack_length),
                   fmt_num(ratio(c.b.crack_length, c.a.crack_length), "{:.3f}"));
  s += fmt::format("| peak force [E h²] | {} | {} | {} |\n", fmt_num(c.a.peak_force), fmt_num(c.b.peak_force),
                   fmt_num(c.peak_force_ratio, "{:.3f}"));
  s += fmt::format("| mean force [E h²] | {} | {} | {} |\n", fmt_num(c.a.mean_force), fmt_num(c.b.mean_force),
                   fmt_num(c.mean_force_ratio, "{:.3f}"));
  s += fmt::format("| dissipated energy E_fracture + W_plastic [E h³] | {} | {} | {} |\n", fmt_num(c.a.dissipated),
                   fmt_num(c.b.dissipated), fmt_num(c.dissipated_ratio, "{:.3f}"));
  s += fmt::format("| oscillation wavelength λ [h] | {} | {} | |\n", fmt_num(c.a.wavelength), fmt_num(c.b.wavelength));
  s += fmt::format("| oscillation amplitude A [h] | {} | {} | |\n", fmt_num(c.a.amplitude), fmt_num(c.b.amplitude));
  s += fmt::format("| tongue mean width [h] | {} | {} | |\n", fmt_num(c.a.tongue_mean_width),
                   fmt_num(c.b.tongue_mean_width));
  s += fmt::format("| wall time [s] | {} | {} | |\n\n", fmt_num(c.a.wall_time_s, "{:.1f}"),
                   fmt_num(c.b.wall_time_s, "{:.1f}"));
  s += "| crack-path distance | value [h] |\n|---|---|\n";
  s += fmt::format("| mean (symmetric) | {} |\n| Hausdorff | {} |\n| mean A→B / B→A | {} / {} |\n"
                   "| max A→B / B→A | {} / {} |\n\n",
                   fmt_num(c.path.mean, "{:.3f}"), fmt_num(c.path.hausdorff, "{:.3f}"), fmt_num(c.path.mean_ab, "{:.3f}"),
                   fmt_num(c.path.mean_ba, "{:.3f}"), fmt_num(c.path.max_ab, "{:.3f}"), fmt_num(c.path.max_ba, "{:.3f}"));
  s += "Crack traces: the front polylines of the cracks (petal rays for perforation); distances as defined in "
       "docs/validation.md.\n\n";
  s += fmt::format("## Energies (summary.json, E h³)\n\n| energy | {} | {} | B/A |\n|---|---|---|---|\n", c.a.label,
                   c.b.label);
  for (const auto& k : energy_keys(c)) {
    const double ea = energy_value(c.a.energies, k), eb = energy_value(c.b.energies, k);
    s += fmt::format("| {} | {} | {} | {} |\n", k, fmt_num(ea), fmt_num(eb), fmt_num(ratio(eb, ea), "{:.3f}"));
  }
  s += fmt::format("\nMorphology A: {}  \nMorphology B: {}\n", c.a.morphology_reason, c.b.morphology_reason);
  return s;
}

void write_comparison(const fs::path& out_dir, const Comparison& c) {
  io::write_json_summary(out_dir / "comparison.json", to_json(c));
  io::atomic_write_file(out_dir / "comparison.md", to_markdown(c));
  std::vector<io::CsvColumn> cols = {{"path.mean_distance", "h"},
                                     {"path.hausdorff_distance", "h"},
                                     {"a.crack_count", "-"},
                                     {"b.crack_count", "-"},
                                     {"a.morphology_code", "-"},
                                     {"b.morphology_code", "-"},
                                     {"a.peak_force", "E h^2"},
                                     {"b.peak_force", "E h^2"},
                                     {"peak_force_ratio", "-"},
                                     {"a.mean_force", "E h^2"},
                                     {"b.mean_force", "E h^2"},
                                     {"mean_force_ratio", "-"},
                                     {"a.dissipated", "E h^3"},
                                     {"b.dissipated", "E h^3"},
                                     {"dissipated_ratio", "-"}};
  std::vector<double> row = {c.path.mean,
                             c.path.hausdorff,
                             static_cast<double>(c.a.crack_count),
                             static_cast<double>(c.b.crack_count),
                             static_cast<double>(static_cast<int>(c.a.morphology)),
                             static_cast<double>(static_cast<int>(c.b.morphology)),
                             c.a.peak_force,
                             c.b.peak_force,
                             c.peak_force_ratio,
                             c.a.mean_force,
                             c.b.mean_force,
                             c.mean_force_ratio,
                             c.a.dissipated,
                             c.b.dissipated,
                             c.dissipated_ratio};
  io::CsvWriter w(out_dir / "comparison.csv", std::move(cols),
                  {io::kNonDimensionalUnits, fmt::format("A: {} ({}), morphology {}", c.a.label, c.a.dir.string(),
                                                         to_string(c.a.morphology)),
                   fmt::format("B: {} ({}), morphology {}", c.b.label, c.b.dir.string(), to_string(c.b.morphology)),
                   "ratios are B/A; morphology codes: 0 no_crack, 1 straight, 2 oscillatory, 3 two_crack_tongue, "
                   "4 concertina, 5 petals"});
  w.write_row(row);
}

}  // namespace tearlab::validation
