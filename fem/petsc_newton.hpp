#pragma once
// tearlab::fem — Newton's method for one implicit step through PETSc SNES (the only place, with
// petsc_newton.cpp and petsc_session.cpp, that includes PETSc).
//
//   SNES newtonls, line search bt on the objective (SNESSetObjective: the total potential Pi, so
//   the step length is chosen on the energy, not on |F|^2), function F = dPi/dx on free DOFs and
//   F_c = x_c - (the value x_c had when the solve started) on constrained ones, Jacobian = its exact
//   derivative: the assembled Hessian with constrained rows replaced by identity rows (columns kept,
//   so J is not symmetric); KSP preonly + LU through MUMPS by default, or (NewtonOptions::linear,
//   serial runs) GMRES preconditioned by ILU(1), a solve whose linear solve fails redone with LU.
//   Every knob through the options database under the prefix (default "fem_"), e.g.
//   -fem_snes_rtol 1e-10, -fem_snes_monitor, -fem_snes_test_jacobian, -fem_pc_factor_mat_solver_type superlu.
//   Defaults (set before SNESSetFromOptions, so options override them): rtol 1e-9, atol from the
//   caller (force scale), stol 1e-14, max_it 40, max_funcs 10000.
// Parallel: on PETSC_COMM_WORLD with several ranks, rows are split by nodes in contiguous blocks
// (Partition::range over nodes); x is gathered to every rank (VecScatterCreateToAll) before each
// evaluation; each rank evaluates its Partition share of the forms and the sums are reduced by PETSc
// (ADD_VALUES) and MPI_Allreduce (the objective).

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "fem/forms.hpp"

namespace tearlab::fem {

/// Where a Newton solve stands when the next Hessian is formed (NonlinearProblem::before_hessian).
struct NewtonProgress {
  int iteration = 0;          ///< Newton iterations done (0: the first Hessian)
  double fnorm = 0;           ///< |F| at the current iterate
  double fnorm0 = 0;          ///< |F| at the start of the solve
  double last_step = 1.0;     ///< step length of the last line search (1: full Newton step)
};

/// The hybrid rule (ShellSolver's retry, fem/shell_solver.hpp step 3): the next Hessian exact once
/// |F| < switch_ratio |F_0| after a full line-search step, projected before that and again after a
/// shortened step.
inline bool hybrid_wants_exact(const NewtonProgress& p, double switch_ratio = 1e-3) {
  return p.iteration > 0 && p.fnorm < switch_ratio * p.fnorm0 && p.last_step >= 1.0;
}

/// The potential of one step, evaluated by shares (see forms.hpp).
class NonlinearProblem {
 public:
  virtual ~NonlinearProblem() = default;
  virtual int dofs() const = 0;
  virtual const std::vector<char>& constrained() const = 0;
  virtual double energy(const Eigen::VectorXd& x) const = 0;                      ///< rank share
  virtual void gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const = 0;  ///< rank share, adds
  virtual void hessian(const Eigen::VectorXd& x, HessianSink& sink) const = 0;    ///< rank share
  /// Called (on every rank, with the same values) before each Hessian is assembled: a problem may
  /// change how it forms the next Hessian (e.g. projected or exact); the default does nothing.
  virtual void before_hessian(const NewtonProgress&) {}
  /// Contact look-ahead (NewtonOptions::contact_lookahead): the rank's share of the terms to add
  /// to the Newton model at x for the step s (the full Newton step, x + s its end), e.g. the
  /// penalty of nodes that s takes into an obstacle (ContactForm::lookahead). The default adds none.
  virtual void model_terms(const Eigen::VectorXd& /*x*/, const Eigen::VectorXd& /*s*/,
                           std::vector<NodeModelTerm>& /*out*/) const {}
};

/// The linear solver of each Newton iteration.
///  - Lu: MUMPS' LU (KSP preonly).
///  - IluGmres: restarted GMRES(30) preconditioned by PETSc's ILU(1) in its natural ordering,
///    relative tolerance 1e-6, at most 200 iterations. A Newton solve in which a linear solve fails
///    (GMRES not converged, a zero pivot) is redone from its start with LU, and the next solve
///    tries GMRES again (PetscNewton::linear_fallbacks counts them). Serial runs only: on several
///    ranks the LU is used. Measured (docs/fem.md, "The linear solver"): the dynamic tearing runs'
///    matrices (inertia and damping on the diagonal, sheets one thickness per element or two)
///    converge in about 20 iterations and the runs are about 20 % faster; the thin quasi-static shell
///    problems' matrices do not converge in 200 (every solve falls back), so they keep the LU.
/// A KSP or PC type named in the options database (-<prefix>ksp_type, -<prefix>pc_type) is the
/// user's: then neither default is set over it and nothing falls back.
enum class LinearSolver { Lu, IluGmres };

struct NewtonOptions {
  std::string prefix = "fem_";
  double atol = 1e-10;  ///< absolute |F| tolerance [force]
  double rtol = 1e-9;
  int max_it = 40;
  LinearSolver linear = LinearSolver::Lu;
  /// MUMPS' row and column scaling of the LU (its ICNTL(8)): true, MUMPS's own choice (PETSc's
  /// default); false, none, through the options database entry -<prefix>mat_mumps_icntl_8 0
  /// unless the user named that entry. The entry is process-wide, as the options database is; a
  /// later PetscNewton with true removes it again when this class set it. Measured on the four
  /// shell benchmarks (docs/fem.md, "MUMPS' scaling"): the same Newton iterations and results to
  /// the printed digits, the linear solves 13-36 % faster; in tearing runs it changed the Newton
  /// path (366 -> 384 iterations on the quick cylinder's first 15 h), so they keep it.
  bool lu_scaling = true;
  /// Contact look-ahead before each line search (serial runs): when the full Newton step takes
  /// nodes out of contact into an obstacle, the model's active set is wrong there (their penalty
  /// and its derivatives are zero at the iterate, so nothing in the model resists them, and the
  /// line search then cuts the step to where the potential stops rising: measured, the full step
  /// put nodes ~1.4 h deep into the cylinder). The direction is then solved again with those
  /// nodes' penalty added, linearised at the iterate (NonlinearProblem::model_terms), and the
  /// set updated from the new direction (a primal active-set iteration on the piecewise-quadratic
  /// model), at most lookahead_max_solves extra linear solves, the last direction taken if it is one of
  /// descent. The function and the Jacobian stay exact: only the direction changes, so the
  /// converged state is the same. docs/fem.md, "The contact look-ahead".
  bool contact_lookahead = false;
  int lookahead_max_solves = 3;
};

struct NewtonReport {
  bool converged = false;
  int reason = 0;               ///< SNESConvergedReason
  std::string reason_text;
  int iterations = 0;
  int linear_iterations = 0;
  /// LinearSolver::IluGmres: the Newton iterations of a try whose linear solve failed, before the
  /// solve was redone with LU (not counted in `iterations`, which are the LU solve's); 0 otherwise
  int lu_fallback_iterations = 0;
  /// NewtonOptions::contact_lookahead: the extra linear solves it made, and the Newton iterations
  /// whose direction it changed
  int lookahead_solves = 0, lookahead_directions = 0;
  std::vector<double> residuals;  ///< |F| per Newton iteration, from the initial one
  double assembly_s = 0, solve_s = 0, total_s = 0;
};

class PetscNewton {
 public:
  /// distributed: PETSC_COMM_WORLD (all ranks), else PETSC_COMM_SELF. node_adjacency: the
  /// node-to-node coupling (forms.hpp node_adjacency) for preallocation.
  PetscNewton(bool distributed, int nodes, const std::vector<std::vector<int>>& node_adjacency,
              const NewtonOptions& opt);
  ~PetscNewton();
  PetscNewton(const PetscNewton&) = delete;
  PetscNewton& operator=(const PetscNewton&) = delete;

  /// Solves dPi/dx = 0 from x (identical on all ranks; constrained entries already at their
  /// values). On return x holds the last iterate on every rank.
  NewtonReport solve(NonlinearProblem& p, Eigen::VectorXd& x);

  /// Node pairs coupled beyond the constructor's node adjacency (self-contact pairs, which change
  /// from step to step; every rank with the same list, before solve()). The matrix is rebuilt
  /// (and factorised afresh) only when the set of pairs outside the adjacency changes, so the
  /// pattern is a function of the current list alone (a resumed run rebuilds the same one).
  /// Returns true when it rebuilt. Throws std::invalid_argument for an index out of range.
  bool set_extra_couplings(std::vector<std::pair<int, int>> pairs);

  /// The line search of the next solves (the default: Potential):
  ///  - Potential: backtracking on the potential (PETSc bt with the objective);
  ///  - Residual: the residual-norm search (PETSc l2: the step minimises |F(x + lambda p)|^2 along
  ///    the Newton direction, and never looks at the potential);
  ///  - FullStep: the full Newton step (PETSc basic), no globalisation: a try that diverges ends
  ///    with SNES's divergence reasons (|F| above 1e4 |F_0|, a NaN, or max_it), and the caller
  ///    tries again otherwise. Near the solution it is the only one of the three that keeps
  ///    Newton's quadratic rate: bt's sufficient-decrease test then compares changes of the
  ///    potential below its rounding (it backtracks to lambda ~ 1e-2 on noise), and l2's fitted
  ///    lambda is close to but not 1, which leaves a linear tail (docs/fem.md, "Line search").
  /// See ShellSolverOptions::line_search. A line search named in the options database
  /// (-<prefix>snes_linesearch_type) is kept: this does nothing.
  enum class LineSearch { Potential, Residual, FullStep };
  void set_line_search(LineSearch ls);

  /// The linear solver in use (LinearSolver::Lu on several ranks), and how many Newton solves of
  /// this object were redone with LU after a failed iterative linear solve.
  LinearSolver linear_solver() const;
  /// NewtonOptions::contact_lookahead in use (serial runs), the Newton directions it replaced and
  /// the extra linear solves it made, over every solve of this object.
  bool contact_lookahead() const;
  long lookahead_directions() const;
  long lookahead_solves() const;
  int linear_fallbacks() const;
  /// Whether MUMPS scales its LU (NewtonOptions::lu_scaling, or the user's -<prefix>mat_mumps_icntl_8).
  bool lu_scaled() const;
  /// MUMPS' control ICNTL(i) of the current LU factor (after a solve with the LU); -1 when the
  /// linear solver holds no MUMPS factor.
  int lu_control(int i) const;

  int rank() const;
  int size() const;
  Partition partition() const { return {rank(), size()}; }

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// PETSc (and MPI) initialised for the life of the object if not already; finalised by the object
/// that initialised it. `options`: extra options database entries (e.g. from the scenario).
class PetscSession {
 public:
  explicit PetscSession(const std::string& options = "");
  ~PetscSession();
  PetscSession(const PetscSession&) = delete;
  PetscSession& operator=(const PetscSession&) = delete;
  static int world_rank();
  static int world_size();
  /// Sum / max over PETSC_COMM_WORLD.
  static double sum_all(double v);
  static double max_all(double v);

 private:
  bool owner_ = false;
};

}  // namespace tearlab::fem
