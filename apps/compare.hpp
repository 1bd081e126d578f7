#pragma once
// `tearlab compare`: the lattice and the shell FEM solver on one scenario, or any two finished
// output directories, side by side (validation/comparison.hpp).
//
//   tearlab compare SCENARIO [--set k=v]... [--out DIR] [--threads N] [--jobs N] [--fresh]
//       runs SCENARIO with solver.kind = lattice into DIR/lattice and with solver.kind = fem into
//       DIR/fem (default DIR: out/compare/<scenario name>; children's logs in DIR/logs; finished
//       runs of an earlier compare with the same inputs are reused unless --fresh), then compares
//       them (A = lattice, B = fem). If a solver refuses the scenario (exit code 2) or fails, the
//       other run is kept, DIR/comparison.md says which one did not run and why, and the command
//       exits with 2 (refused) or 1 (failed).
//   tearlab compare DIR_A DIR_B [--out DIR]
//       compares two finished run directories (default DIR: out/compare/<A name>_vs_<B name>).
// Writes DIR/comparison.json, comparison.csv, comparison.md and, through scripts/plot_compare.py
// (matplotlib), DIR/crack_paths.png, DIR/force_displacement.png, DIR/energies.png (a missing
// Python or matplotlib skips the figures with a warning; --no-plots skips them).

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace tearlab::app {

struct CompareOptions {
  std::vector<std::string> inputs;  ///< SCENARIO, or DIR_A DIR_B
  std::vector<std::string> sets;
  std::string out;
  int threads = 1;                  ///< OpenMP threads per solver run
  int jobs = 1;                     ///< solver runs at a time
  double timeout_s = 0.0;           ///< per solver run (0: none)
  double spacing = 0.1;             ///< crack-trace sampling [h]
  bool fresh = false, no_plots = false, quiet = false;
};

/// Registers the `compare` subcommand on `app`, bound to `o`.
CLI::App* add_compare_command(CLI::App& app, CompareOptions& o);

/// Runs it; argv0 locates the tearlab executable for the solver runs. Returns the exit code.
int cmd_compare(const CompareOptions& o, const char* argv0);

}  // namespace tearlab::app
