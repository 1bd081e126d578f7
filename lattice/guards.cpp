#include "lattice/guards.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace tearlab::lattice {

GuardLimits default_guard_limits(const Model& m, double sheet_length, double sheet_width) {
  GuardLimits g;
  g.displacement_bound = 10 * (sheet_length + sheet_width);
  const double h = m.material.h;
  g.energy_floor = 1e-9 * m.material.E * h * h * h * m.n;
  return g;
}

BlowUpGuard::BlowUpGuard(GuardLimits lim) : lim_(std::move(lim)) {
  if (!(lim_.displacement_bound > 0)) throw std::invalid_argument("BlowUpGuard: displacement bound must be > 0");
  if (!(lim_.energy_rel > 0) || !(lim_.energy_floor >= 0))
    throw std::invalid_argument("BlowUpGuard: energy tolerance must be > 0");
}

namespace {

std::string vec(const Vec3& v) { return fmt::format("({:.6g}, {:.6g}, {:.6g})", v.x(), v.y(), v.z()); }

}  // namespace

std::optional<BlowUp> BlowUpGuard::check(const Dynamics& dyn, const EnergyBudget& b) {
  const Model& m = dyn.model();
  BlowUp u;
  u.step = dyn.steps();
  u.time = dyn.time();
  const std::string lu = lim_.length_unit, eu = lim_.energy_unit;
  auto where = [&](int k) {
    u.site = k;
    u.position = m.X.col(k);
    u.reference = m.X_ref.col(k);
    return fmt::format("site {}: position {} {}, reference {} {}", k, vec(u.position), lu, vec(u.reference), lu);
  };
  auto head = [&]() { return fmt::format("blow-up at step {} (t = {:.6g} {})", u.step, u.time, lim_.time_unit); };

  // 1. non-finite state; on the way, the sites of largest kinetic energy and displacement
  int k_ke = -1, k_disp = -1;
  double ke_max = -1, disp_max = -1;
  for (int k = 0; k < m.n; ++k) {
    const bool fx = m.X.col(k).allFinite(), fv = m.V.col(k).allFinite(), fw = m.W.col(k).allFinite();
    if (!fx || !fv || !fw) {
      u.quantity = !fx ? "position" : !fv ? "velocity" : "angular velocity";
      const Vec3 v = !fx ? Vec3(m.X.col(k)) : !fv ? Vec3(m.V.col(k)) : Vec3(m.W.col(k));
      u.value = std::isfinite(v.x()) ? (std::isfinite(v.y()) ? v.z() : v.y()) : v.x();
      const std::string loc = where(k);
      u.message = fmt::format("{}: {} {} is not finite at {}", head(), u.quantity, vec(v), loc);
      return u;
    }
    const double ke = 0.5 * (m.mass[k] * m.V.col(k).squaredNorm() + m.inertia[k] * m.W.col(k).squaredNorm());
    if (ke > ke_max) {
      ke_max = ke;
      k_ke = k;
    }
    const double d = (m.X.col(k) - m.X_ref.col(k)).norm();
    if (d > disp_max) {
      disp_max = d;
      k_disp = k;
    }
  }
  const double e = mechanical_energy(b), w = external_work(b);
  if (!std::isfinite(e) || !std::isfinite(w)) {
    u.quantity = std::isfinite(e) ? "external work" : "mechanical energy";
    u.value = std::isfinite(e) ? w : e;
    const std::string loc = k_ke >= 0 ? where(k_ke) : std::string("no site");
    u.message = fmt::format(
        "{}: {} is not finite (mechanical energy {:.6g} {}, external work {:.6g} {}); largest kinetic energy {:.6g} {} "
        "at {}",
        head(), u.quantity, e, eu, w, eu, ke_max, eu, loc);
    return u;
  }

  // 2. energy jump against the last state that passed
  if (have_ref_) {
    const double de = e - ref_e_, dw = w - ref_w_;
    const double excess = de - dw;
    const double tol = lim_.energy_rel * (std::abs(ref_e_) + std::abs(dw)) + lim_.energy_floor;
    if (excess > tol) {
      u.quantity = "mechanical energy";
      u.value = excess;
      u.limit = tol;
      const std::string loc = where(k_ke);
      u.message = fmt::format(
          "{}: mechanical energy rose by {:.6g} {} (from {:.6g} to {:.6g}) since step {} (t = {:.6g} {}) while the "
          "tool and external forces put in {:.6g} {}: {:.6g} {} more than that, above the tolerance {:.6g} {}; "
          "largest kinetic energy {:.6g} {} at {}",
          head(), de, eu, ref_e_, e, ref_step_, ref_time_, lim_.time_unit, dw, eu, excess, eu, tol, eu, ke_max, eu,
          loc);
      return u;
    }
    ++stats_.checks;
    const double ratio = excess / tol;
    if (stats_.checks == 1 || ratio > stats_.max_ratio) {
      stats_.max_ratio = ratio;
      stats_.max_ratio_step = u.step;
    }
  }

  // 3. runaway displacement
  if (disp_max > lim_.displacement_bound) {
    u.quantity = "displacement";
    u.value = disp_max;
    u.limit = lim_.displacement_bound;
    const std::string loc = where(k_disp);
    u.message = fmt::format("{}: displacement {:.6g} {} exceeds the bound {:.6g} {} at {}", head(), disp_max, lu,
                            lim_.displacement_bound, lu, loc);
    return u;
  }

  have_ref_ = true;
  ref_e_ = e;
  ref_w_ = w;
  ref_step_ = u.step;
  ref_time_ = u.time;
  good_step_ = u.step;
  good_time_ = u.time;
  return std::nullopt;
}

}  // namespace tearlab::lattice
