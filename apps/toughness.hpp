#pragma once
// `tearlab toughness`: the tearing toughness of a scenario's material, measured by both solvers
// the same way, on the steady trouser tear of validation/toughness.hpp.
//
//   tearlab toughness SCENARIO [--set k=v]... [--solvers lattice,fem] [--out DIR] [--threads N]
//                    [--length L] [--width W] [--slit S] [--opening D] [--window A B] [--fem-step S]
//
// The specimen takes the scenario's material (E, nu, density, material.yield_strain,
// material.fracture_strain), thickness, sheet.seed and sheet.imperfection, and each solver's
// numerics: the lattice its time step, damping and contact settings (solver.lattice.*; no tool,
// no substrate; the leg ends move at tool.speed each); the FEM its shell element, quadrature and
// failure rule (solver.fem.*, the crack band at solver.fem.band_size: the strip is meshed
// uniformly at that size) as a quasi-static shell problem, load steps of --fem-step h of
// opening (default band_size / 4).
//
// Writes DIR (default out/toughness/<scenario name>): scenario.resolved.toml, log.txt,
// toughness.csv (one row per solver: Gamma_work, Gamma_book [E h], force_mean [E h^2], the
// window's tip and opening range, wall time), and per solver DIR/<solver>/tear.csv (the samples:
// opening, tip, work of the pull, fracture, plastic) with the FEM's shell-problem outputs
// (history.csv, crack_path.csv, series.pvd) in DIR/fem. Prints Gamma/(E h) for each solver and
// their ratio. Exit code 1 when a solver's tear did not run through the window.

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "validation/toughness.hpp"

namespace tearlab::app {

struct ToughnessOptions {
  std::string scenario;
  std::vector<std::string> sets;
  std::string out;
  std::string solvers = "lattice,fem";
  int threads = 0;
  bool quiet = false, overwrite = false;
  validation::TrouserTear tear;
  std::vector<double> window;  ///< --window A B (empty: tear's defaults)
  double fem_step = 0;         ///< [h] of opening per FEM load step (0: band_size / 4)
};

CLI::App* add_toughness_command(CLI::App& app, ToughnessOptions& o);
int cmd_toughness(ToughnessOptions o);

}  // namespace tearlab::app
