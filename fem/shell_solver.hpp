#pragma once
// tearlab::fem — quasi-static (or implicit-dynamic) incremental solution of a ShellModel:
// load stepping with adaptive cutback, commit of the material state between converged steps,
// element deletion between converged steps, energy bookkeeping.
//
// One step from the committed state (x_n, layer states, lambda_n) to lambda:
//   1. x = x_n + (d lambda / d lambda_prev)(x_n - x_{n-1}) (secant predictor), prescribed DOFs at
//      their values at lambda; obstacles at their end-of-step
//      positions; friction lagged from x_n (normal force, tangent basis, reference point moved
//      with the obstacle);
//   2. Newton (fem/petsc_newton.hpp) on Pi = shell + load + contact + friction + springs
//      (+ self-contact, fem/self_contact.hpp: the pairs within range + skin at x_n; a pair found
//      within range at the solution but missing from that list is added and the step re-solved,
//      up to 4 times, else the step counts as failed and is cut back);
//   3. not converged: retry once in the hybrid mode — PSD-projected element Hessians (forms.hpp
//      ShellForm, a descent direction where buckling makes the exact Hessian indefinite) until
//      |F| < 1e-3 |F_0| after a full step, exact ones from there (quadratic convergence at the
//      end; measured on the cylinder tearing run: 17 instead of 43 iterations where the exact
//      Newton failed; starting the following steps in the hybrid mode cost more than it saved); then
//      restore, halve the increment (down to min_increment, then give up with a
//      message naming the load factor and the Newton reason); converged in few iterations: the
//      next increment grows by up to `growth`;
//   4. commit: layer states from the return map at x, energies booked.
// Dynamics (dynamic = true): implicit Newmark (beta = 1/4, gamma = 1/2, trapezoidal) for
//   M a + c M v = f(x)   (c: mass-proportional damping rate, `damping`),
// with dt = the step's pseudo-time increment times `time_scale`, predictor
// xp = x_n + dt v_n + dt^2 (1/2 - beta) a_n, a_{n+1} = (x - xp)/(beta dt^2),
// v_{n+1} = v_n + dt/2 (a_n + a_{n+1}). Inserting these, M a + c M v = k_i (x - xs) with
//   k_i = m_i (1/(beta dt^2) + c/(2 beta dt)),  xs = xp - s (v_n + dt/2 a_n),  s = c m_i / k_i,
// a nodal spring of the incremental potential. The rule gives exactly
//   K_{n+1} - K_n = 1/2 (f_n + f_{n+1}) . dx - c 1/2 (v_n + v_{n+1}) . M dx,
// the trapezoidal work of the forces less the damping work, booked as "damping".
// Backward Euler (integrator = BackwardEuler): v_{n+1} = (x - x_n)/dt,
//   M (v_{n+1} - v_n)/dt + c M v_{n+1} = f(x),
// the nodal spring k_i = m_i (1/dt^2 + c/dt) towards xs = x_n + dt v_n/(1 + c dt). L-stable: it damps
// the modes a step does not resolve (the bursts of the crack's advance, which the trapezoidal rule
// carries undamped and, with the geometric nonlinearity, amplifies). Its energy identity is exact:
//   K_{n+1} - K_n + 1/2 |v_{n+1} - v_n|^2_M + c dt |v_{n+1}|^2_M = f(x) . dx,
// the forces taken at the end of the step. The book takes the work of the tool, the supports and
// the loads at the end of the step too, and books as "numerical" dissipation
//   1/2 |v_{n+1} - v_n|^2_M + [Phi_s(x_n) - Phi_s(x) + grad Phi_s(x) . dx]
//                           + [U_c(x_n) - U_c(x) + grad U_c(x) . (dx - dp)],
// Phi_s the shell's incremental potential from the committed state, U_c the contact penalty
// (obstacle displacement dp); the brackets vanish as dx^2 (the end-point rule's error, >= 0 where
// the energy is convex). The balance error then measures the bookkeeping alone (solver tolerance).
// After a deletion the committed acceleration is made consistent with the forces of the faces
// that are left (delete_faces), and the kinetic energy of the mass that leaves is booked as deleted.
// Quasi-static regularisation: k_reg per node towards x_n (0: off); its work is booked as
// dissipation ("regularisation").
// Energy balance (booked per step, trapezoidal in the step):
//   W_ext + W_tool = U_elastic + D_plastic + U_deleted + U_contact + D_friction + D_reg + K,
// W_ext: the reactions on the constrained DOFs times their motion, the dead loads, the work of
// prescribed edge rotations (dU/dlambda at fixed positions over the faces they clamp) and of the
// edge moments (lambda-average of the step times sum_e m L_e d(theta_e)); commit() also commits the
// edges' rotations.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fem/forms.hpp"
#include "fem/petsc_newton.hpp"
#include "fem/self_contact.hpp"
#include "fem/shell_model.hpp"

namespace tearlab::fem {

struct ShellSolverOptions {
  bool distributed = false;        ///< PETSC_COMM_WORLD (true) or PETSC_COMM_SELF
  NewtonOptions newton;
  double min_increment = 1e-6;     ///< smallest load-factor increment before giving up
  double growth = 1.5;             ///< largest growth factor of the increment
  int easy_iterations = 6;         ///< grow the increment after a step converged in fewer
  double regularisation = 0.0;     ///< k_reg [force/length] per node
  bool dynamic = false;
  double density = 1.0;
  double time_scale = 1.0;         ///< dt = d(lambda) * time_scale
  double damping = 0.0;            ///< dynamic: mass-proportional damping rate c [1/time] (force -c m v)
  enum class Integrator { Newmark, BackwardEuler };
  /// The line search of the solver's solves (a substep's two tries, the exact Newton and the
  /// hybrid, and resolve()); PetscNewton::set_line_search. A substep whose two tries failed is
  /// tried once more with each of `fallback_line_searches` in turn (exact Hessians) before its
  /// increment is cut.
  /// The tearing runs keep the potential's backtracking alone: their results are measured with
  /// it. The shell problems (shell_run.cpp) take the full Newton step, with the residual search as
  /// the fallback (docs/fem.md, "Line search of the shell problems"). Measured there (2026-12-21,
  /// AMD EPYC, one core, time to 1 % of Sze's tables): the full step keeps the last iterations
  /// quadratic; the slit annular plate took 13.2 s against 39.6 s with the residual search first,
  /// the pinched hemisphere 14.3 s against 31.6 s, the same displacements to the table's digits. A
  /// third try with the potential's search cost 10 % (slit plate 14.9 s) and changed no result of
  /// the shell ctests and benchmarks. The potential's search alone stalled on the slit plate at
  /// lambda = 0.82: there the exact Newton direction goes uphill for the potential (F . Y < 0 at
  /// every failed search, the tangent not positive definite along it).
  using LineSearch = PetscNewton::LineSearch;
  LineSearch line_search = LineSearch::Potential;
  std::vector<LineSearch> fallback_line_searches;
  /// Called with the reason of every cut-back (the log's line), when set.
  std::function<void(const std::string&)> on_cutback;
  Integrator integrator = Integrator::Newmark;  ///< dynamic: the time integrator (see the file comment)
  /// Repulsion between the shell's nodes (fem/self_contact.hpp); range 0: none. Its energy is
  /// booked with the obstacles' penalty as "contact".
  SelfContactParams self_contact;
};

struct EnergyBook {
  double elastic = 0, plastic = 0, deleted = 0, contact = 0, friction = 0, regularisation = 0, kinetic = 0;
  double damping = 0;    ///< dynamic: work of the mass-proportional damping force
  double numerical = 0;  ///< backward Euler: its numerical dissipation (see the file comment)
  double external_work = 0, tool_work = 0;
  double balance_error() const {
    return external_work + tool_work -
           (elastic + plastic + deleted + contact + friction + regularisation + damping + numerical + kinetic);
  }
};

struct StepReport {
  bool converged = false;
  double lambda = 0;
  int newton_iterations = 0, cutbacks = 0, substeps = 0;
  int fallback_line_searches = 0;  ///< substeps that converged only with a fallback line search (ShellSolverOptions)
  std::vector<double> residuals;  ///< of the last substep
  std::string message;
  double assembly_s = 0, solve_s = 0;
  bool relaxed_only = false;  ///< resolve(): accepted the spring-relaxed state (see resolve())
};

/// Everything of a ShellSolver that the rest of a run depends on, as plain data (checkpoint/
/// restart, fem/checkpoint.hpp). DOF vectors node-major (3 x nodes).
struct ShellSolverState {
  Eigen::VectorXd x, v, a;   ///< committed positions [length], velocities, accelerations (dynamic)
  Eigen::VectorXd x_prev;    ///< committed positions before the last increment (predictor; may be empty)
  double lambda = 0, last_increment = -1, previous_increment = 0;
  EnergyBook book;
  int newton_total = 0, relaxed_only = 0;
  std::vector<Eigen::Vector3d> force_prev;  ///< force on each obstacle at the committed state
};

class ShellSolver {
 public:
  ShellSolver(ShellModel& model, ShellSolverOptions opt);
  ~ShellSolver();

  /// Obstacles (tool, substrate); `position(lambda)` gives the obstacle's reference point.
  void add_obstacle(Obstacle ob, std::function<Eigen::Vector3d(double)> position);

  /// Advances from the committed load factor to `lambda` (sub-stepping adaptively). On failure
  /// the committed state is unchanged and the report says why.
  StepReport advance(double lambda, double first_increment = -1);

  /// Re-solves at the committed load factor (after deletions), committing the result; when the
  /// static solve fails, relaxes the released energy through implicit steps with strong nodal
  /// springs softened step by step (see shell_solver.cpp); when even the last static solve fails,
  /// the relaxed state is accepted (relaxed_only in the report, counted by relaxed_only_resolves()).
  StepReport resolve();

  const Eigen::VectorXd& x() const { return x_; }
  double lambda() const { return lambda_; }
  const EnergyBook& energy() const { return book_; }
  /// Force of the sheet on obstacle k at the committed state [force].
  Eigen::Vector3d obstacle_force(int k) const;
  int obstacles() const { return static_cast<int>(obstacles_.size()); }
  /// Reaction on the constrained DOFs = gradient of the internal forms there [force], size dofs.
  Eigen::VectorXd reactions() const;
  /// Per-face committed strains (membrane, curvature) and energies (for output and deletion).
  void face_fields(std::vector<Voigt>& eps_m, std::vector<Voigt>& kappa) const;
  /// Shell elastic energy of face f at the committed state.
  double face_elastic(int f) const;
  /// Books the elastic energy of faces about to be deleted and deletes them.
  void delete_faces(const std::vector<int>& faces);

  /// The committed state (see ShellSolverState). restore() takes one of a solver built on the same
  /// model with the same obstacles added (positions follow from lambda); throws
  /// std::invalid_argument on a size mismatch. The model's own state is restored separately
  /// (ShellModel::restore_run_state), before this.
  ShellSolverState state() const;
  void restore(const ShellSolverState& s);

  int total_newton_iterations() const { return newton_total_; }
  /// resolve() calls that ended on the spring-relaxed state instead of a static equilibrium.
  int relaxed_only_resolves() const { return relaxed_only_; }
  double last_increment() const { return last_inc_; }
  PetscNewton& newton() { return *newton_; }

 private:
  class Problem;
  bool try_step(double lambda, StepReport& rep);
  void commit(double lambda);
  /// The shell's incremental potential at x from the committed states, summed over the alive
  /// faces: psi(eps - eps_p) + D after the return map from the committed plastic strains (the
  /// energy Newton minimises). At a committed state it is the elastic energy (the return map is
  /// idempotent: D = 0). After a deletion, a face next to the new free edge sees another curvature
  /// at the same x, and its return from the committed state flows; its potential holds that
  /// flow's dissipation, which the next step's commit books as plastic work. The deletion's
  /// fracture account is the drop of this potential. (Booking the returned elastic energy alone,
  /// without D, booked the flow twice, once as fracture and once as plastic work, and the balance
  /// lost it: measured on the plastic blade, -0.008 and -0.010 E h^3 in the steps after two
  /// deletions.)
  double shell_elastic(const Eigen::VectorXd& x) const;
  /// Penalty energy of all obstacles at their current positions (friction excluded).
  double contact_energy(const Eigen::VectorXd& x) const;
  /// Power of the prescribed edge rotations per unit load factor at (x, lambda): dU/dlambda at
  /// fixed x over the faces with a Rotation edge (0 without such supports).
  double rotation_power(const Eigen::VectorXd& x, double lambda) const;

  ShellModel& model_;
  ShellSolverOptions opt_;
  StepContext ctx_;
  std::vector<Obstacle> obstacles_;
  std::vector<std::function<Eigen::Vector3d(double)>> positions_;
  std::vector<Eigen::Vector3d> force_prev_;  // force on each obstacle at the last committed state
  std::unique_ptr<PetscNewton> newton_;
  std::unique_ptr<SelfContact> self_contact_;       // null: no self-contact
  SelfContactList self_list_;                       // the terms of the solve in progress
  /// The self-contact list of a step (node-node and node-edge terms) from the committed state,
  /// handed to Newton's pattern.
  void list_self_contact_terms();
  Eigen::VectorXd x_, v_, a_, xhat_, k_nodal_;
  Eigen::VectorXd xpred_;  // dynamic: the Newmark predictor of the step (xhat_ is the springs' centre)
  double lambda_ = 0.0, last_inc_ = -1.0;
  Eigen::VectorXd x_prev_;  // committed positions before the last increment (predictor)
  double dl_prev_ = 0.0;
  enum class HessianMode { Exact, Hybrid };
  HessianMode mode_ = HessianMode::Exact;  // of the solve in progress (see try_step)
  EnergyBook book_;
  int newton_total_ = 0, relaxed_only_ = 0;
  bool euler_step() const { return opt_.integrator == ShellSolverOptions::Integrator::BackwardEuler; }
};

}  // namespace tearlab::fem
