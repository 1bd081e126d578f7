#pragma once
// The FEM solver as seen by the front end: a scenario and its triangle mesh in, the run's output
// files (the same layout and formats as the lattice's, apps/run_dir.hpp) and a result out.
//
// The tearing experiment as load stepping in the tool's travel s (the load factor), dynamic by
// default (solver.fem.dynamic: time t = s / tool.speed, backward Euler with mass-proportional
// damping, fem/shell_solver.hpp) or quasi-static:
//   tool at p(s) = start + direction s, penalty contact (kappa = solver.fem.contact_scale x
//   tool.stiffness E h x mean nodal area / h^2, offset h/2) with
//   lagged Coulomb friction (tool.friction), the substrate likewise when enabled; clamped edges
//   (sheet.clamped) as Clamped supports; steps of solver.fem.step, halved on divergence down to
//   solver.fem.min_step, regrown by 1.5 after easy steps up to solver.fem.step.
// Element deletion between converged steps (never inside a Newton solve):
//   thickness points (ε(z) = ε_m + z κ, the Green–Lagrange strain) with principal strains e1 >= e2;
//   a point fails in tension when e1 > γ, in shear when (e1 - e2)/2 > γ, with
//   γ = γ_s sqrt(h / l_e) (crack_band, the default; l_e = sqrt(4 A/sqrt 3)) or γ = γ_s (none);
//   a face is deleted when more than half of its thickness points fail (mode: tension if the
//   mid-surface point fails in tension, else shear). Per pass the solver.fem.deletions_per_pass
//   most-strained failing faces go; dynamic runs with solver.fem.after_deletion = continue (the
//   default) make one pass and take the next increment halved, the following steps carrying the
//   release; otherwise the step is re-solved at the same tool position, up to
//   solver.fem.max_deletion_passes passes. Nodes left without a face are frozen; the nodal
//   regularisation spring keeps detached fragments non-singular.
// crack_path.csv: one row per deleted face: its reference centroid, time, tool travel, mode.
// history.csv: time, tool_displacement, force on the tool (x, y, z), energies (elastic, plastic,
// deleted, contact, friction, regularisation, damping, numerical, kinetic, tool work, external
// work, balance error),
// deleted faces, Newton iterations of the step.
//
// Checkpoints (fem/checkpoint.hpp, FemRunOptions::checkpoint_file, normally OUT/checkpoint.bin)
// at step boundaries every output.checkpoint_interval of tool travel or output.checkpoint_minutes
// of wall-clock time, and when the stop flag is set (SIGINT/SIGTERM through the front end: the run
// then returns with `interrupted`). Resume (FemRunOptions::resume) continues from the checkpoint:
// history.csv, crack_path.csv and series.pvd keep what they hold up to the checkpoint's time and
// grow from there; the continuation repeats the uninterrupted run's solves. A run that completes
// removes its checkpoint.
// Blow-up guards (fem/guards.hpp) after every step: on a failure the frame of the last state that
// passed goes to OUT/frames/last_good_<step, 6 digits>.vtu (beside the series, not listed in it)
// and run_fem throws FemBlowUpError naming the step, the quantity and the place.

#include <csignal>
#include <cstdint>
#include <filesystem>
#include <stdexcept>

#include "fem/shell_model.hpp"
#include "fem/shell_solver.hpp"
#include "io/run_log.hpp"
#include "io/vtk_writer.hpp"
#include "io/scenario.hpp"
#include "meshing/types.hpp"

namespace tearlab::fem {

struct FemRunResult {
  int nodes = 0, faces = 0, deleted = 0, steps = 0, newton_iterations = 0, cutbacks = 0, frames = 0;
  double tool_travel = 0, time = 0, wall_s = 0, assembly_s = 0, solve_s = 0;
  double elastic = 0, plastic = 0, deleted_energy = 0, contact = 0, friction = 0, regularisation = 0, damping = 0, numerical = 0, kinetic = 0;
  double tool_work = 0, external_work = 0, balance_error = 0, balance_error_relative = 0;
  bool completed = false;
  int relaxed_only = 0;  ///< re-solves after deletion that ended on the spring-relaxed state
  std::string message;
  std::int64_t checkpoints = 0;         ///< checkpoints written by this call
  std::int64_t resumed_from_step = -1;  ///< load step of the checkpoint it continued from (-1: fresh)
  bool interrupted = false;             ///< stopped by the stop flag (a checkpoint was written)
  int stop_signal = 0;
  double energy_guard_margin = 0;       ///< largest excess / tol of the energy-jump checks (fem/guards.hpp)
};

struct FemRunOptions {
  /// Checkpoint file (normally OUT/checkpoint.bin); empty: no checkpoints.
  std::filesystem::path checkpoint_file;
  /// io::fnv1a64 of the text of OUT/scenario.resolved.toml: written into checkpoints, required on resume.
  std::uint64_t scenario_hash = 0;
  /// Continue from checkpoint_file (throws FemCheckpointError when it does not fit).
  bool resume = false;
  /// Polled at every step boundary (on every rank; the run stops when any rank sees it non-zero).
  const volatile std::sig_atomic_t* stop_flag = nullptr;
  /// Fault injection for the guard tests (fem/guards.hpp); empty: TEARLAB_TEST_FAULT.
  std::string fault;
};

/// A run stopped by a blow-up guard; what() is the one-line message.
class FemBlowUpError : public std::runtime_error {
 public:
  FemBlowUpError(const std::string& what, std::filesystem::path last_good_frame)
      : std::runtime_error(what), last_good_frame_(std::move(last_good_frame)) {}
  const std::filesystem::path& last_good_frame() const { return last_good_frame_; }

 private:
  std::filesystem::path last_good_frame_;
};

/// The VTK frame of the committed state: triangles at the current positions; point data
/// displacement; cell data membrane_strain (E11, E22, 2 E12 in the face's reference frame),
/// curvature, eq_plastic_strain (max over the thickness points), stretching and bending energy
/// density (per reference area), deleted; field data units, solver, strain_measure.
io::Frame fem_frame(const io::Scenario& s, const ShellModel& m, const ShellSolver& sol, double time);

/// Runs the scenario to the end of the tool's travel (or until the stop flag). Throws
/// std::runtime_error when the load stepping gives up (after writing the outputs so far and the
/// message to the log), FemBlowUpError on a blow-up, FemCheckpointError for a checkpoint that
/// cannot be resumed.
FemRunResult run_fem(const io::Scenario& s, const meshing::TriMesh& mesh, const std::filesystem::path& out_dir,
                     io::RunLog& log, const FemRunOptions& opt = {});

}  // namespace tearlab::fem
