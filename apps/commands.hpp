#pragma once
// Subcommands of the tearlab front end. Each takes the validated scenario and returns the
// process exit code; bad input is thrown as io::SpecError (exit code 2).

#include <string>

#include "apps/run_dir.hpp"
#include "io/scenario.hpp"

namespace tearlab::app {

/// `tearlab mesh`: builds the random lattice and the FEM mesh of the scenario's sheet, writes
/// OUT/lattice.vtu, OUT/fem_mesh.vtu, OUT/series.pvd (the lattice as frame 0), OUT/summary.json
/// and prints their statistics.
int cmd_mesh(const io::Scenario& s, const RunDirOptions& opt);

/// Throws io::SpecError (exit code 2) for a valid scenario that this build cannot run: a solver
/// that is not built, a Poisson ratio outside the lattice's measured range. `check` and `run`
/// call it.
/// What the scenario's solver (solver.kind) cannot run: io::SpecError naming the key.
void check_lattice_scenario(const io::Scenario& s);

/// `tearlab run`: runs the solver named by solver.kind. Both solvers checkpoint to
/// OUT/checkpoint.bin (output.checkpoint_interval / checkpoint_minutes; lattice/checkpoint.hpp,
/// fem/checkpoint.hpp); SIGINT or SIGTERM make them write a checkpoint at the next step (load
/// step) boundary and summary.json with exit_status
/// "interrupted", and return 128 + the signal number (130, 143). A second signal of the same
/// kind kills the process at once (the last complete checkpoint stays valid).
int cmd_run(const io::Scenario& s, const RunDirOptions& opt);

/// `tearlab resume OUT`: continues the interrupted run in `out_dir` from OUT/checkpoint.bin with
/// OUT/scenario.resolved.toml, appending to its outputs and log; the finished directory equals
/// that of an uninterrupted run (lattice: bitwise, with the same thread count; FEM: the same
/// solves, equal to solver tolerance, to the last digit with the same ranks).
/// `threads` > 0 sets the OpenMP threads, 0 takes the thread count the checkpoint was written
/// with. Exit codes as cmd_run. Throws io::SpecError (exit code 2) naming the file for a
/// directory without a run, a finished run, a missing, corrupt or mismatching checkpoint.
int cmd_resume(const std::string& out_dir, int threads, bool quiet);

}  // namespace tearlab::app
