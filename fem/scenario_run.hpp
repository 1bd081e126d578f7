#pragma once
// The FEM solver as seen by the front end: a scenario and its triangle mesh in, the run's output
// files (the same layout and formats as the lattice's, apps/run_dir.hpp) and a result out.
//
// The tearing experiment as quasi-static load stepping in the tool's travel s (the load factor):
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
//   most-strained failing faces go, the step is re-solved at the same tool position, up to
//   solver.fem.max_deletion_passes passes. Nodes left without a face are frozen; the nodal
//   regularisation spring keeps detached fragments non-singular.
// crack_path.csv: one row per deleted face: its reference centroid, time, tool travel, mode.
// history.csv: time, tool_displacement, force on the tool (x, y, z), energies (elastic, plastic,
// deleted, contact, friction, regularisation, kinetic, tool work, external work, balance error),
// deleted faces, Newton iterations of the step.

#include <filesystem>

#include "io/run_log.hpp"
#include "io/scenario.hpp"
#include "meshing/types.hpp"

namespace tearlab::fem {

struct FemRunResult {
  int nodes = 0, faces = 0, deleted = 0, steps = 0, newton_iterations = 0, cutbacks = 0, frames = 0;
  double tool_travel = 0, time = 0, wall_s = 0, assembly_s = 0, solve_s = 0;
  double elastic = 0, plastic = 0, deleted_energy = 0, contact = 0, friction = 0, regularisation = 0, kinetic = 0;
  double tool_work = 0, external_work = 0, balance_error = 0, balance_error_relative = 0;
  bool completed = false;
  int relaxed_only = 0;  ///< re-solves after deletion that ended on the spring-relaxed state
  std::string message;
};

/// Runs the scenario to the end of the tool's travel. Throws std::runtime_error when the load
/// stepping gives up (after writing the outputs so far and the message to the log).
FemRunResult run_fem(const io::Scenario& s, const meshing::TriMesh& mesh, const std::filesystem::path& out_dir,
                     io::RunLog& log);

}  // namespace tearlab::fem
