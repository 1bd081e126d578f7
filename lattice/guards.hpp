#pragma once
// Blow-up guards of a lattice run: checks of the state at every history sample and before every
// checkpoint (lattice/solver.cpp) that stop a run whose integration has gone wrong, naming the
// step, the quantity, its value and the site where it happened.
//
// The checks, in this order (the first that fails is reported):
//   1. non-finite state: a site whose position, velocity or angular velocity has a NaN or inf
//      component, or a non-finite mechanical energy;
//   2. energy jump (below);
//   3. runaway displacement: a site farther than `displacement_bound` from its reference
//      position (the solver uses 10 (length + width) of the sheet).
//
// Energy jump. With the mechanical energy
//   E_mech = E_elastic (intact bonds) + E_kinetic + E_repulsion + E_contact
// (E_contact: energy stored in the tool and substrate contact springs) and W_ext the cumulative
// work of the tool and of the substrate on the sheet (lattice/dynamics.hpp, EnergyBudget), the
// check at b after the last check a that passed requires
//   excess = [E_mech(b) - E_mech(a)] - [W_ext(b) - W_ext(a)]  <=  tol,
//   tol    = rel (E_mech(a) + |W_ext(b) - W_ext(a)|) + floor,
//   rel    = 0.25,   floor = 1e-9 E h^3 per site.
// Why it holds in every correct run: the energy budget gives
//   E_mech(b) - E_mech(a) = [W_ext(b) - W_ext(a)] - dD - d(balance error),
// where dD >= 0 is what plastic flow, fracture, viscous damping, friction and the contact
// dashpots dissipated over the interval. Nothing in the model creates mechanical energy: a
// brittle burst turns stored elastic energy into kinetic energy and then into fracture energy
// and damping, so it lowers E_mech. The excess is therefore bounded by the integration error of
// the interval. Velocity Verlet does not drift: its energy error is a bounded oscillation of
// relative size ~ (omega dt)^2 / 4 of the energy in the fastest modes (measured on a deformed
// sheet without damping: 5.9e-3 of the total at the default dt = 0.5 x the stability bound,
// docs/results.md), and the tool work is booked per step to first order in dt. rel = 0.25 is 40
// times the measured error; the floor covers round-off while E_mech and W_ext are still ~0 (a
// sheet at rest before the tool touches it). An instability grows the energy geometrically, by
// a factor of ~10 per step once omega dt > 2, i.e. by orders of magnitude between two checks, so
// the generous tolerance costs at most one check interval of detection. The largest
// excess / tol of the checks that passed is kept (EnergyGuardStats) so that runs report their
// margin.
//
// Location: for the energy jump, the site of largest kinetic energy (translation + rotation);
// for a non-finite value, the first site that has one; for the displacement, the site that moved
// farthest. Each with its index, current position and reference position.
//
// Units: whatever the run uses (lengths in h, energies in E h^3, times in h/c in the
// non-dimensional system); the unit strings only label the message.

#include <cstdint>
#include <optional>
#include <string>

#include "lattice/dynamics.hpp"

namespace tearlab::lattice {

struct GuardLimits {
  double displacement_bound = 0;   ///< [length], > 0
  double energy_rel = 0.25;        ///< rel of the tolerance
  double energy_floor = 0;         ///< floor of the tolerance [energy] (1e-9 E h^3 per site)
  std::string length_unit = "h", energy_unit = "E h^3", time_unit = "h/c";
};

/// The limits the solver uses for a model: bound 10 (length + width), floor 1e-9 E h^3 per site.
GuardLimits default_guard_limits(const Model& m, double sheet_length, double sheet_width);

/// What a failed check found.
struct BlowUp {
  std::string quantity;  ///< "position", "velocity", "angular velocity", "mechanical energy", "external work",
                         ///< "displacement"
  double value = 0;      ///< the offending value (a component, the excess, the displacement)
  double limit = 0;      ///< the limit it broke (0 for non-finite values)
  int site = -1;         ///< the site it locates (-1: none)
  Vec3 position = Vec3::Zero(), reference = Vec3::Zero();
  std::int64_t step = 0;
  double time = 0;
  std::string message;   ///< one line: "blow-up at step N (t = ...): ..."
};

/// Margin of the energy check over the checks that passed.
struct EnergyGuardStats {
  std::int64_t checks = 0;        ///< energy comparisons made
  double max_ratio = 0;           ///< largest excess / tol (< 1 when all passed; can be < 0)
  std::int64_t max_ratio_step = -1;
};

class BlowUpGuard {
 public:
  explicit BlowUpGuard(GuardLimits lim);

  /// Checks the current state of `dyn`, whose budget() is `b`. Returns the first failure, or
  /// nothing; a passing state becomes the reference (a) of the next energy comparison. The
  /// first call only sets the reference for the energy check.
  std::optional<BlowUp> check(const Dynamics& dyn, const EnergyBudget& b);

  /// Forgets the energy reference (the next check sets it again).
  void reset() { have_ref_ = false; }

  const GuardLimits& limits() const { return lim_; }
  const EnergyGuardStats& energy_stats() const { return stats_; }
  /// Step and time of the last state that passed (-1: none yet).
  std::int64_t last_good_step() const { return good_step_; }
  double last_good_time() const { return good_time_; }

  /// The mechanical energy E_mech and the external work W_ext of a budget (file comment).
  static double mechanical_energy(const EnergyBudget& b) { return b.stored(); }
  static double external_work(const EnergyBudget& b) { return b.external_work(); }

 private:
  GuardLimits lim_;
  bool have_ref_ = false;
  double ref_e_ = 0, ref_w_ = 0, ref_time_ = 0;
  std::int64_t ref_step_ = 0;
  std::int64_t good_step_ = -1;
  double good_time_ = 0;
  EnergyGuardStats stats_;
};

}  // namespace tearlab::lattice
