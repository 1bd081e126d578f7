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
// Blow-up guards (lattice/guards.hpp): at every history row, every frame and before every
// checkpoint the state is checked for non-finite values, an energy jump (mechanical energy rising
// by more than the tool and external forces put in, plus a tolerance) and a runaway displacement.
// The state of the last check that passed is kept in memory (positions, velocities and rotations:
// 80 bytes per site, a copy at each check; the bonds through the bond journal of the dynamics,
// Dynamics::mark_bonds: a copy of each bond that broke or flowed since). When a check fails, the
// frame of that state is written to OUT/frames/last_good_<step, 6 digits>.vtu, beside the series
// (not listed in series.pvd), the log says where, and run_lattice throws BlowUpError, whose
// one-line message names the step, the quantity, its value, the site with its position and the last
// good frame. A step that throws on a state the guards then refuse (e.g. the neighbour search on
// astronomically spread positions) is reported the same way. A fresh or resumed run first removes
// last_good_*.vtu files of an earlier run. Checkpoints are only written of states that pass.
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
#include "lattice/guards.hpp"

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
  EnergyGuardStats energy_guard;      // margin of the energy-jump check (lattice/guards.hpp)
  std::uint64_t peak_resident_bytes = 0;  // of the process so far (io::peak_resident_bytes; 0: unknown)
};

/// A run stopped by a blow-up guard. what() is the one-line message (BlowUp::message plus where
/// the last good frame went).
class BlowUpError : public std::runtime_error {
 public:
  BlowUpError(const std::string& what, BlowUp blow_up, std::filesystem::path last_good_frame,
              std::int64_t last_good_step, double last_good_time);
  const BlowUp& blow_up() const { return blow_up_; }
  /// The frame of the last state that passed (OUT/frames/last_good_NNNNNN.vtu); empty when none
  /// could be written.
  const std::filesystem::path& last_good_frame() const { return last_good_frame_; }
  std::int64_t last_good_step() const { return last_good_step_; }
  double last_good_time() const { return last_good_time_; }

 private:
  BlowUp blow_up_;
  std::filesystem::path last_good_frame_;
  std::int64_t last_good_step_;
  double last_good_time_;
};

/// Fault injection, for the tests of the blow-up guards only (tests/lattice, tests/app). Set by
/// LatticeRunOptions::fault or, when that is `none`, by the environment variable
/// TEARLAB_TEST_FAULT (so that the tests can reach the command line tool):
///   dt_scale=X   the time step is X times the scenario's from the start (X > 1: a genuinely
///                unstable integration once X dt exceeds the stability limit);
///   energy@N     at the first check at or after step N, every free site gets the same extra
///                velocity along z, adding kinetic energy 10 (|E_mech| + |W_ext| + |E_stored(0)|)
///                + 1e-3 E h^3 per site: an energy jump with finite, bounded state;
///   nan@N        at the first check at or after step N, the velocity of a free site near the
///                middle of the site list becomes NaN.
/// A run with a fault says so in its log.
struct FaultInjection {
  enum class Kind { none, dt_scale, energy, nan_velocity };
  Kind kind = Kind::none;
  double dt_scale = 1;
  std::int64_t step = 0;
};
/// Parses the TEARLAB_TEST_FAULT syntax above; throws std::invalid_argument naming the text.
FaultInjection parse_fault_injection(const std::string& text);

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
  /// Test hook (see FaultInjection); `none`: read TEARLAB_TEST_FAULT.
  FaultInjection fault;
};

/// Model and dynamics parameters of a scenario (used by the solver and by tests).
Model model_from_scenario(const io::Scenario& s, const meshing::Lattice& lat);
DynamicsParams dynamics_from_scenario(const io::Scenario& s, const Model& m);

/// Runs the scenario to the end of the tool's travel (or until opt.stop_flag is set). Throws
/// BlowUpError (a std::runtime_error) on a blow-up, CheckpointError for a checkpoint that cannot
/// be resumed.
/// A run that completes removes its checkpoint file (nothing is left to resume).
/// `lat` is taken by value and released once the model is built (move it in: the model keeps all
/// it needs, and the lattice of the paper's sheet is ~100 bytes per site).
LatticeRunResult run_lattice(const io::Scenario& s, meshing::Lattice lat,
                             const std::filesystem::path& out_dir, io::RunLog& log,
                             const LatticeRunOptions& opt = {});

}  // namespace tearlab::lattice
