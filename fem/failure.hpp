#pragma once
// tearlab::fem — element deletion: the failure rule of a face and the deletion passes between
// converged load steps (never inside a Newton solve).
//
// Rule (per face, from its committed membrane strain eps_m and curvature change kappa):
//   at each thickness point z_k: eps(z_k) = eps_m + z_k kappa (Green–Lagrange, Voigt), principal
//   strains e1 >= e2; the point fails in tension when e1 > gamma, in shear when (e1 - e2)/2 > gamma;
//   the face fails when MORE THAN HALF of its thickness points fail (so that the outer fibres of a
//   bent but intact sheet do not delete it); its mode is tension (1) when the mid-surface point
//   fails in tension, shear (2) otherwise.
//   gamma = gamma_s sqrt(h / l_e) with the crack-band regularisation (equal fracture energy per crack
//   length at any element size l_e = sqrt(4 A / sqrt 3), reference: the lattice spacing h), or
//   gamma = gamma_s without it.
// Calibration to the lattice (solver.fem.failure_calibration = lattice, the default): gamma_s is
// multiplied by kLatticeToughnessFactor before the crack band rule. A lattice bond and a face of
// 2 h do not fail at the same strain for the same material: at the face's gamma_s sqrt(h / l_e)
// the FEM's brittle toughness was 0.46 of the lattice's. The factor is the one that gives the FEM
// the lattice's brittle toughness, Gamma = E_fracture / (crack length h), on the quick plan's
// brittle cylinder (D = 12 h, band 2 h, gamma_s = 0.4), measured (docs/validation.md, "One
// material"): Gamma_FEM = 0.096, 0.188, 0.217 E h at factors 1, 1.47, 1.6 (Gamma ~ factor^1.7
// there) against the lattice's 0.207 E h; interpolated, 1.55. In plastic sheets the factor moves
// the dissipated energy little (the plastic work is most of it, and it is the yield law's, shared
// by both solvers), so one factor serves every yield strain; the measurements are in the same
// section.
// Passes: the `per_pass` most-strained failing faces are deleted, the step is re-solved at the same
// load (ShellSolver::resolve), and so on until no face fails or `max_passes` passes are done.

#include <functional>
#include <vector>

#include "fem/shell_solver.hpp"

namespace tearlab::fem {

/// 0 intact, 1 tension, 2 shear; `score` = the largest strain ratio (e1 / gamma, (e1-e2)/2 / gamma)
/// over the thickness points; `ratio` (if given) = the face's failure ratio, the strain ratio that
/// more than half of its thickness points reach (the (n/2 + 1)-th largest of the n points'), so that
/// the face fails exactly when it exceeds 1.
int face_failure(const ThicknessQuadrature& q, const Voigt& eps_m, const Voigt& kappa, double gamma, double* score,
                 double* ratio = nullptr);

/// The factor on gamma_s that gives the FEM the lattice's brittle toughness (see the file comment),
/// on gmsh's Frontal-Delaunay band (solver.fem.band_mesh = frontal).
inline constexpr double kLatticeToughnessFactor = 1.55;
/// The same on a random band (solver.fem.band_mesh = random, meshing/random_band.hpp): at 1.55 its
/// Gamma was 1.12 of the lattice's over seeds 1-3 (0.221, 0.232, 0.224 E h against 0.207, 0.201,
/// 0.199), with Gamma ~ factor^1.7 that asks 1.45, and at 1.45 it is 1.02 of the lattice's (0.203,
/// 0.212, 0.202 E h) (docs/validation.md, "What sets the FEM's path"). Its faces are less regular
/// than gmsh's (mean quality 0.91 against 0.98), so a crack through them deletes more area per
/// length at the same strain.
inline constexpr double kLatticeToughnessFactorRandomBand = 1.45;

/// Failure strain of every face (see the file comment).
std::vector<double> failure_strains(const ShellModel& m, double gamma_s, bool crack_band);

struct DeletionReport {
  int deleted = 0, passes = 0, newton_iterations = 0, relaxed_only = 0;
  /// the largest failure ratio (face_failure) over the faces alive before the first pass
  double max_ratio = 0;
  bool converged = true;
  std::string message;
};

/// Runs the deletion passes; `on_delete(face, mode)` is called for every deleted face (before it
/// is deleted).
/// resolve = false: one pass, no re-solve (the next load step carries the release).
DeletionReport delete_failed_faces(ShellSolver& solver, ShellModel& model, const std::vector<double>& gamma,
                                   int max_passes, int per_pass, const std::function<void(int, int)>& on_delete,
                                   bool resolve = true);

}  // namespace tearlab::fem
