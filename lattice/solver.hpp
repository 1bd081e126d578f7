#pragma once
// The lattice solver as seen by the front end: a scenario and its random lattice in, the run's
// output files and a result out.
//
// Writes into `out_dir` (layout of apps/run_dir.hpp): series.pvd + frames/, history.csv (one
// row per output.history_interval of tool travel), crack_path.csv (one row per broken bond:
// reference midpoint, time, tool travel, mode 1 = tensile, 2 = shear), and the checkpoint
// (lattice/checkpoint.hpp) every output.checkpoint_interval of tool travel or
// output.checkpoint_minutes of wall-clock time, whichever comes first, and when asked to stop.
//
// Restart (LatticeRunOptions::resume): the run continues from the checkpoint bitwise identically
// to the uninterrupted run (same OpenMP thread count); series.pvd is reopened keeping the frames
// up to the checkpoint time, history.csv and crack_path.csv keep their rows up to it (time is
// history's 1st and crack_path's 4th column) and grow from there, so the finished directory is
// the one an uninterrupted run leaves.

#include <csignal>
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
  std::int64_t checkpoints = 0;       // checkpoints written by this call
  std::int64_t resumed_from_step = -1;  // step of the checkpoint it continued from (-1: fresh run)
  bool interrupted = false;           // stopped by the stop flag (a checkpoint was written)
  int stop_signal = 0;                // the flag's value then (the signal number)
};

struct LatticeRunOptions {
  /// Checkpoint file (normally OUT/checkpoint.bin); empty: no checkpoints.
  std::filesystem::path checkpoint_file;
  /// Written into the checkpoint and required of it on resume: checkpoint_hash() of the text of
  /// OUT/scenario.resolved.toml.
  std::uint64_t scenario_hash = 0;
  /// Continue from checkpoint_file (throws CheckpointError when it does not fit the scenario).
  bool resume = false;
  /// Polled at every step boundary (e.g. set by a SIGINT/SIGTERM handler to the signal number):
  /// when non-zero the run writes a checkpoint and returns with `interrupted` set.
  const volatile std::sig_atomic_t* stop_flag = nullptr;
};

/// Model and dynamics parameters of a scenario (used by the solver and by tests).
Model model_from_scenario(const io::Scenario& s, const meshing::Lattice& lat);
DynamicsParams dynamics_from_scenario(const io::Scenario& s, const Model& m);

/// Runs the scenario to the end of the tool's travel (or until opt.stop_flag is set). Throws
/// std::runtime_error on a blow-up, CheckpointError for a checkpoint that cannot be resumed.
/// A run that completes removes its checkpoint file (nothing is left to resume).
LatticeRunResult run_lattice(const io::Scenario& s, const meshing::Lattice& lat,
                             const std::filesystem::path& out_dir, io::RunLog& log,
                             const LatticeRunOptions& opt = {});

}  // namespace tearlab::lattice
