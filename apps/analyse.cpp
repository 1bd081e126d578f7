#include "apps/analyse.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>

#include "validation/analysis.hpp"

namespace tearlab::app {

validation::Setup validation_setup(const io::Scenario& s) {
  validation::Setup v;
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

int cmd_analyse(const std::filesystem::path& out_dir, bool quiet) {
  const std::filesystem::path resolved = out_dir / "scenario.resolved.toml";
  const io::Scenario s = io::load_scenario(resolved.string());
  const validation::RunMetrics m = validation::analyse_directory(out_dir, validation_setup(s));
  validation::write_metrics_json(out_dir / "metrics.json", m);
  validation::write_metrics_csv(out_dir / "metrics.csv", m);
  if (!quiet) {
    std::printf("%s\n", fmt::format("{}: morphology {} ({})", out_dir.string(),
                                    validation::to_string(m.morphology.label), m.morphology.reason)
                            .c_str());
    std::printf("%s\n", fmt::format("  cracks {}, broken bonds {}, crack length {:.1f} h", m.crack_count,
                                    m.crack_points, m.total_crack_length)
                            .c_str());
    std::printf("wrote %s and %s\n", (out_dir / "metrics.json").c_str(), (out_dir / "metrics.csv").c_str());
  }
  return 0;
}

}  // namespace tearlab::app
