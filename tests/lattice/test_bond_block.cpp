// The vector bond kernel (lattice/bond_block.hpp) against the scalar one (bond_update() for every
// bond, ForceWorkspace::scalar_kernel): the same forces, torques, energies, plastic updates and
// broken bonds to round-off, on random states that stay elastic, that yield, and that break, over
// several evaluations (so that bonds with their own directors, BondFrames, enter the blocks), on
// one and two threads.
#include <gtest/gtest.h>

#include <omp.h>

#include <cmath>
#include <limits>
#include <random>

#include "lattice/forces.hpp"
#include "meshing/random_lattice.hpp"

using namespace tearlab;
using namespace tearlab::lattice;

namespace {

Model model(double yield, double fracture, bool plastic_transverse_shear = false) {
  meshing::SheetGeometry g;
  g.length = 40;
  g.width = 24;
  g.notch_length = 8;
  const meshing::Lattice lat = meshing::make_random_lattice(g, 1.0, 11);
  SheetMaterial mat;
  mat.yield_strain = yield;
  mat.fracture_strain = fracture;
  mat.plastic_transverse_shear = plastic_transverse_shear;
  return build_model(lat, mat, 0);
}

// A random state: the reference sheet with a smooth stretch and bump of amplitude `a` plus noise
// `dx` on the positions, each site rotated by a random rotation vector of `dphi` per component.
void deform(Model& m, std::uint64_t seed, double a, double dx, double dphi) {
  std::mt19937_64 g(seed);
  std::normal_distribution<double> N(0, 1);
  for (int k = 0; k < m.n; ++k) {
    const double x = m.X_ref(0, k), y = m.X_ref(1, k);
    m.X.col(k) = m.X_ref.col(k) + Vec3(a * 0.02 * x, 0, a * 2 * std::sin(x / 7) * std::cos(y / 5)) +
                 dx * Vec3(N(g), N(g), N(g));
    const Vec3 phi = dphi * Vec3(N(g), N(g), N(g));
    const Eigen::Quaterniond q(Eigen::AngleAxisd(phi.norm(), phi.norm() > 0 ? phi.normalized() : Vec3::UnitZ()));
    m.Q.col(k) << q.w(), q.x(), q.y(), q.z();
  }
}

double max_abs(const Eigen::Matrix3Xd& a) {
  double r = 0;
  for (Eigen::Index k = 0; k < a.size(); ++k) r = std::max(r, std::abs(a.data()[k]));
  return r;
}

struct Outcome {
  std::size_t intact = 0, vector_bonds = 0, flowed = 0, broken = 0;
};

// Evaluates the same sequence of states with both kernels and compares everything after each.
Outcome compare_kernels(Model m, double a, double dx, double dphi, int evaluations, int threads) {
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);
  Model ms = m, mv = m;
  ForceWorkspace ws, wv;
  ws.scalar_kernel = true;
  Outcome o;
  for (int e = 0; e < evaluations; ++e) {
    const double grow = 1.0 + 0.25 * e;  // later states deform further (bonds flow again)
    deform(ms, 100 + static_cast<std::uint64_t>(e), grow * a, dx, dphi);
    deform(mv, 100 + static_cast<std::uint64_t>(e), grow * a, dx, dphi);
    Eigen::Matrix3Xd Fs, Ts, Fv, Tv;
    const ForceSummary s = compute_forces(ms, 0.5 * e, {}, 1.0, ws, Fs, Ts);
    const ForceSummary v = compute_forces(mv, 0.5 * e, {}, 1.0, wv, Fv, Tv);
    const double fscale = std::max(max_abs(Fs), 1e-300), tscale = std::max(max_abs(Ts), 1e-300);
    EXPECT_LT(max_abs(Fs - Fv), 1e-12 * fscale) << "evaluation " << e;
    EXPECT_LT(max_abs(Ts - Tv), 1e-12 * tscale) << "evaluation " << e;
    const double es = s.bond_energy.total();
    EXPECT_NEAR(v.bond_energy.axial, s.bond_energy.axial, 1e-12 * es);
    EXPECT_NEAR(v.bond_energy.shear, s.bond_energy.shear, 1e-12 * es);
    EXPECT_NEAR(v.bond_energy.bending, s.bond_energy.bending, 1e-12 * es);
    EXPECT_NEAR(v.bond_energy.torsion, s.bond_energy.torsion, 1e-12 * es);
    EXPECT_NEAR(v.plastic_work, s.plastic_work, 1e-12 * std::max(es, 1e-300));
    EXPECT_NEAR(v.fracture_energy, s.fracture_energy, 1e-12 * std::max(es, 1e-300));
    EXPECT_EQ(v.broken, s.broken) << "evaluation " << e;
    EXPECT_EQ(s.vector_bonds, 0u) << "the scalar kernel evaluates every bond itself";
    // the bonds' state: rest lengths, directors, plastic work, fracture
    EXPECT_EQ(ms.bonds.size(), mv.bonds.size());
    for (std::size_t b = 0; b < ms.bonds.size(); ++b) {
      const Bond x = ms.bond(b), y = mv.bond(b);
      EXPECT_EQ(x.mode, y.mode) << "bond " << b;
      EXPECT_NEAR(x.L0, y.L0, 1e-13 * x.L0_ref) << "bond " << b;
      EXPECT_NEAR(x.plastic_work, y.plastic_work, 1e-12 * std::max(es, 1e-300)) << "bond " << b;
      EXPECT_LT((x.d_i - y.d_i).norm() + (x.d_j - y.d_j).norm() + (x.e_i - y.e_i).norm() + (x.e_j - y.e_j).norm(),
                1e-12)
          << "bond " << b;
      EXPECT_EQ(x.rotated, y.rotated) << "bond " << b;
    }
    o.vector_bonds += v.vector_bonds;
  }
  for (const BondRecord& r : mv.bonds) {
    o.intact += !r.broken();
    o.broken += r.broken();
    o.flowed += !r.broken() && r.plastic_work > 0;
  }
  omp_set_num_threads(before);
  return o;
}

}  // namespace

// Small deformation of an elastic-plastic sheet: no bond yields, the vector kernel evaluates
// every bond.
TEST(BondBlock, ElasticStatesEqualTheScalarKernel) {
  const Model m = model(0.02, 0.4);
  for (int threads : {1, 2}) {
    const Outcome o = compare_kernels(m, 0.05, 0.002, 0.002, 3, threads);
    EXPECT_EQ(o.flowed, 0u);
    EXPECT_EQ(o.broken, 0u);
    EXPECT_EQ(o.vector_bonds, 3 * o.intact) << threads << " threads";  // 3 evaluations
  }
}

// Yielding: stretches and bends beyond eps_y = 0.01 in a part of the bonds, over several
// evaluations (bonds with BondFrames then sit in the blocks beside reference ones), with the
// transverse shear elastic (the runs' default: only s . c' yields) and plastic (all of s).
TEST(BondBlock, YieldingStatesEqualTheScalarKernel) {
  for (bool plastic_transverse : {false, true}) {
    const Model m = model(0.01, 0.4, plastic_transverse);
    // (with all of s yielding, the chord's tilt by the bump and by the noise takes every bond
    // past eps_y at the other mode's a = 0.5, dx = 0.01: smaller ones here)
    const double a = plastic_transverse ? 0.1 : 0.5, dx = plastic_transverse ? 0.002 : 0.01;
    for (int threads : {1, 2}) {
      const Outcome o = compare_kernels(m, a, dx, 0.002, 6, threads);
      EXPECT_GT(o.flowed, o.intact / 20) << "a good part of the bonds flowed";
      EXPECT_LT(o.flowed, o.intact) << "and some stayed elastic";
      EXPECT_GT(o.vector_bonds, 0u);
    }
  }
}

// Rotations alone: the sites of the unstretched sheet turned by random rotation vectors (0.08 rad
// per component), which takes the sway, bending and torsion of part of the bonds past their
// limits.
TEST(BondBlock, RotatedSitesEqualTheScalarKernel) {
  const Model m = model(0.01, 0.4);
  const Outcome o = compare_kernels(m, 0.0, 0.0, 0.08, 3, 1);
  EXPECT_GT(o.flowed, 0u) << "some bonds flowed";
  EXPECT_GT(o.vector_bonds, 0u) << "and some stayed in the vector kernel";
}

// Breaking: random states past gamma_s for a part of the bonds, brittle and ductile.
TEST(BondBlock, BreakingStatesEqualTheScalarKernel) {
  for (double yield : {std::numeric_limits<double>::infinity(), 0.02}) {
    const Model m = model(yield, 0.1);
    const Outcome o = compare_kernels(m, 0.3, 0.02, 0.02, 4, 2);
    EXPECT_GT(o.broken, 10u) << "yield " << yield;
    EXPECT_GT(o.intact, o.broken / 4) << "yield " << yield;  // a good part stays intact
    EXPECT_GT(o.vector_bonds, 0u) << "yield " << yield;
  }
}
