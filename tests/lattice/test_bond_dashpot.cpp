// The bond dashpot (lattice/bond_dashpot.hpp): its loads are minus the velocity derivatives of
// its Rayleigh function (central differences), vanish for a rigid motion, carry no net force or
// torque, dissipate 2R; in Dynamics it leaves a sheet's rigid motion alone, damps its vibration
// and the energy book closes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "lattice/bond_dashpot.hpp"
#include "lattice/dynamics.hpp"
#include "meshing/random_lattice.hpp"

using namespace tearlab;
using namespace tearlab::lattice;

namespace {

struct PairState {
  Vec3 r, v_i, v_j, w_i, w_j;
};

PairState random_pair(std::uint64_t seed) {
  std::mt19937_64 g(seed);
  std::normal_distribution<double> N(0, 1);
  auto v = [&] { return Vec3(N(g), N(g), N(g)); };
  return {v(), v(), v(), v(), v()};
}

}  // namespace

TEST(BondDashpot, LoadsAreMinusTheVelocityDerivativesOfTheRayleighFunction) {
  const double g = 0.37;
  const DashpotPair p{1 / 1.3 + 1 / 0.8, 1 / 0.21 + 1 / 0.17};
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const PairState s = random_pair(seed);
    const DashpotLoad l = dashpot_load(g, p, s.r, s.v_i, s.v_j, s.w_i, s.w_j);
    const Vec3* loads[4] = {&l.f_i, &l.f_j, &l.tau_i, &l.tau_j};
    for (int which = 0; which < 4; ++which)
      for (int c = 0; c < 3; ++c) {
        const double e = 1e-6;
        auto R = [&](double d) {
          PairState t = s;
          Vec3* q[4] = {&t.v_i, &t.v_j, &t.w_i, &t.w_j};
          (*q[which])(c) += d;
          return dashpot_rayleigh(g, p, t.r, t.v_i, t.v_j, t.w_i, t.w_j);
        };
        const double fd = -(R(e) - R(-e)) / (2 * e);
        EXPECT_NEAR((*loads[which])(c), fd, 1e-8 * (1 + std::abs(fd))) << "seed " << seed << " load " << which << " component " << c;
      }
    // power -2R; no net force, no net torque about the origin (with X_i placed anywhere)
    const double power = l.f_i.dot(s.v_i) + l.f_j.dot(s.v_j) + l.tau_i.dot(s.w_i) + l.tau_j.dot(s.w_j);
    EXPECT_NEAR(power, -2 * dashpot_rayleigh(g, p, s.r, s.v_i, s.v_j, s.w_i, s.w_j), 1e-12 * (1 + std::abs(power)));
    EXPECT_LT((l.f_i + l.f_j).norm(), 1e-14);
    const Vec3 x_i(0.3, -1.2, 2.0), x_j = x_i + s.r;
    EXPECT_LT((x_i.cross(l.f_i) + x_j.cross(l.f_j) + l.tau_i + l.tau_j).norm(), 1e-13);
  }
}

TEST(BondDashpot, RigidMotionOfThePairIsNotDamped) {
  const DashpotPair p{2.0, 12.0};
  const Vec3 v0(0.4, -0.1, 0.3), w(0.7, 0.2, -1.1), x_i(1.0, 2.0, -0.5), r(0.9, -0.3, 0.2);
  const Vec3 x_j = x_i + r;
  const DashpotLoad l = dashpot_load(1.0, p, r, v0 + w.cross(x_i), v0 + w.cross(x_j), w, w);
  for (const Vec3* q : {&l.f_i, &l.f_j, &l.tau_i, &l.tau_j}) EXPECT_LT(q->norm(), 1e-15);
}

TEST(BondDashpot, AnIsolatedPairsRelativeVelocityDecaysAtTheRate) {
  // one site clamped (infinite mass): the other's velocity along the bond, u' = -gamma_b u
  const double g = 0.2, m = 1.7;
  const DashpotPair p{1 / m, 6 / m};
  const Vec3 r(1, 0, 0), v(0.5, 0, 0), zero = Vec3::Zero();
  const DashpotLoad l = dashpot_load(g, p, r, zero, v, zero, zero);
  EXPECT_NEAR(l.f_j.x() / m, -g * v.x(), 1e-15);
}

namespace {

Model free_sheet(std::uint64_t seed) {
  meshing::SheetGeometry geo;
  geo.length = 16;
  geo.width = 12;
  const meshing::Lattice lat = meshing::make_random_lattice(geo, 1.0, seed);
  SheetMaterial mat;
  mat.yield_strain = std::numeric_limits<double>::infinity();
  mat.fracture_strain = 10;
  return build_model(lat, mat, 0);
}

struct Momenta {
  Vec3 P, L;  ///< linear momentum, angular momentum about the origin
  double kinetic = 0;
};

Momenta momenta(const Model& m) {
  Momenta o{Vec3::Zero(), Vec3::Zero()};
  for (int k = 0; k < m.n; ++k) {
    o.P += m.mass[k] * m.V.col(k);
    o.L += m.mass[k] * Vec3(m.X.col(k)).cross(Vec3(m.V.col(k))) + m.inertia[k] * m.W.col(k);
    o.kinetic += 0.5 * (m.mass[k] * m.V.col(k).squaredNorm() + m.inertia[k] * m.W.col(k).squaredNorm());
  }
  return o;
}

// Dashpots at 0.05 c/h, no site drag, half the time step bound.
DynamicsParams dashpots_only(const Model& m) {
  DynamicsParams p;
  p.damping = 0;
  p.bond_damping = 0.05;
  p.k_rep = 1;
  p.dt = 0.5 * critical_time_step(m, 6 * p.k_rep);
  return p;
}

}  // namespace

// A free sheet (nothing clamped) in a rigid motion (translation and spin about the normal, on a
// rest state): the dashpots take nothing from it, where the sites' drag at the same rate takes
// 1 - exp(-2 gamma t) of the kinetic energy.
TEST(BondDashpot, ASheetsRigidMotionKeepsItsKineticEnergy) {
  Model m = free_sheet(4);
  const Vec3 v0(0.01, -0.02, 0.005), w(0, 0, 0.002);
  for (int k = 0; k < m.n; ++k) {
    m.V.col(k) = v0 + w.cross(Vec3(m.X.col(k)));
    m.W.col(k) = w;
  }
  const double ke0 = momenta(m).kinetic;
  const DynamicsParams p = dashpots_only(m);
  Dynamics d(m, p);
  d.advance(400);
  const EnergyBudget b = d.budget();
  std::printf("rigid motion: kinetic %.6g -> %.6g, damping %.3g, elastic %.3g (site drag would take %.3g)\n", ke0,
              b.kinetic, b.damping, b.elastic.total(), ke0 * (1 - std::exp(-2 * p.bond_damping * 400 * p.dt)));
  // the spin stretches the sheet (centrifugal, ~ (w L)^2 of the kinetic energy) and the dashpots
  // damp that small vibration only
  EXPECT_LT(b.damping, 1e-4 * ke0);
  EXPECT_NEAR(b.kinetic, ke0, 1e-4 * ke0);
}

// The same sheet with random site velocities: the dashpots conserve momentum and angular
// momentum (no net load) and remove the vibration's energy, booked so that the balance closes.
TEST(BondDashpot, ASheetsVibrationDecaysWithMomentaKeptAndTheBookClosed) {
  Model m = free_sheet(5);
  std::mt19937_64 g(11);
  std::normal_distribution<double> N(0, 1);
  for (int k = 0; k < m.n; ++k) {
    m.V.col(k) = 1e-3 * Vec3(N(g), N(g), N(g));
    m.W.col(k) = 1e-3 * Vec3(N(g), N(g), N(g));
  }
  const Momenta before = momenta(m);
  const DynamicsParams p = dashpots_only(m);
  Dynamics d(m, p);
  d.advance(2000);
  const Momenta after = momenta(m);
  const EnergyBudget b = d.budget();
  // what rigid motion the random start had stays: the kinetic energy of the centre-of-mass motion
  double M = 0;  // a plain loop: Eigen's vectorised sum trips a GCC 12 AVX-512 -Wmaybe-uninitialized false positive
  for (int k = 0; k < m.n; ++k) M += m.mass[k];
  const double ke_cm = 0.5 * before.P.squaredNorm() / M;
  std::printf("vibration: kinetic %.4g -> %.4g (centre of mass %.3g), damping %.4g, balance error %.3g; |dP| %.3g, |dL| %.3g of |L| %.3g\n",
              before.kinetic, b.kinetic, ke_cm, b.damping, b.balance_error(), (after.P - before.P).norm(),
              (after.L - before.L).norm(), before.L.norm());
  // momenta to rounding (measured: |dP| 3e-17, |dL| 1.5e-16 against a momentum scale sqrt(2 M K) = 0.37)
  const double scale = std::sqrt(2 * M * before.kinetic);
  EXPECT_LT((after.P - before.P).norm(), 1e-12 * scale);
  EXPECT_LT((after.L - before.L).norm(), 1e-11 * scale * 16);
  EXPECT_GT(b.damping, 0.5 * before.kinetic) << "the dashpots did not damp the vibration";
  EXPECT_LT(std::abs(b.balance_error()), 1e-3 * before.kinetic);
}

TEST(BondDashpot, AnUnstableRateIsRefused) {
  Model m = free_sheet(6);
  DynamicsParams p;
  p.dt = 0.5 * critical_time_step(m, 6.0);
  p.bond_damping = 1.0 / p.dt;  // gamma_b dt z_max = z_max > 1
  EXPECT_THROW(Dynamics(m, p), std::invalid_argument);
}
