#pragma once
// `tearlab validate [--quick]`: the paper's experiments (validation/plan.hpp) with each solver,
// and a report against the paper (validation/report.hpp), docs/validation.md.
//
//   OUT/report.md, report.json, table.csv    the report, its data, the summary table
//   OUT/figures/*.png                        scripts/plot_validation.py (matplotlib)
//   OUT/runs/<case>/<solver>/                each run's output directory (+ metrics.json/csv)
//   OUT/logs/<case>.<solver>.log|.cmd        each child's output and identity (apps/harness.hpp)
// Default OUT: out/validate_quick (--quick) or out/validate. Independent runs go --jobs N at a
// time; a second call resumes: finished runs are reused, interrupted ones continued (--fresh
// reruns everything). A solver other than the lattice that refuses or fails a case is reported
// ("not run: <reason>") without failing the command.
// --set k=v adds an override to every case (e.g. sheet.seed=2: an independent measurement).
// --seeds N runs every cylinder case on sheet seeds 1..N (case ids <id>_seed<k>); the phase
// diagram and the transition rows then count every seed. --phase-D and --phase-ratio replace the
// phase diagram's columns (D/h) and rows ((σ_y/E)/γ_s, "inf": brittle); --cases phase selects the
// grid's cases, and a case id selects its seed copies too.
// Golden references (quick plan): validation/reference/<case>.<solver>.ref. --check-reference
// compares each golden case to its file (exit code 1 on a mismatch or a missing lattice file);
// --update-reference rewrites the files of the runs that finished.
// Exit codes: 0; 1 when a lattice run failed or a reference check failed; 2 bad options;
// 128 + signal when stopped.

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace tearlab::app {

struct ValidateOptions {
  bool quick = false;
  int jobs = 1;
  int threads = 1;
  std::string out;
  std::vector<std::string> solvers{"lattice", "fem"};
  std::vector<std::string> cases;   ///< ids; "golden", "phase": those cases; empty: all
  int seeds = 1;                    ///< sheet seeds of every cylinder case
  std::vector<std::string> phase_D, phase_ratio;  ///< the phase grid's columns and rows (empty: the plan's)
  std::vector<std::string> sets;    ///< extra overrides for every case (e.g. sheet.seed=2)
  double case_timeout_s = 0.0;
  std::string reference_dir;        ///< default: <source>/validation/reference
  bool check_reference = false, update_reference = false, fresh = false, no_plots = false, quiet = false;
  bool list = false;                ///< print the plan and exit
};

CLI::App* add_validate_command(CLI::App& app, ValidateOptions& o);

int cmd_validate(const ValidateOptions& o, const char* argv0);

}  // namespace tearlab::app
