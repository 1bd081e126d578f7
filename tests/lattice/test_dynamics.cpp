// Time integration: energy conservation without damping, the energy budget with a tool,
// the bulk kernel against single-bond evaluation, determinism.
#include <gtest/gtest.h>

#include <omp.h>

#include <cmath>
#include <limits>
#include <random>

#include "lattice/dynamics.hpp"
#include "lattice/forces.hpp"
#include "meshing/random_lattice.hpp"

using namespace tearlab;
using namespace tearlab::lattice;

namespace {

Model small_model(double L, double W, std::uint64_t seed, double yield = std::numeric_limits<double>::infinity()) {
  meshing::SheetGeometry g;
  g.length = L;
  g.width = W;
  const meshing::Lattice lat = meshing::make_random_lattice(g, 1.0, seed);
  SheetMaterial mat;
  mat.yield_strain = yield;
  mat.fracture_strain = 10;  // no fracture
  return build_model(lat, mat, 0);
}

void perturb(Model& m, std::uint64_t seed, double v, double w) {
  std::mt19937_64 g(seed);
  std::normal_distribution<double> N(0, 1);
  for (int k = 0; k < m.n; ++k) {
    m.V.col(k) = v * Vec3(N(g), N(g), N(g));
    m.W.col(k) = w * Vec3(N(g), N(g), N(g));
  }
}

// Random deformed state: every site displaced by dx N(0, 1) per component and rotated by a
// rotation vector of dphi N(0, 1) per component (large rotations for dphi ~ 0.3).
void scramble(Model& m, std::uint64_t seed, double dx, double dphi) {
  std::mt19937_64 g(seed);
  std::normal_distribution<double> N(0, 1);
  for (int k = 0; k < m.n; ++k) {
    m.X.col(k) += dx * Vec3(N(g), N(g), N(g));
    const Vec3 phi = dphi * Vec3(N(g), N(g), N(g));
    const Eigen::Quaterniond q(Eigen::AngleAxisd(phi.norm(), phi.normalized()));
    m.Q.col(k) << q.w(), q.x(), q.y(), q.z();
  }
}

// max |a_ij| with a plain loop (Eigen's vectorised maxCoeff trips a GCC 12 AVX-512
// -Wmaybe-uninitialized false positive)
double max_abs(const Eigen::Matrix3Xd& a) {
  double m = 0;
  for (Eigen::Index k = 0; k < a.size(); ++k) m = std::max(m, std::abs(a.data()[k]));
  return m;
}

double total_energy(const Dynamics& d) {
  const EnergyBudget b = d.budget();
  return b.elastic.total() + b.repulsion + b.kinetic;
}

}  // namespace

// A smooth initial state (a 1 % stretch and an out-of-plane bump), released from rest without
// damping. critical_time_step() is a Gershgorin bound: the measured stability limit is
// 1.5-2 times it, so the factors below are fractions of a conservative limit.
double max_energy_error(double dt_factor, int steps) {
  Model m = small_model(20, 20, 3);
  for (int k = 0; k < m.n; ++k) {
    const double x = m.X(0, k), y = m.X(1, k);
    m.X(2, k) = 0.2 * std::sin(M_PI * x / 20) * std::sin(M_PI * y / 20);
    m.X(0, k) *= 1.01;
  }
  DynamicsParams p;
  p.damping = 0;
  p.k_rep = 1;
  p.dt = dt_factor * critical_time_step(m, 6 * p.k_rep);
  Dynamics d(m, p);
  const double E0 = total_energy(d);
  double worst = 0;
  for (int s = 0; s < steps; ++s) {
    d.step();
    if (s % 50 == 49) worst = std::max(worst, std::abs(total_energy(d) - E0) / E0);
  }
  return worst;
}

TEST(Dynamics, HalfAngleSeriesEqualsLibmToRounding) {
  // the series branch (x <= 0.1) against std::cos / std::sin: within two ulps of each value
  const double dt = 0.37;
  for (double x : {1e-12, 1e-6, 3e-4, 0.01, 0.05, 0.0999, 0.1, 0.1001, 0.5, 2.0}) {
    double c = 0, s = 0;
    half_angle_rotation(x, dt, c, s);
    const double c_ref = std::cos(x), s_ref = 0.5 * dt * (std::sin(x) / x);
    EXPECT_LE(std::abs(c - c_ref), 2 * std::numeric_limits<double>::epsilon() * std::abs(c_ref)) << "x = " << x;
    EXPECT_LE(std::abs(s - s_ref), 2 * std::numeric_limits<double>::epsilon() * std::abs(s_ref)) << "x = " << x;
  }
}

TEST(Dynamics, EnergyIsConservedWithoutDamping) {
  const double e = max_energy_error(0.04, 10000);
  RecordProperty("relative_energy_error", std::to_string(e));
  EXPECT_LT(e, 1e-4);
}

TEST(Dynamics, IntegratorIsSecondOrder) {
  // bounded energy error of velocity Verlet scales as dt^2
  const double e1 = max_energy_error(0.4, 2000), e2 = max_energy_error(0.2, 4000);
  EXPECT_GT(e1 / e2, 3.0) << e1 << " " << e2;
  EXPECT_LT(e1 / e2, 5.5) << e1 << " " << e2;
}

TEST(Dynamics, BulkKernelEqualsSingleBondEvaluation) {
  Model m = small_model(12, 10, 5);
  perturb(m, 2, 0.0, 0.0);
  scramble(m, 9, 0.05, 0.3);
  Eigen::Matrix3Xd F(3, m.n), T(3, m.n);
  ForceWorkspace ws;
  Model copy = m;
  compute_forces(m, 0, {}, 1.0, ws, F, T);
  Eigen::Matrix3Xd F1 = Eigen::Matrix3Xd::Zero(3, m.n), T1 = Eigen::Matrix3Xd::Zero(3, m.n);
  for (std::size_t k = 0; k < copy.bonds.size(); ++k) {
    Bond b = copy.bond(k);
    const Mat3 Ri = rotation_of(copy, b.i), Rj = rotation_of(copy, b.j);
    const BondUpdate u = bond_update(b, copy.limits, 0, copy.X.col(b.i), Ri, copy.X.col(b.j), Rj);
    F1.col(b.i) += u.load.f_i;
    F1.col(b.j) += u.load.f_j;
    T1.col(b.i) += u.load.tau_i;
    T1.col(b.j) += u.load.tau_j;
  }
  EXPECT_LT(max_abs(F - F1), 1e-12);
  EXPECT_LT(max_abs(T - T1), 1e-12);
  EXPECT_GT(max_abs(F), 1e-3);  // the state is really deformed
}

// Owner-computes threading (forces.hpp): on 1, 2 and 3 threads the forces and torques agree to
// rounding, including the bonds and repulsion pairs whose two sites belong to different threads,
// and every bond is evaluated once (the energies agree too).
TEST(Dynamics, ForcesDoNotDependOnTheThreadCount) {
  Model m = small_model(30, 20, 7);
  scramble(m, 3, 0.15, 0.2);
  // every non-bonded pair closer than h (found as the solver does, bonds excluded)
  const contact::ExclusionList excl = contact::ExclusionList::from_pairs(m.n, [&] {
    std::vector<contact::IndexPair> p;
    for (const BondRecord& b : m.bonds) p.push_back({b.i, b.j});
    return p;
  }());
  // cutoff h + skin, as the Verlet list
  const std::vector<contact::IndexPair> pairs = contact::find_close_pairs(m.X, 1.5, &excl);
  ASSERT_GT(pairs.size(), 10u);
  auto run = [&](int threads, ForceSummary& s) {
    const int before = omp_get_max_threads();
    omp_set_num_threads(threads);
    Model c = m;
    ForceWorkspace ws;
    Eigen::Matrix3Xd F, T;
    s = compute_forces(c, 0, pairs, 1.0, ws, F, T);
    omp_set_num_threads(before);
    Eigen::Matrix<double, 6, Eigen::Dynamic> FT(6, m.n);
    FT << F, T;
    return FT;
  };
  ForceSummary s1, s2, s3;
  const Eigen::Matrix<double, 6, Eigen::Dynamic> a = run(1, s1), b = run(2, s2), c = run(3, s3);
  EXPECT_GT(s1.repulsion_energy, 0);
  double scale = 0, d2 = 0, d3 = 0;
  for (Eigen::Index k = 0; k < a.size(); ++k) {
    scale = std::max(scale, std::abs(a.data()[k]));
    d2 = std::max(d2, std::abs(a.data()[k] - b.data()[k]));
    d3 = std::max(d3, std::abs(a.data()[k] - c.data()[k]));
  }
  EXPECT_GT(scale, 1e-2);
  EXPECT_LT(d2, 1e-12 * scale);
  EXPECT_LT(d3, 1e-12 * scale);
  EXPECT_NEAR(s2.bond_energy.total(), s1.bond_energy.total(), 1e-12 * s1.bond_energy.total());
  EXPECT_NEAR(s3.repulsion_energy, s1.repulsion_energy, 1e-12 * s1.repulsion_energy);
}

TEST(Dynamics, RejectsBondsOutOfOwnerOrder) {
  Model m = small_model(8, 8, 2);
  std::swap(m.bonds.front(), m.bonds.back());
  DynamicsParams p;
  p.dt = 0.01;
  EXPECT_THROW({ Dynamics d(m, p); }, std::invalid_argument);
}

// The bond journal (Dynamics::mark_bonds / undo_bonds) takes the bonds back to the mark after
// plastic flow and fracture, and copies nothing while the bonds stay elastic.
TEST(Dynamics, BondJournalUndoesFlowAndFracture) {
  Model m = small_model(16, 12, 4, 0.01);
  m.limits.fracture_strain = 0.06;
  std::mt19937_64 g(5);
  std::normal_distribution<double> N(0, 1);
  DynamicsParams p;
  p.k_rep = 1;
  p.dt = 0.3 * critical_time_step(m, 6 * p.k_rep);
  Dynamics d(m, p);
  d.mark_bonds();
  for (int s = 0; s < 20; ++s) d.step();
  EXPECT_EQ(d.journaled_bonds(), 0u) << "a sheet at rest changes no bond";
  d.mark_bonds();
  std::vector<Bond> at_mark;
  for (std::size_t b = 0; b < m.bonds.size(); ++b) at_mark.push_back(m.bond(b));
  for (int k = 0; k < m.n; ++k) m.V.col(k) += 0.3 * Vec3(N(g), N(g), N(g));  // a violent kick
  for (int s = 0; s < 40; ++s) d.step();
  std::size_t broken = 0, flowed = 0;
  for (std::size_t b = 0; b < m.bonds.size(); ++b) {
    const Bond x = m.bond(b);
    broken += x.broken() && !at_mark[b].broken();
    flowed += x.L0 != at_mark[b].L0 || x.d_i != at_mark[b].d_i;
  }
  EXPECT_GT(broken, 5u);
  EXPECT_GT(flowed, 5u);
  EXPECT_GT(m.bond_frames.size(), 0u);  // directors that left the reference state (BondRecord::frame)
  EXPECT_LE(d.journaled_bonds(), m.bonds.size());
  EXPECT_GE(d.journaled_bonds(), flowed);
  d.undo_bonds();
  for (std::size_t b = 0; b < m.bonds.size(); ++b) {
    const Bond x = m.bond(b), &y = at_mark[b];
    ASSERT_TRUE(x.L0 == y.L0 && x.d_i == y.d_i && x.d_j == y.d_j && x.e_i == y.e_i && x.e_j == y.e_j &&
                x.mode == y.mode && x.break_time == y.break_time && x.plastic_work == y.plastic_work &&
                x.rotated == y.rotated)
        << "bond " << b;
  }
  EXPECT_EQ(d.journaled_bonds(), 0u);
}

// A violent, tearing run (plastic flow, fracture, the sites of broken bonds added to the
// self-contact list between rebuilds) on one and on two threads: the same breaks, positions equal
// to rounding.
TEST(Dynamics, TearingRunAgreesOnOneAndTwoThreads) {
  auto run = [](int threads, std::int64_t& broken) {
    const int before = omp_get_max_threads();
    omp_set_num_threads(threads);
    Model m = small_model(16, 12, 4, 0.01);
    m.limits.fracture_strain = 0.06;
    DynamicsParams p;
    p.k_rep = 1;
    p.dt = 0.3 * critical_time_step(m, 6 * p.k_rep);
    Dynamics d(m, p);
    std::mt19937_64 g(5);
    std::normal_distribution<double> N(0, 1);
    for (int k = 0; k < m.n; ++k) m.V.col(k) += 0.3 * Vec3(N(g), N(g), N(g));
    for (int s = 0; s < 60; ++s) d.step();
    broken = d.broken_count();
    omp_set_num_threads(before);
    return Eigen::Matrix3Xd(m.X);
  };
  std::int64_t b1 = 0, b2 = 0;
  const Eigen::Matrix3Xd x1 = run(1, b1), x2 = run(2, b2);
  EXPECT_GT(b1, 20);
  EXPECT_EQ(b1, b2);
  EXPECT_LT(max_abs(x1 - x2), 1e-9);
}

TEST(Dynamics, SameInputSameTrajectory) {
  auto run = [] {
    Model m = small_model(15, 15, 4);
    perturb(m, 3, 0.05, 0.05);
    DynamicsParams p;
    p.dt = 0.5 * critical_time_step(m, 6.0);
    Dynamics d(m, p);
    for (int s = 0; s < 300; ++s) d.step();
    return Eigen::Matrix3Xd(m.X);
  };
  const Eigen::Matrix3Xd a = run(), b = run();
  EXPECT_EQ(max_abs(a - b), 0.0);
}

// The energy book across plastic flow and fracture, without damping or external work: a strip
// whose halves fly apart (v = -+0.1 c along x) yields, necks and breaks; stored + dissipated must
// stay equal to the initial kinetic energy. Velocity Verlet holds that only when a bond that
// breaks or flows acts along the whole step in which it does (BondUpdate::last_load in the
// closing half-kick). Measured at the run default dt = 0.5 x the Gershgorin bound: relative
// balance error 1.4e-3 with it, 6.5e-2 without (the closing kick of the broken or returned
// load left out).
namespace {
// A 30 h x 8 h strip (seed 5) that yields at 0.01 and breaks at 0.4, its halves flying apart at
// -+0.1 c along x.
Model flying_apart_strip() {
  meshing::SheetGeometry g;
  g.length = 30;
  g.width = 8;
  const meshing::Lattice lat = meshing::make_random_lattice(g, 1.0, 5);
  SheetMaterial mat;
  mat.yield_strain = 0.01;
  mat.fracture_strain = 0.4;
  Model m = build_model(lat, mat, 0);
  for (int k = 0; k < m.n; ++k) m.V(0, k) = m.X(0, k) < 15 ? -0.1 : 0.1;
  return m;
}
}  // namespace

TEST(Dynamics, EnergyBookClosesThroughPlasticFlowAndFracture) {
  Model m = flying_apart_strip();
  DynamicsParams p;
  p.damping = 0;
  p.k_rep = 1;
  p.dt = 0.5 * critical_time_step(m, 6 * p.k_rep);
  Dynamics d(m, p);
  const double E0 = d.budget().initial;
  for (int s = 0; s < 4000; ++s) d.step();
  const EnergyBudget b = d.budget();
  RecordProperty("relative_balance_error", std::to_string(b.balance_error() / E0));
  std::printf("broken %lld, plastic %.4g, fracture %.4g of %.4g; balance error %.3g (%.3g relative)\n",
              static_cast<long long>(d.broken_count()), b.plastic, b.fracture, E0, b.balance_error(),
              b.balance_error() / E0);
  ASSERT_GT(d.broken_count(), 10) << "the strip did not break";
  ASSERT_GT(b.plastic, 0.1 * E0) << "the strip did not flow";
  EXPECT_LT(std::abs(b.balance_error()), 5e-3 * E0);
}

// Dynamics::advance(k) fuses the closing kick of one step with the drift of the next; the states
// must be those of k calls of step(), bit for bit: a strip that flows and breaks, with damping,
// advanced by 1, 3 and 7 steps a call, 2 threads.
TEST(Dynamics, AdvanceEqualsStepByStepBitForBit) {
  const int before = omp_get_max_threads();
  omp_set_num_threads(2);
  struct Out {
    Eigen::Matrix3Xd X, V, W;
    Eigen::Matrix4Xd Q;
    EnergyBudget b;
    std::int64_t broken = 0, evaluations = 0, steps = 0;
    std::vector<double> break_times;
  };
  auto run = [](int per_call) {
    Model m = flying_apart_strip();
    for (int k = 0; k < m.n; ++k) m.V(2, k) = 0.02 * std::sin(m.X(0, k));
    DynamicsParams p;
    p.damping = 0.01;
    p.k_rep = 1;
    p.dt = 0.5 * critical_time_step(m, 6 * p.k_rep);
    Dynamics d(m, p);
    Out o;
    for (int done = 0; done < 2100; done += per_call) {
      d.advance(per_call);
      for (const BreakEvent& e : d.take_breaks()) o.break_times.push_back(e.time);
    }
    o.X = m.X;
    o.V = m.V;
    o.W = m.W;
    o.Q = m.Q;
    o.b = d.budget();
    o.broken = d.broken_count();
    o.evaluations = d.intact_bond_evaluations();
    o.steps = d.steps();
    return o;
  };
  const Out one = run(1);
  ASSERT_GT(one.broken, 10) << "the strip did not break";
  ASSERT_GT(one.b.plastic, 0.0);
  ASSERT_GT(one.b.damping, 0.0);
  for (int per_call : {3, 7}) {
    const Out o = run(per_call);
    EXPECT_EQ(o.steps, one.steps);
    EXPECT_EQ(max_abs(o.X - one.X), 0.0) << per_call;
    EXPECT_EQ(max_abs(o.V - one.V), 0.0) << per_call;
    EXPECT_EQ(max_abs(o.W - one.W), 0.0) << per_call;
    double dq = 0;
    for (Eigen::Index k = 0; k < o.Q.size(); ++k) dq = std::max(dq, std::abs(o.Q.data()[k] - one.Q.data()[k]));
    EXPECT_EQ(dq, 0.0) << per_call;
    EXPECT_EQ(o.b.damping, one.b.damping) << per_call;
    EXPECT_EQ(o.b.plastic, one.b.plastic) << per_call;
    EXPECT_EQ(o.b.fracture, one.b.fracture) << per_call;
    EXPECT_EQ(o.broken, one.broken);
    EXPECT_EQ(o.evaluations, one.evaluations);
    EXPECT_EQ(o.break_times, one.break_times);
  }
  omp_set_num_threads(before);
}
