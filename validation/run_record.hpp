#pragma once
// tearlab::validation — one finished run read back from its output directory, whichever solver
// wrote it (README.md "Outputs"):
//
//   OUT/scenario.resolved.toml   the scenario (geometry, material, tool)      required
//   OUT/history.csv              force and energy history                      required
//   OUT/crack_path.csv           broken bonds (lattice) / deleted elements     optional (no crack)
//   OUT/summary.json             exit_status, solver, wall time, "energy" {}    optional
//
// load_run() reads them and runs the metrics pipeline (analysis.hpp). Nothing here depends on a
// solver: the FEM writes the same files as the lattice.

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "io/scenario.hpp"
#include "validation/analysis.hpp"

namespace tearlab::validation {

/// The plain geometry of a scenario (Setup): sheet, notch, tool start and direction, and D = the
/// cylinder diameter, the blade width for a blade, 0 for a cone.
Setup setup_from_scenario(const io::Scenario& s);

/// A run directory with its metrics.
struct RunRecord {
  std::filesystem::path dir;
  std::string name;             ///< the scenario's name: stem of summary "scenario", else the directory name
  io::Scenario scenario;        ///< from OUT/scenario.resolved.toml
  nlohmann::json summary;       ///< OUT/summary.json (null when missing)
  std::string solver;           ///< summary "solver", else the scenario's solver.kind
  std::string exit_status;      ///< summary "exit_status" ("" when missing)
  double wall_time_s = kNaN;    ///< summary "wall_time_s"
  RunMetrics metrics;
};

/// Read `dir` (layout above) and analyse it with `options`. Throws std::runtime_error naming the
/// directory and the missing or unreadable file (io::SpecError for a bad scenario.resolved.toml).
RunRecord load_run(const std::filesystem::path& dir, const Options& options = {});

/// The summary's "energy" object (name -> value, E h^3), {} when absent. Non-numbers are skipped.
nlohmann::json summary_energies(const RunRecord& run);

}  // namespace tearlab::validation
