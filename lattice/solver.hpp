#pragma once
// The lattice solver as seen by the front end: a scenario and its random lattice in, the run's
// output files and a result out.
//
// Writes into `out_dir` (layout of apps/run_dir.hpp): series.pvd + frames/, history.csv (one
// row per output.history_interval of tool travel), crack_path.csv (one row per broken bond:
// reference midpoint, time, tool travel, mode 1 = tensile, 2 = shear).

#include <cstdint>
#include <filesystem>
#include <string>

#include "io/run_log.hpp"
#include "io/scenario.hpp"
#include "lattice/dynamics.hpp"

namespace tearlab::meshing {
struct Lattice;
}

namespace tearlab::lattice {

struct LatticeRunResult {
  std::int64_t steps = 0;
  double dt = 0, time = 0, wall_s = 0, tool_travel = 0;
  std::int64_t sites = 0, bonds = 0, broken = 0, frames = 0, neighbour_rebuilds = 0;
  double bond_updates_per_s = 0;
  EnergyBudget budget;
  double balance_error_relative = 0;  // |balance error| / tool work
};

/// Model and dynamics parameters of a scenario (used by the solver and by tests).
Model model_from_scenario(const io::Scenario& s, const meshing::Lattice& lat);
DynamicsParams dynamics_from_scenario(const io::Scenario& s, const Model& m);

/// Runs the scenario to the end of the tool's travel. Throws std::runtime_error on a blow-up.
LatticeRunResult run_lattice(const io::Scenario& s, const meshing::Lattice& lat,
                             const std::filesystem::path& out_dir, io::RunLog& log);

}  // namespace tearlab::lattice
