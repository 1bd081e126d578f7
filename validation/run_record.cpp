#include "validation/run_record.hpp"

#include <stdexcept>

#include "io/json_summary.hpp"

namespace tearlab::validation {

namespace fs = std::filesystem;

Setup setup_from_scenario(const io::Scenario& s) {
  Setup v;
  v.sheet_length = s.sheet.length;
  v.sheet_width = s.sheet.width;
  v.thickness = s.sheet.thickness;
  v.notch_length = s.sheet.notch_length;
  v.notch_width = s.sheet.notch_width;
  v.notch_y = s.sheet.notch_y;
  v.tool_start = Eigen::Vector3d(s.tool.start[0], s.tool.start[1], s.tool.start[2]);
  v.tool_direction = Eigen::Vector3d(s.tool.direction[0], s.tool.direction[1], s.tool.direction[2]);
  v.tool_diameter = s.tool.shape == "cylinder" ? s.tool.diameter : (s.tool.shape == "blade" ? s.tool.blade_width : 0.0);
  return v;
}

RunRecord load_run(const fs::path& dir, const Options& options) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw std::runtime_error("'" + dir.string() + "' is not a run directory");
  const fs::path toml = dir / "scenario.resolved.toml";
  if (!fs::exists(toml, ec))
    throw std::runtime_error("'" + dir.string() + "' holds no scenario.resolved.toml (not a tearlab run directory)");
  RunRecord r;
  r.dir = dir;
  r.scenario = io::load_scenario(toml.string());
  r.solver = r.scenario.solver_kind;
  r.name = dir.filename().string();
  const fs::path summary = dir / "summary.json";
  if (fs::exists(summary, ec)) {
    r.summary = io::read_json_file(summary);
    if (r.summary.is_object()) {
      if (r.summary.contains("solver") && r.summary["solver"].is_string()) r.solver = r.summary["solver"];
      if (r.summary.contains("exit_status") && r.summary["exit_status"].is_string())
        r.exit_status = r.summary["exit_status"];
      if (r.summary.contains("scenario") && r.summary["scenario"].is_string() &&
          !r.summary["scenario"].get<std::string>().empty())
        r.name = fs::path(r.summary["scenario"].get<std::string>()).stem().string();
      if (r.summary.contains("wall_time_s") && r.summary["wall_time_s"].is_number())
        r.wall_time_s = r.summary["wall_time_s"];
    }
  }
  r.metrics = analyse_directory(dir, setup_from_scenario(r.scenario), options);
  return r;
}

nlohmann::json summary_energies(const RunRecord& run) {
  nlohmann::json e = nlohmann::json::object();
  if (!run.summary.is_object() || !run.summary.contains("energy") || !run.summary["energy"].is_object()) return e;
  for (const auto& [k, v] : run.summary["energy"].items())
    if (v.is_number()) e[k] = v;
  return e;
}

}  // namespace tearlab::validation
