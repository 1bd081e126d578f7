#include "apps/analyse.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>

#include "validation/analysis.hpp"
#include "validation/run_record.hpp"

namespace tearlab::app {

validation::Setup validation_setup(const io::Scenario& s) { return validation::setup_from_scenario(s); }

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
