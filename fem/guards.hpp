#pragma once
// Blow-up guards of an FEM run: a check of the committed state after every converged load step
// and its deletion passes (fem/scenario_run.cpp) that stops a run whose solution has gone wrong,
// naming the load step, the quantity, its value and where it happened.
//
// The checks, in this order (the first that fails is reported):
//   1. non-finite state: a node whose position has a NaN or inf component, or a non-finite entry
//      of the energy book;
//   2. energy jump (below);
//   3. runaway displacement: a node farther than `displacement_bound` from its reference position
//      (the driver uses 10 (length + width) of the sheet, as the lattice).
//
// Energy jump. With U the energy of the shell recomputed from the state (the sum over the alive
// faces of the incremental potential at the committed positions from the committed states,
// psi(eps - eps_p) + D of the return map: at a committed state the elastic energy, after a
// deletion the energy of the faces around the hole with the dissipation of their pending flow,
// as the book holds it; energy in a corrupted state cannot hide in plastic flow, whose dissipation
// is in the sum; not the book's copy) plus
// the book's contact and kinetic energies, D the booked dissipation (plastic + deleted/fracture +
// friction + regularisation) and W the booked work (tool + supports and loads), the check at b
// after the last check a that passed requires
//   excess = [U(b) - U(a)] + [D(b) - D(a)] - [W(b) - W(a)]  <=  tol,
//   tol    = rel (U(a) + |W(b) - W(a)|) + floor,   rel = 0.25, floor = 1e-8 E h^3 per node.
// The energy book (fem/shell_solver.hpp) makes the excess the change of minus the balance error
// over the interval, which in a correct quasi-static run is the error of the trapezoidal rule
// over one step and NEGATIVE where a snap-through releases energy between two steps that no step
// books (docs/fem.md: the tiny tearing run loses 5.5 % of its tool work that way). A state with
// energy that nothing paid for (a Newton solve that converged onto a wrong branch, a corrupted
// restart, an injected fault) is caught; the largest excess / tol of the checks that passed is
// kept so that runs report their margin.
//
// Location: for the energy jump, the face of largest elastic energy (its index and centroid at
// the committed positions); for a non-finite value, the first node that has one; for the
// displacement, the node that moved farthest.

#include <optional>
#include <string>

#include "fem/shell_model.hpp"
#include "fem/shell_solver.hpp"

namespace tearlab::fem {

struct FemGuardLimits {
  double displacement_bound = 0;  ///< [length], > 0
  double energy_rel = 0.25;
  double energy_floor = 0;        ///< [energy]
  std::string length_unit = "h", energy_unit = "E h^3";
};

/// What a failed check found.
struct FemBlowUp {
  std::string quantity;  ///< "non-finite position", "non-finite energy", "energy jump", "runaway displacement"
  double value = 0;      ///< the offending value (the excess, the displacement, ...)
  double limit = 0;
  int node = -1, face = -1;
  Eigen::Vector3d where = Eigen::Vector3d::Zero();  ///< current position of the node / centroid of the face
  std::string message;   ///< one line, without the step (the driver adds it)
};

class FemGuard {
 public:
  explicit FemGuard(FemGuardLimits limits) : lim_(std::move(limits)) {}
  /// Checks the committed state; on success it becomes the reference `a` of the next check.
  std::optional<FemBlowUp> check(const ShellModel& m, const ShellSolver& solver);
  /// Largest excess / tol of the energy checks that passed (0 before the second check).
  double energy_margin() const { return margin_; }

 private:
  FemGuardLimits lim_;
  bool have_ref_ = false;
  double U_ = 0, D_ = 0, W_ = 0;
  double margin_ = 0;
};

/// The most nearly closed fold of a state: the two alive faces across an edge whose unit normals
/// are most nearly opposite (n_a . n_b -> -1: the sheet folded flat onto itself). There the
/// mid-edge normal (n_a + n_b)/|n_a + n_b| of the bending discretisations is undefined and the
/// bending energy singular, so Newton and the energy book fail near it; the FEM has no
/// self-contact to hold such a fold open (docs/fem.md, the blade with the FEM).
struct FlatFold {
  int face_a = -1, face_b = -1;
  double dot = 1;                                   ///< n_a . n_b (1: no interior edge)
  Eigen::Vector3d where = Eigen::Vector3d::Zero();  ///< midpoint of the shared edge
};
FlatFold flattest_fold(const ShellModel& m, const Eigen::VectorXd& x);
/// For an error message: "" when every fold of x is open (n_a . n_b > -0.99, folds sharper than
/// about 172 degrees), else "; faces A and B are folded flat onto each other (n_a.n_b = ...) at
/// (x, y, z) UNIT, where the bending energy is singular (docs/fem.md)".
std::string flat_fold_note(const ShellModel& m, const Eigen::VectorXd& x, const std::string& length_unit);

/// Fault injection, for the tests of the guards only, from TEARLAB_TEST_FAULT (the lattice's
/// syntax, N counted in load steps, applied at the check after step max(N, 1)): energy@N pulls the free node nearest the sheet's centre out
/// of plane by (length + width) of the sheet after step N (a finite state with energy nobody put
/// in); nan@N sets that node's position to NaN. dt_scale has no meaning for the implicit solver
/// and is refused.
struct FemFault {
  enum class Kind { none, energy, nan_position };
  Kind kind = Kind::none;
  long step = 0;
};
/// Parses the text; throws std::invalid_argument naming it.
FemFault parse_fem_fault(const std::string& text);
/// Applies `fault` to the committed state of `solver` (through state()/restore()).
void apply_fem_fault(const FemFault& fault, const ShellModel& m, ShellSolver& solver, double sheet_size);

}  // namespace tearlab::fem
