#pragma once
// Subcommands of the tearlab front end. Each takes the validated scenario and returns the
// process exit code; bad input is thrown as io::SpecError (exit code 2).

#include "apps/run_dir.hpp"
#include "io/scenario.hpp"

namespace tearlab::app {

/// `tearlab mesh`: builds the random lattice and the FEM mesh of the scenario's sheet, writes
/// OUT/lattice.vtu, OUT/fem_mesh.vtu, OUT/series.pvd (the lattice as frame 0), OUT/summary.json
/// and prints their statistics.
int cmd_mesh(const io::Scenario& s, const RunDirOptions& opt);

/// `tearlab run`: runs the solver named by solver.kind.
int cmd_run(const io::Scenario& s, const RunDirOptions& opt);

}  // namespace tearlab::app
