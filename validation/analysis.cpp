#include "validation/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "io/csv_writer.hpp"
#include "io/json_summary.hpp"

namespace tearlab::validation {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// A double as JSON: null when not finite.
json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json nums(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(num(x));
  return a;
}

json polyline(const std::vector<FrontPoint>& path) {
  json a = json::array();
  for (const auto& p : path) a.push_back(json::array({num(p.x), num(p.y)}));
  return a;
}

/// Pipeline step 4: d s_tip / d u over the bonds broken at u >= u_from (kept clusters only).
double tip_advance_ratio(const std::vector<CrackPoint>& pts, const CrackFronts& fronts, const PathFrame& frame,
                         double u_from) {
  std::vector<std::pair<double, double>> us;  // (u, s)
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (fronts.label[i] >= 0) us.emplace_back(pts[i].tool_displacement, frame.s(pts[i].x, pts[i].y));
  std::sort(us.begin(), us.end());
  std::vector<double> u, s;
  double tip = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < us.size(); ++i) {
    tip = std::max(tip, us[i].second);
    if (us[i].first < u_from) continue;
    if (!u.empty() && u.back() == us[i].first) {
      s.back() = tip;
    } else {
      u.push_back(us[i].first);
      s.push_back(tip);
    }
  }
  if (u.size() < 3) return kNaN;
  const double n = static_cast<double>(u.size());
  double mu = 0.0, ms = 0.0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    mu += u[i];
    ms += s[i];
  }
  mu /= n;
  ms /= n;
  double suu = 0.0, sus = 0.0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    suu += (u[i] - mu) * (u[i] - mu);
    sus += (u[i] - mu) * (s[i] - ms);
  }
  return suu > 0.0 ? sus / suu : kNaN;
}

}  // namespace

RunMetrics analyse(const std::vector<CrackPoint>& points, const History& history, const Setup& setup,
                   const Options& options) {
  RunMetrics m;
  m.setup = setup;
  double travel = kNaN;
  for (double u : history.tool_displacement)
    if (std::isfinite(u)) travel = std::isnan(travel) ? u : std::max(travel, u);
  m.options = resolve(options, setup, travel);
  const Options& o = m.options;
  const double h = setup.thickness;
  const Eigen::Vector3d d = unit_tool_direction(setup);
  const PathFrame frame = path_frame(setup);
  m.crack_points = points.size();
  m.perforation = std::abs(d.z()) >= o.petal_axis_cos;

  if (m.perforation) {
    m.petals = petal_metrics(points, Eigen::Vector2d(setup.tool_start.x(), setup.tool_start.y()), h, o);
    for (double r : m.petals.tip_radius) {
      m.total_crack_length += r;
      if (r >= o.min_cluster_extent) ++m.crack_count;
    }
  } else {
    m.fronts = extract_crack_fronts(points, frame, o);
    m.main = main_path(m.fronts.cracks, o.join_overlap);
    m.oscillation = oscillation_metrics(m.main, o.transient_length, o.side_hysteresis, setup.tool_diameter);
    m.tongue = tongue_metrics(m.fronts.cracks, o.tongue_origin, o.tongue_min_width);
    m.tip_lead = tip_lead(points, frame, setup.tool_diameter);
    for (const auto& c : m.fronts.cracks) {
      m.total_crack_length += c.length;
      if (c.length >= o.min_cluster_extent) ++m.crack_count;
    }
  }

  m.force = force_metrics(history, d, o.force_transient, o.min_periodicity, o.min_periods);
  m.toughness = toughness(history, m.total_crack_length, h);

  if (!m.perforation) {
    auto& c = m.concertina;
    c.fold_period_tool_travel = m.force.period.period;
    c.tip_advance_ratio = tip_advance_ratio(points, m.fronts, frame, o.force_transient);
    c.fold_wavelength =
        std::isfinite(c.tip_advance_ratio) ? c.fold_period_tool_travel * c.tip_advance_ratio : c.fold_period_tool_travel;
    if (m.tongue.valid) {
      c.mean_tongue_width = m.tongue.mean_width;
      if (c.mean_tongue_width > 0.0)
        c.c_lambda = c.fold_wavelength / (std::pow(c.mean_tongue_width, 2.0 / 3.0) * std::cbrt(h));
    }
  }

  MorphologyInputs in;
  in.tool_direction = d;
  in.petal_count = m.petals.count;
  in.cracks = m.crack_count;
  in.two_front_fraction = m.tongue.valid ? m.tongue.two_front_fraction : 0.0;
  in.side_changes = m.oscillation.side_changes;
  in.amplitude = m.oscillation.amplitude;
  in.tool_diameter = setup.tool_diameter;
  in.side_hysteresis = o.side_hysteresis;
  in.force_periodic = m.force.period.periodic;
  in.plastic_fraction = m.toughness.plastic_fraction;
  m.morphology = classify(in, o);
  return m;
}

RunMetrics analyse_directory(const fs::path& out_dir, const Setup& setup, const Options& options) {
  const fs::path cp = out_dir / "crack_path.csv";
  std::vector<CrackPoint> pts;
  std::error_code ec;
  if (fs::exists(cp, ec)) pts = read_crack_points(cp);
  const fs::path hp = out_dir / "history.csv";
  if (!fs::exists(hp, ec))
    throw std::runtime_error("tearlab::validation::analyse_directory: no history.csv in '" + out_dir.string() + "'");
  return analyse(pts, read_history(hp), setup, options);
}

json to_json(const RunMetrics& m, bool include_polylines) {
  json j;
  j["units"] = "lengths in h (the CSV length unit), forces in E h^2, energies in E h^3, toughness in E h";
  const Setup& s = m.setup;
  j["setup"] = {{"sheet_length", num(s.sheet_length)},
                {"sheet_width", num(s.sheet_width)},
                {"thickness", num(s.thickness)},
                {"notch_length", num(s.notch_length)},
                {"notch_width", num(s.notch_width)},
                {"notch_y", num(s.notch_y)},
                {"tool_start", {num(s.tool_start.x()), num(s.tool_start.y()), num(s.tool_start.z())}},
                {"tool_direction", {num(s.tool_direction.x()), num(s.tool_direction.y()), num(s.tool_direction.z())}},
                {"tool_diameter", num(s.tool_diameter)}};
  const Options& o = m.options;
  j["options"] = {{"link_distance", num(o.link_distance)},
                  {"min_cluster_points", o.min_cluster_points},
                  {"min_cluster_extent", num(o.min_cluster_extent)},
                  {"bin_width", num(o.bin_width)},
                  {"band_gap", num(o.band_gap)},
                  {"min_band_points", o.min_band_points},
                  {"two_band_fraction", num(o.two_band_fraction)},
                  {"join_overlap", num(o.join_overlap)},
                  {"transient_length", num(o.transient_length)},
                  {"side_hysteresis", num(o.side_hysteresis)},
                  {"tongue_origin", num(o.tongue_origin)},
                  {"tongue_min_width", num(o.tongue_min_width)},
                  {"petal_r_min", num(o.petal_r_min)},
                  {"petal_bins", o.petal_bins},
                  {"petal_min_separation_deg", num(o.petal_min_separation_deg)},
                  {"petal_min_peak_fraction", num(o.petal_min_peak_fraction)},
                  {"force_transient", num(o.force_transient)},
                  {"min_periodicity", num(o.min_periodicity)},
                  {"min_periods", num(o.min_periods)},
                  {"petal_axis_cos", num(o.petal_axis_cos)},
                  {"two_front_fraction", num(o.two_front_fraction)},
                  {"oscillation_min_amplitude", num(o.oscillation_min_amplitude)},
                  {"oscillation_min_side_changes", o.oscillation_min_side_changes},
                  {"concertina_min_plastic_fraction", num(o.concertina_min_plastic_fraction)}};

  json cr;
  cr["points"] = m.crack_points;
  cr["clusters_found"] = m.fronts.clusters_found;
  cr["clusters_kept"] = m.fronts.clusters.size();
  cr["noise_points"] = m.fronts.noise_points;
  cr["count"] = m.crack_count;
  cr["total_length"] = num(m.total_crack_length);
  cr["bin_width"] = num(m.fronts.bin_width);
  json list = json::array();
  for (const auto& c : m.fronts.cracks) {
    json e = {{"cluster", c.cluster}, {"side", c.side},          {"points", c.points}, {"s_min", num(c.s_min)},
              {"s_max", num(c.s_max)}, {"length", num(c.length)}, {"mean_n", num(c.mean_n)}};
    if (include_polylines) e["polyline"] = polyline(c.path);
    list.push_back(std::move(e));
  }
  cr["list"] = std::move(list);
  if (include_polylines) cr["main_path"] = polyline(m.main);
  j["cracks"] = std::move(cr);

  if (m.perforation) {
    j["oscillation"] = nullptr;
    j["tongue"] = nullptr;
    j["tip_lead"] = nullptr;
  } else {
    const auto& os = m.oscillation;
    j["oscillation"] = {{"valid", os.valid},
                        {"samples", os.samples},
                        {"window_s", {num(os.window_s_min), num(os.window_s_max)}},
                        {"hysteresis", num(os.hysteresis)},
                        {"side_changes", os.side_changes},
                        {"side_changes_total", os.side_changes_total},
                        {"crossings_s", nums(os.crossings)},
                        {"peaks_n", nums(os.peaks)},
                        {"wavelength", num(os.wavelength)},
                        {"amplitude", num(os.amplitude)},
                        {"wavelength_over_D", num(os.wavelength_over_D)},
                        {"amplitude_over_D", num(os.amplitude_over_D)},
                        {"mean_offset", num(os.mean_offset)},
                        {"rms_offset", num(os.rms_offset)},
                        {"max_offset", num(os.max_offset)}};
    const auto& tl = m.tip_lead;
    j["tip_lead"] = {{"valid", tl.valid}, {"samples", tl.samples},         {"median", num(tl.median)},
                     {"p10", num(tl.p10)},   {"p90", num(tl.p90)}, {"median_over_D", num(tl.median_over_D)}};
    const auto& t = m.tongue;
    json tj = {{"valid", t.valid},
               {"lower_crack", t.lower},
               {"upper_crack", t.upper},
               {"common_bins", t.common_bins},
               {"two_front_fraction", num(t.two_front_fraction)},
               {"origin_s", num(t.origin)},
               {"fit_points", t.fit_points},
               {"prefactor", num(t.prefactor)},
               {"exponent", num(t.exponent)},
               {"r2", num(t.r2)},
               {"prefactor_34", num(t.prefactor_34)},
               {"c_theta", num(t.prefactor_34 / std::pow(s.thickness, 0.25))},
               {"mean_width", num(t.mean_width)},
               {"max_width", num(t.max_width)},
               {"width_at_start", num(t.width_at_start)}};
    if (include_polylines) {
      tj["x"] = nums(t.x);
      tj["w"] = nums(t.w);
    }
    j["tongue"] = std::move(tj);
  }
  if (m.perforation) {
    const auto& p = m.petals;
    json pj = {{"valid", p.valid},
               {"count", p.count},
               {"r_min", num(p.r_min)},
               {"points_used", p.points_used},
               {"angles_deg", nums(p.angles_deg)},
               {"tip_radius", nums(p.tip_radius)},
               {"petal_points", p.petal_points},
               {"spacing_deviation_deg", num(p.spacing_deviation_deg)}};
    if (include_polylines) pj["histogram"] = nums(p.histogram);
    j["petals"] = std::move(pj);
  } else {
    j["petals"] = nullptr;
  }
  const auto& f = m.force;
  j["force"] = {{"samples", f.samples},
                {"window_u", {num(f.window_from), num(f.window_to)}},
                {"mean_push", num(f.mean_push)},
                {"std_push", num(f.std_push)},
                {"peak_push", num(f.peak_push)},
                {"min_push", num(f.min_push)},
                {"peak_push_all", num(f.peak_push_all)},
                {"mean_magnitude", num(f.mean_magnitude)},
                {"peak_magnitude", num(f.peak_magnitude)},
                {"period", num(f.period.period)},
                {"period_method", "autocorrelation of the pushing force vs tool displacement"},
                {"periodicity", num(f.period.periodicity)},
                {"periods_in_window", num(f.period.periods_in_window)},
                {"periodic", f.period.periodic}};
  const auto& g = m.toughness;
  j["toughness"] = {{"E_fracture", num(g.E_fracture)},         {"W_plastic", num(g.W_plastic)},
                    {"dissipated", num(g.dissipated)},         {"crack_length", num(g.crack_length)},
                    {"Gamma", num(g.Gamma)},                   {"Gamma_fracture", num(g.Gamma_fracture)},
                    {"plastic_fraction", num(g.plastic_fraction)}};
  if (m.perforation) {
    j["concertina"] = nullptr;
  } else {
    const auto& c = m.concertina;
    j["concertina"] = {{"fold_period_tool_travel", num(c.fold_period_tool_travel)},
                       {"tip_advance_ratio", num(c.tip_advance_ratio)},
                       {"fold_wavelength", num(c.fold_wavelength)},
                       {"mean_tongue_width", num(c.mean_tongue_width)},
                       {"c_lambda", num(c.c_lambda)}};
  }
  j["morphology"] = {{"label", to_string(m.morphology.label)},
                     {"code", static_cast<int>(m.morphology.label)},
                     {"reason", m.morphology.reason}};
  return j;
}

json analyse_run(const fs::path& out_dir, const Setup& setup, const Options& options) {
  return to_json(analyse_directory(out_dir, setup, options));
}

std::vector<FlatMetric> flat_metrics(const RunMetrics& m) {
  const auto& os = m.oscillation;
  const auto& t = m.tongue;
  const auto& p = m.petals;
  const auto& f = m.force;
  const auto& g = m.toughness;
  const auto& c = m.concertina;
  const double D = m.setup.tool_diameter;
  auto b = [](bool v) { return v ? 1.0 : 0.0; };
  auto z = [](std::size_t v) { return static_cast<double>(v); };
  return {
      {"morphology_code", "-", static_cast<double>(static_cast<int>(m.morphology.label))},
      {"tool_diameter", "h", D},
      {"crack.points", "-", z(m.crack_points)},
      {"crack.clusters_kept", "-", z(m.fronts.clusters.size())},
      {"crack.noise_points", "-", z(m.fronts.noise_points)},
      {"crack.count", "-", z(m.crack_count)},
      {"crack.total_length", "h", m.total_crack_length},
      {"oscillation.valid", "-", b(os.valid)},
      {"oscillation.side_changes", "-", static_cast<double>(os.side_changes)},
      {"oscillation.side_changes_total", "-", static_cast<double>(os.side_changes_total)},
      {"oscillation.wavelength", "h", os.wavelength},
      {"oscillation.amplitude", "h", os.amplitude},
      {"oscillation.wavelength_over_D", "-", os.wavelength_over_D},
      {"oscillation.amplitude_over_D", "-", os.amplitude_over_D},
      {"oscillation.mean_offset", "h", os.mean_offset},
      {"oscillation.rms_offset", "h", os.rms_offset},
      {"tip_lead.median", "h", m.tip_lead.median},
      {"tip_lead.median_over_D", "-", m.tip_lead.median_over_D},
      {"tongue.valid", "-", b(t.valid)},
      {"tongue.two_front_fraction", "-", t.two_front_fraction},
      {"tongue.origin_s", "h", t.origin},
      {"tongue.prefactor", "-", t.prefactor},
      {"tongue.exponent", "-", t.exponent},
      {"tongue.r2", "-", t.r2},
      {"tongue.prefactor_34", "h^1/4", t.prefactor_34},
      {"tongue.mean_width", "h", t.mean_width},
      {"tongue.max_width", "h", t.max_width},
      {"petals.count", "-", static_cast<double>(p.count)},
      {"petals.spacing_deviation", "deg", p.spacing_deviation_deg},
      {"force.mean_push", "E h^2", f.mean_push},
      {"force.std_push", "E h^2", f.std_push},
      {"force.peak_push", "E h^2", f.peak_push},
      {"force.peak_push_all", "E h^2", f.peak_push_all},
      {"force.mean_magnitude", "E h^2", f.mean_magnitude},
      {"force.peak_magnitude", "E h^2", f.peak_magnitude},
      {"force.period", "h", f.period.period},
      {"force.periodicity", "-", f.period.periodicity},
      {"force.periodic", "-", b(f.period.periodic)},
      {"toughness.E_fracture", "E h^3", g.E_fracture},
      {"toughness.W_plastic", "E h^3", g.W_plastic},
      {"toughness.crack_length", "h", g.crack_length},
      {"toughness.Gamma", "E h", g.Gamma},
      {"toughness.Gamma_fracture", "E h", g.Gamma_fracture},
      {"toughness.plastic_fraction", "-", g.plastic_fraction},
      {"concertina.fold_period_tool_travel", "h", c.fold_period_tool_travel},
      {"concertina.tip_advance_ratio", "-", c.tip_advance_ratio},
      {"concertina.fold_wavelength", "h", c.fold_wavelength},
      {"concertina.c_lambda", "-", c.c_lambda},
  };
}

void write_metrics_json(const fs::path& path, const RunMetrics& metrics) {
  io::write_json_summary(path, to_json(metrics));
}

void write_metrics_csv(const fs::path& path, const RunMetrics& metrics) {
  const auto flat = flat_metrics(metrics);
  std::vector<io::CsvColumn> cols;
  std::vector<double> row;
  for (const auto& fm : flat) {
    cols.push_back({fm.name, fm.unit});
    row.push_back(fm.value);
  }
  std::vector<std::string> comments = {
      io::kNonDimensionalUnits,
      fmt::format("morphology: {} ({})", to_string(metrics.morphology.label),
                  static_cast<int>(metrics.morphology.label)),
      "morphology codes: 0 no_crack, 1 straight, 2 oscillatory, 3 two_crack_tongue, 4 concertina, 5 petals"};
  io::CsvWriter w(path, std::move(cols), std::move(comments));
  w.write_row(row);
}

}  // namespace tearlab::validation
