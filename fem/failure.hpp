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
// Passes: the `per_pass` most-strained failing faces are deleted, the step is re-solved at the same
// load (ShellSolver::resolve), and so on until no face fails or `max_passes` passes are done.

#include <functional>
#include <vector>

#include "fem/shell_solver.hpp"

namespace tearlab::fem {

/// 0 intact, 1 tension, 2 shear; `score` = the largest strain ratio (e1 / gamma, (e1-e2)/2 / gamma)
/// over the thickness points.
int face_failure(const ThicknessQuadrature& q, const Voigt& eps_m, const Voigt& kappa, double gamma, double* score);

/// Failure strain of every face (see the file comment).
std::vector<double> failure_strains(const ShellModel& m, double gamma_s, bool crack_band);

struct DeletionReport {
  int deleted = 0, passes = 0, newton_iterations = 0, relaxed_only = 0;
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
