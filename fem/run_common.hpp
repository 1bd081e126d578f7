#pragma once
// Pieces shared by the FEM drivers of scenarios (scenario_run.cpp: the tearing experiment,
// shell_run.cpp: the shell problem): unit labels, the shell's material and section from the
// scenario, the reference mesh with the seeded imperfection, the deletion passes of a step.

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "fem/failure.hpp"
#include "fem/petsc_newton.hpp"
#include "fem/shell_model.hpp"
#include "io/csv_writer.hpp"
#include "io/scenario.hpp"
#include "meshing/types.hpp"

namespace tearlab::fem::detail {

inline std::string u_len(const io::Scenario& s) { return s.si_units ? "m" : "h"; }
inline std::string u_time(const io::Scenario& s) { return s.si_units ? "s" : "h/c"; }
inline std::string u_force(const io::Scenario& s) { return s.si_units ? "N" : "E h^2"; }
inline std::string u_energy(const io::Scenario& s) { return s.si_units ? "J" : "E h^3"; }

inline ThicknessRule quadrature_rule(const std::string& q) {
  if (q == "gauss") return ThicknessRule::Gauss;
  if (q == "midpoint") return ThicknessRule::Midpoint;
  return ThicknessRule::Simpson;
}

/// Material (J2 with sigma_y = material.yield_strain E; elastic when that is infinite),
/// thickness and thickness rule of the scenario.
inline ShellParams shell_params(const io::Scenario& s) {
  ShellParams par;
  const double E = s.material.E;
  par.material = J2Material{E, s.material.nu,
                            std::isfinite(s.material.yield_strain) ? s.material.yield_strain * E
                                                                   : std::numeric_limits<double>::infinity()};
  par.thickness = s.sheet.thickness;
  par.rule = quadrature_rule(s.fem.quadrature);
  par.points = static_cast<int>(s.fem.layers);
  // auto: consistent and patch-test passing for shell problems; the cheaper mid-edge average for
  // tearing runs (docs/fem.md, "Two bending discretisations")
  const std::string b = s.fem.bending == "auto" ? (s.shell.enabled ? "shared_gradient" : "midedge_average") : s.fem.bending;
  par.bending = b == "quadratic_patch"   ? Bending::QuadraticPatch
                : b == "shared_gradient" ? Bending::SharedGradient
                                         : Bending::MidEdgeAverage;
  return par;
}

/// solver.fem.linear_solver: auto is GMRES + ILU(1) for dynamic runs (inertia and damping on the
/// matrix's diagonal), the LU for quasi-static ones (fem/petsc_newton.hpp LinearSolver).
inline LinearSolver linear_solver(const std::string& key, bool dynamic) {
  if (key == "lu") return LinearSolver::Lu;
  if (key == "ilu_gmres") return LinearSolver::IluGmres;
  return dynamic ? LinearSolver::IluGmres : LinearSolver::Lu;
}

/// The log line of a run's end: the linear solver used and the Newton solves redone with the LU.
inline std::string linear_solver_summary(const PetscNewton& n) {
  const std::string lu = n.lu_scaled() ? "LU (MUMPS)" : "LU (MUMPS, unscaled)";
  const std::string look = n.contact_lookahead() ? "; contact look-ahead: " + std::to_string(n.lookahead_directions()) +
                                                       " Newton direction(s) replaced, " +
                                                       std::to_string(n.lookahead_solves()) + " extra linear solve(s)"
                                                 : "";
  if (n.linear_solver() != LinearSolver::IluGmres) return "linear solver: " + lu + look;
  return "linear solver: GMRES + ILU(1); " + std::to_string(n.linear_fallbacks()) +
         " Newton solve(s) redone with the " + lu + " after a failed linear solve" + look;
}

/// The mesh as a ShellMesh, with the stress-free out-of-plane imperfection of the lattice:
/// z += sheet.imperfection h u, u uniform in [-1, 1], seeded by sheet.seed.
inline ShellMesh shell_mesh(const io::Scenario& s, const meshing::TriMesh& mesh) {
  ShellMesh sm;
  sm.X = mesh.V;
  if (s.sheet.imperfection > 0) {
    std::mt19937_64 rng(s.sheet.seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (Eigen::Index v = 0; v < sm.X.cols(); ++v) sm.X(2, v) += s.sheet.imperfection * s.sheet.thickness * u(rng);
  }
  sm.tris = mesh.F;
  sm.groups = mesh.node_groups;
  return sm;
}

/// The factor on material.fracture_strain before the crack band rule: the lattice calibration's
/// (solver.fem.failure_calibration; its value for the band's mesh, solver.fem.band_mesh) times
/// solver.fem.failure_strain_scale (fem/failure.hpp).
inline double scenario_failure_factor(const io::Scenario& s) {
  const double lattice = s.fem.band_mesh == "random" ? kLatticeToughnessFactorRandomBand : kLatticeToughnessFactor;
  return (s.fem.failure_calibration == "lattice" ? lattice : 1.0) * s.fem.failure_strain_scale;
}

/// The failure strain of every face from the scenario: material.fracture_strain times
/// scenario_failure_factor(), with the crack band rule when
/// solver.fem.failure_regularisation = crack_band (fem/failure.hpp).
inline std::vector<double> scenario_failure_strains(const io::Scenario& s, const ShellModel& model) {
  return failure_strains(model, s.material.fracture_strain * scenario_failure_factor(s),
                         s.fem.failure_regularisation == "crack_band");
}

/// The deletion passes of a converged step (solver.fem.max_deletion_passes, deletions_per_pass),
/// one crack_path.csv row per deleted face when `crack` is given (rank 0): reference centroid,
/// `time`, `travel`, mode. resolve = false: one pass, the next load steps carry the release
/// (solver.fem.after_deletion = continue, dynamic runs).
inline DeletionReport deletion_passes(const io::Scenario& s, ShellSolver& solver, ShellModel& model,
                                      const std::vector<double>& gamma, io::CsvWriter* crack, double time,
                                      double travel, bool resolve = true) {
  return delete_failed_faces(solver, model, gamma, static_cast<int>(s.fem.max_deletion_passes),
                             static_cast<int>(s.fem.deletions_per_pass), [&](int f, int mode) {
                               if (crack == nullptr) return;
                               const Eigen::Vector3d c = model.reference_centroid(f);
                               crack->write_row({c.x(), c.y(), c.z(), time, travel, static_cast<double>(mode)});
                             },
                             resolve);
}

}  // namespace tearlab::fem::detail
