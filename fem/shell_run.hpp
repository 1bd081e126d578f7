#pragma once
// The FEM solver on a shell problem of a scenario ([shell], shell.enabled): the shell on its own,
// without a tool.
//
//   Mesh: the sheet's (the rectangle meshed at solver.fem.mesh_size, or sheet.mesh_file, which
//   may be a curved surface); node groups "all", the rectangle's edges, the file's physical
//   curves.
//   Supports (fem/shell_model.hpp): shell.pinned -> Pinned, shell.clamped -> Clamped,
//   shell.symmetry_{x,y,z} -> Symmetry about the plane normal to that axis, shell.fix_{x,y,z} ->
//   Fix of that component, shell.displacement_groups -> Displacement lambda shell.displacement,
//   shell.rotation_groups -> Rotation lambda shell.rotation_angle about shell.rotation_axis.
//   Loads, dead, times lambda: shell.point_force on each of shell.point_force_groups (shared
//   equally by its nodes), shell.edge_force per length on the boundary edges of
//   shell.edge_force_groups, shell.pressure on the reference normal, shell.body_force per volume;
//   and shell.edge_moment per length on the boundary edges of shell.edge_moment_groups, about each
//   edge as it turns (fem/shell_model.hpp LoadKind::EdgeMoment).
//   Load stepping: lambda = k / shell.steps, k = 1..steps, each step sub-stepped adaptively
//   (halved on divergence down to 1e-6, regrown after easy steps); element deletion passes after
//   every step as in the tearing run (material.fracture_strain, solver.fem.*); the blow-up guards
//   of fem/guards.hpp after every step.
//   Newton tolerances: |F| <= 1e-10 F0 or 1e-9 of the first residual, F0 = |f_ext(lambda = 1)|
//   combined (root-sum-square) with the edge moments' force scale (ShellModel::
//   moment_force_scale), or E h^2 when only displacements or rotations are prescribed.
// Outputs (the layout of the tearing run):
//   history.csv  one row per step: load_factor [-], each probe's displacement probe<k>_u{x,y,z}
//                (k from 1, in the order of shell.probes; the nearest node to the given reference
//                position), the total support reaction reaction_{x,y,z} (force of the supports on
//                the shell), E_elastic, W_plastic, E_deleted, W_regularisation, W_external,
//                balance_error, deleted_elements, newton_iterations;
//   crack_path.csv  deleted elements, as in the tearing run (time = load factor);
//   series.pvd + frames/  fem_frame() every max(1, steps / 100) steps and the last (time = lambda);
//   the log names each step's Newton residual sequence.
// No checkpoints: a shell problem is one solve of steps that each take seconds.

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "io/run_log.hpp"
#include "io/scenario.hpp"
#include "meshing/types.hpp"

namespace tearlab::fem {

struct ShellRunResult {
  int nodes = 0, faces = 0, steps = 0, newton_iterations = 0, cutbacks = 0, frames = 0, deleted = 0;
  double lambda = 0, wall_s = 0, assembly_s = 0, solve_s = 0;
  double elastic = 0, plastic = 0, deleted_energy = 0, regularisation = 0, external_work = 0;
  double balance_error = 0, balance_error_relative = 0, energy_guard_margin = 0;
  std::vector<int> probe_nodes;
  std::vector<std::array<double, 3>> probe_displacement;  ///< at the end
  std::array<double, 3> reaction{};                        ///< at the end
  std::vector<double> last_residuals;                      ///< Newton |F| sequence of the last step
  bool completed = false;
  std::string message;
};

/// Checks that every node group named in [shell] exists in `mesh` ("all" always does); throws
/// io::SpecError naming the key and listing the mesh's groups. (Called before the output
/// directory is made: bad input leaves nothing behind.)
void check_shell_groups(const io::Scenario& s, const meshing::TriMesh& mesh);

/// What a caller may restrict beyond the scenario (apps/toughness.cpp: a crack path prescribed by
/// the specimen).
struct ShellRunOptions {
  /// Per triangle of the mesh: 0 never fails (its failure strain is infinite). Empty: every
  /// triangle may fail (the scenario's rule).
  std::vector<char> breakable;
};

/// Runs the shell problem to lambda = 1. Throws io::SpecError naming the key for a node group that
/// the mesh does not have, std::runtime_error when the load stepping gives up (outputs so far
/// written), FemBlowUpError (fem/scenario_run.hpp) on a blow-up.
ShellRunResult run_shell(const io::Scenario& s, const meshing::TriMesh& mesh, const std::filesystem::path& out_dir,
                         io::RunLog& log, const ShellRunOptions& opt = {});

}  // namespace tearlab::fem
