#pragma once
// Explicit time integration of the lattice (Newton's equations for translations and rotations),
// with the tool, the substrate, self-avoidance and the energy budget.
//
// One step of length dt (velocity Verlet for translations; for rotations the same kick-drift-
// kick splitting, exact for torque-free motion of the isotropic sites):
//   V += dt/2 F/m,   W += dt/2 T/I                               (half kick)
//   X += dt V,       Q <- exp(dt W / 2) (x) Q, renormalised        (drift; W in the world frame)
//   F, T <- bonds (plasticity, fracture), repulsion, tool and substrate contact at t + dt
//   V += dt/2 F/m,   W += dt/2 T/I                               (half kick)
//   V, W *= exp(-gamma dt)                                       (damping)
// Clamped sites keep their reference position and rotation.
//
// Damping law: uniform viscous drag F_d = -gamma m V, T_d = -gamma I W on every site, applied as
// the exact exponential decay over each step, gamma = solver.lattice.damping in units of c/h
// (default 0.01: about twice the frequency of a flexural wave of length 2D for D = 25h, i.e. near
// critical damping of the sheet's response to the tool; the paper-scale scenarios use 0.0025).
// The energy it removes is booked exactly (the drop of kinetic energy).
//
// Bond damping (solver.lattice.bond_damping, gamma_b, 0 by default): a dashpot on the deformation
// rate of every intact bond (lattice/bond_dashpot.hpp) instead of, or besides, the drag on the
// sites' absolute motion; it does not resist a rigid motion of the sheet or of a flap. Its loads
// act as an impulse dt F after each closing half-kick (before the next opening one: an operator
// split, first order in dt like the site damping's), from the velocities then, and the kinetic
// energy it removes is booked exactly in W_damping. Explicit: stable for gamma_b dt z_max < 1
// (z_max the largest number of bonds of a site), which the constructor checks.
// Energy budget (all cumulative from t = 0, [E h^3]):
//   tool work W_tool (+ substrate work, 0 for the static substrate)
//                    = E_elastic (bonds + repulsion + contact springs) + E_kinetic
//                      + W_plastic + E_fracture + W_damping + W_friction (+ contact dashpots)
// balance error = E_stored(0) + W_tool (+ W_substrate) - (right-hand side), reported relative to W_tool.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "contact/broad_phase.hpp"
#include "contact/dem_contact.hpp"
#include "contact/tool.hpp"
#include "lattice/forces.hpp"
#include "lattice/model.hpp"

namespace tearlab::lattice {

/// The half-angle terms of a site's rotation update q <- exp(dt w / 2) (x) q: c = cos x and
/// s = (dt/2) sin(x)/x, for x = |w| dt / 2 >= 0 (series below x = 0.1, libm above: dynamics.cpp).
void half_angle_rotation(double x, double dt, double& c, double& s);

struct DynamicsParams {
  double dt = 0.1;
  double damping = 0.05;         ///< gamma [1/time]
  double bond_damping = 0;       ///< gamma_b [1/time]: dashpots on the bonds' deformation rates (file comment)
  double k_rep = 1.0;            ///< repulsion stiffness [force/length]
  double skin = 0.6;             ///< Verlet skin [length] (the scenario default, solver.lattice.skin)
  double contact_radius = 0.5;   ///< site radius against tools [length]
  std::optional<contact::Tool> tool;
  contact::DemContactParams tool_contact;
  std::optional<contact::Tool> substrate;
  contact::DemContactParams substrate_contact;
  bool scalar_kernel = false;    ///< the scalar bond kernel (ForceWorkspace::scalar_kernel)
};

struct EnergyBudget {
  BondEnergy elastic;
  double repulsion = 0, contact_stored = 0, kinetic = 0;
  double plastic = 0, fracture = 0, damping = 0, friction = 0, contact_damping = 0;
  double tool_work = 0;
  double substrate_work = 0;  ///< work of the substrate on the sheet (0: it does not move)
  double initial = 0;  ///< stored energy at t = 0 (e.g. a tool placed touching the sheet)
  double stored() const { return elastic.total() + repulsion + contact_stored + kinetic; }
  double dissipated() const { return plastic + fracture + damping + friction + contact_damping; }
  double external_work() const { return tool_work + substrate_work; }
  double balance_error() const { return initial + external_work() - stored() - dissipated(); }
};

struct BreakEvent {
  int bond;
  double time;
  int mode;  ///< 1 tensile, 2 shear
};

/// Everything of a Dynamics, beyond its Model and its parameters, that the rest of the
/// trajectory depends on (checkpoint/restart: lattice/checkpoint.hpp). A Dynamics built from the
/// same Model and DynamicsParams that restore()s it continues bitwise identically to the one
/// that gave it (with the same number of OpenMP threads). A member added to Dynamics that the
/// trajectory depends on belongs here, in state()/restore() and in the checkpoint format
/// (lattice/checkpoint.cpp, with a new kCheckpointVersion).
struct DynamicsState {
  double time = 0;
  std::int64_t steps = 0;
  Eigen::Matrix3Xd F, T;                     ///< forces and torques of the last evaluation, 3 x N
  Eigen::Matrix3Xd hist_tool, hist_sub;      ///< tangential contact histories, 3 x N
  std::vector<contact::IndexPair> excluded;  ///< the exclusion list (intact bonds), i < j, sorted
  contact::VerletList::State verlet;         ///< the self-avoidance neighbour list
  contact::ToolReaction tool_reaction, substrate_reaction;
  ForceSummary last;                         ///< summary of the last force evaluation
  double plastic = 0, fracture = 0, damping = 0, initial = 0;  ///< energy accumulators [E h^3]
  std::vector<BreakEvent> pending_breaks;    ///< breaks not yet taken by take_breaks()
  std::int64_t broken_total = 0;
};

class Dynamics {
 public:
  Dynamics(Model& m, DynamicsParams p);

  /// One step (the file comment).
  void step() { advance(1); }
  /// `count` >= 1 steps, the same as calling step() `count` times, bit for bit: between two of
  /// them the closing half-kick and damping of one and the opening half-kick and drift of the next
  /// use the same loads, so they run as one pass over the sites (one read of V, W, F, T instead of
  /// two). Nothing may read or change the state between the steps of one call.
  void advance(int count);
  /// Intact bonds evaluated since construction (the sum over steps of the bonds intact after the
  /// step's force evaluation): the bond updates of a throughput figure.
  std::int64_t intact_bond_evaluations() const { return intact_evaluations_; }
  double time() const { return t_; }
  std::int64_t steps() const { return steps_; }
  const DynamicsParams& params() const { return p_; }
  Model& model() { return m_; }
  const Model& model() const { return m_; }

  /// Tool reaction (force on the tool) of the last step and cumulative work.
  const contact::ToolReaction& tool_reaction() const { return tool_r_; }
  /// Energy budget at the current state (recomputes the stored energies).
  EnergyBudget budget() const;
  /// Bonds broken since the last call.
  std::vector<BreakEvent> take_breaks();
  std::int64_t broken_count() const { return broken_total_; }
  std::int64_t neighbour_rebuilds() const { return verlet_.rebuilds(); }
  const Eigen::Matrix3Xd& forces() const { return F_; }

  /// Bond journal, for going back to an earlier state of the bonds without a copy of them all:
  /// mark_bonds() starts a new journal at the current state; from then on every bond that fracture
  /// or plastic flow changes is copied, as it was at the mark, before its first change (memory:
  /// 224 bytes per changed bond). undo_bonds() puts the copies back, so that Model::bonds are as
  /// at the last mark (the rest of the state, e.g. the exclusion list and broken_count(), is not
  /// undone: for writing that state, at the end of a run; a BondFrame appended since the mark stays,
  /// unused), and ends the journal. restore() ends it too.
  void mark_bonds();
  void undo_bonds();
  /// Bonds copied since the last mark.
  std::size_t journaled_bonds() const;

  /// The state at the current step boundary (a copy; see DynamicsState).
  DynamicsState state() const;
  /// Continues from `s`. The Model's own state (X, V, W, Q, fixed, bonds, reduced_range) is not
  /// part of it: restore that too (lattice/checkpoint.cpp), before or after this call. Throws std::invalid_argument
  /// or std::out_of_range (state unchanged) when `s` does not fit the model (3 x N matrices,
  /// pair and bond indices in range).
  void restore(DynamicsState s);

 private:
  /// max_displacement2: the drift pass's measurement for the neighbour list (< 0: none);
  /// forces_zeroed: that pass has zeroed F_ and T_.
  void evaluate_forces(double max_displacement2 = -1.0, bool forces_zeroed = false);
  /// The pass over the sites before a step's force evaluation: with `close_previous`, first the
  /// closing half-kick and damping of the step before (booked in damping_), then the opening
  /// half-kick and the drift of this step; F_ and T_ are zeroed. Returns the largest squared
  /// displacement since the neighbour list was built (-1 when the list is not built for these sites).
  double drift_pass(bool close_previous);
  /// The closing half-kick and damping of the last step alone (booked in damping_).
  void closing_kick();
  /// The loads of the bonds that broke or flowed, in the closing half-kick (the comment in advance()).
  void kick_last_loads();
  /// The bond dashpots' impulse (file comment), after a closing half-kick; booked in damping_.
  void bond_damping_kick();

  Model& m_;
  DynamicsParams p_;
  double t_ = 0;
  std::int64_t steps_ = 0;
  Eigen::Matrix3Xd F_, T_, hist_tool_, hist_sub_;
  ForceWorkspace ws_;
  contact::ExclusionList excl_;
  contact::VerletList verlet_;
  contact::ToolReaction tool_r_, sub_r_;
  ForceSummary last_;
  double plastic_ = 0, fracture_ = 0, damping_ = 0, initial_ = 0;
  std::vector<BreakEvent> breaks_;
  std::int64_t broken_total_ = 0;
  std::int64_t intact_evaluations_ = 0;
  /// Per-thread partial sums of the site passes (drift_pass, closing_kick), kept between steps so
  /// that a step allocates nothing.
  std::vector<double> partial_, moved_;
  Eigen::Matrix3Xd dV_, dW_;  ///< the bond dashpots' velocity changes (bond_damping > 0 only)
};

}  // namespace tearlab::lattice
