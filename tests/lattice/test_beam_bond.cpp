// The beam bond: loads are the exact negative gradient of its energy, the energy is invariant
// under rigid motion, plasticity and fracture follow the stated rules.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "bond_fixture.hpp"

using namespace tearlab::lattice;
using tearlab::lattice::testing::BondCase;
using tearlab::lattice::testing::random_case;
using tearlab::lattice::testing::rot;

namespace {

double U(const BondCase& c) { return bond_energy(c.b, c.xi, c.Ri, c.xj, c.Rj).total(); }

// Central differences of U with respect to positions and world rotation increments of
// both ends: returns (-dU/dx_i, -dU/dx_j, -dU/dphi_i, -dU/dphi_j).
BondLoad fd_load(const BondCase& c0, double h) {
  BondLoad l;
  for (int k = 0; k < 3; ++k) {
    const Vec3 e = Vec3::Unit(k) * h;
    BondCase p = c0, m = c0;
    p.xi += e; m.xi -= e;
    l.f_i[k] = -(U(p) - U(m)) / (2 * h);
    p = c0; m = c0;
    p.xj += e; m.xj -= e;
    l.f_j[k] = -(U(p) - U(m)) / (2 * h);
    p = c0; m = c0;
    p.Ri = rot(e) * c0.Ri; m.Ri = rot(-e) * c0.Ri;
    l.tau_i[k] = -(U(p) - U(m)) / (2 * h);
    p = c0; m = c0;
    p.Rj = rot(e) * c0.Rj; m.Rj = rot(-e) * c0.Rj;
    l.tau_j[k] = -(U(p) - U(m)) / (2 * h);
  }
  return l;
}

void expect_close(const Vec3& a, const Vec3& b, double tol, const char* what) {
  EXPECT_LE((a - b).norm(), tol * (1 + b.norm())) << what << ": " << a.transpose() << " vs " << b.transpose();
}

// The analytic loads of case c against central differences of its energy.
void expect_loads_match_fd(const BondCase& c) {
  const BondLoad a = bond_load(c.b, c.xi, c.Ri, c.xj, c.Rj);
  const BondLoad f = fd_load(c, 1e-6);
  expect_close(a.f_i, f.f_i, 1e-6, "f_i");
  expect_close(a.f_j, f.f_j, 1e-6, "f_j");
  expect_close(a.tau_i, f.tau_i, 1e-6, "tau_i");
  expect_close(a.tau_j, f.tau_j, 1e-6, "tau_j");
}

// Case c moved by the rigid rotation Q about the origin (positions and end frames).
BondCase rotated(const BondCase& c, const Mat3& Q) {
  BondCase m = c;
  m.xi = Q * c.xi;
  m.xj = Q * c.xj;
  m.Ri = Q * c.Ri;
  m.Rj = Q * c.Rj;
  return m;
}

}  // namespace

TEST(BeamBond, RotationFromQuaternionIsEigensMatrix) {
  // the one quaternion -> matrix formula of both kernels, against Eigen's, on random unit
  // quaternions: element c of the column-major matrix is r<c>
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
    const QuatRotation r = rotation_from_quaternion(q.w(), q.x(), q.y(), q.z());
    const double mine[9] = {r.r0, r.r1, r.r2, r.r3, r.r4, r.r5, r.r6, r.r7, r.r8};
    const Mat3 R = q.toRotationMatrix();
    for (int c = 0; c < 9; ++c) EXPECT_NEAR(mine[c], R(c % 3, c / 3), 1e-15) << "element " << c;
  }
}

TEST(BeamBond, LoadsAreMinusTheGradientOfTheEnergy) {
  std::mt19937_64 g(11);
  for (double ang : {0.05, 0.5, 1.5}) {
    for (int trial = 0; trial < 40; ++trial) expect_loads_match_fd(random_case(g, ang, 3.0));
  }
}

TEST(BeamBond, RigidMotionCostsNothing) {
  std::mt19937_64 g(5);
  for (int trial = 0; trial < 50; ++trial) {
    BondCase c = random_case(g, 0.0, 0.0, 0.0);
    c.xj = c.xi + c.b.L0 * c.b.n0;  // rest state
    const Mat3 Q = rot(Vec3(2.5, -1.0, 0.7) * (trial / 50.0 + 0.1));
    const Vec3 t(3, -4, 5);
    BondCase m = c;
    m.xi = Q * c.xi + t;
    m.xj = Q * c.xj + t;
    m.Ri = Q * c.Ri;
    m.Rj = Q * c.Rj;
    EXPECT_NEAR(U(m), 0.0, 1e-24);
    const BondLoad l = bond_load(m.b, m.xi, m.Ri, m.xj, m.Rj);
    EXPECT_LT(l.f_i.norm() + l.tau_i.norm() + l.tau_j.norm(), 1e-12);
  }
}

TEST(BeamBond, DeformedEnergyIsFrameIndifferentAndBalanced) {
  std::mt19937_64 g(8);
  for (int trial = 0; trial < 30; ++trial) {
    const BondCase c = random_case(g, 0.8, 0.0);
    EXPECT_NEAR(U(rotated(c, rot(Vec3(0.3, 2.9, -1.2)))), U(c), 1e-12 * (1 + U(c)));
    // Linear and angular momentum balance of the bond's loads.
    const BondLoad l = bond_load(c.b, c.xi, c.Ri, c.xj, c.Rj);
    EXPECT_LT((l.f_i + l.f_j).norm(), 1e-12);
    const Vec3 M = c.xi.cross(l.f_i) + c.xj.cross(l.f_j) + l.tau_i + l.tau_j;
    EXPECT_LT(M.norm(), 1e-10);
  }
}

TEST(BeamBond, ModesAreSeparated) {
  Bond b;
  b.n0 = b.d_i = b.d_j = Vec3::UnitX();
  b.e_i = b.e_j = Vec3::UnitZ();
  b.k_n = 1; b.k_s = 0.1; b.k_b = 0.05; b.k_t = 0.01; b.M_p = 1e9;
  const Vec3 xi(0, 0, 0), xj(1, 0, 0);
  const double beta = 0.1;
  // pure bending about y: ends rotate +beta and -beta
  BondEnergy e = bond_energy(b, xi, rot(Vec3(0, beta, 0)), xj, rot(Vec3(0, -beta, 0)));
  EXPECT_NEAR(e.bending, 0.5 * b.k_b * std::pow(std::sin(2 * beta), 2), 1e-14);
  EXPECT_NEAR(e.shear + e.axial + e.torsion, 0.0, 1e-14);
  // pure sway: both ends rotate by beta about z, the chord does not
  e = bond_energy(b, xi, rot(Vec3(0, 0, beta)), xj, rot(Vec3(0, 0, beta)));
  EXPECT_NEAR(e.shear, 0.5 * b.k_s * std::pow(std::sin(beta), 2), 1e-14);
  EXPECT_NEAR(e.bending + e.axial + e.torsion, 0.0, 1e-14);
  // pure twist about the chord
  e = bond_energy(b, xi, rot(Vec3(beta, 0, 0)), xj, rot(Vec3(-beta, 0, 0)));
  EXPECT_NEAR(e.torsion, 0.5 * b.k_t * std::pow(std::sin(2 * beta), 2), 1e-14);
  EXPECT_NEAR(e.bending + e.axial + e.shear, 0.0, 1e-14);
  // pure stretch
  e = bond_energy(b, xi, Mat3::Identity(), Vec3(1.1, 0, 0), Mat3::Identity());
  EXPECT_NEAR(e.axial, 0.5 * 0.01, 1e-14);
  EXPECT_NEAR(e.total(), e.axial, 1e-14);
}

TEST(BeamBond, AxialReturnMappingAndDissipation) {
  Bond b;
  b.n0 = b.d_i = b.d_j = Vec3::UnitX();
  b.e_i = b.e_j = Vec3::UnitZ();
  b.k_n = 1; b.k_s = 0.1; b.k_b = 0.05; b.k_t = 0.01; b.M_p = 1e9;
  const BondLimits lim{0.01, 0.4};
  const Mat3 I = Mat3::Identity();
  // elastic below yield
  BondUpdate u = bond_update(b, lim, 0, Vec3::Zero(), I, Vec3(1.005, 0, 0), I);
  EXPECT_DOUBLE_EQ(b.L0, 1.0);
  EXPECT_DOUBLE_EQ(u.plastic_work, 0.0);
  // beyond yield: the elastic strain sits on the limit, the force is capped
  u = bond_update(b, lim, 0, Vec3::Zero(), I, Vec3(1.05, 0, 0), I);
  EXPECT_NEAR((1.05 - b.L0) / b.L0, 0.01, 1e-12);
  EXPECT_NEAR(-u.load.f_j.x(), b.k_n * 0.01 * b.L0, 1e-12);
  EXPECT_NEAR(u.plastic_work, 0.5 * 0.05 * 0.05 - u.energy.axial, 1e-12);
  // fracture on total strain even though the elastic strain is small
  u = bond_update(b, lim, 2.5, Vec3::Zero(), I, Vec3(1.41, 0, 0), I);
  EXPECT_TRUE(u.broke);
  EXPECT_EQ(b.mode, 1);
  EXPECT_DOUBLE_EQ(b.break_time, 2.5);
  EXPECT_GT(u.fracture_energy, 0.0);
  EXPECT_EQ(u.load.f_j.norm(), 0.0);
}

TEST(BeamBond, CompressionDoesNotBreakShearDoes) {
  Bond b;
  b.n0 = b.d_i = b.d_j = Vec3::UnitX();
  b.e_i = b.e_j = Vec3::UnitZ();
  b.k_n = 1; b.k_s = 0.1; b.k_b = 0.05; b.k_t = 0.01; b.M_p = 1e9;
  const BondLimits lim{std::numeric_limits<double>::infinity(), 0.4};
  const Mat3 I = Mat3::Identity();
  Bond c = b;
  EXPECT_FALSE(bond_update(c, lim, 0, Vec3::Zero(), I, Vec3(0.5, 0, 0), I).broke);
  // transverse offset of 0.45 rad of chord rotation: shear angle sin(0.45) > 0.4
  c = b;
  const double a = 0.45;
  BondUpdate u = bond_update(c, lim, 0, Vec3::Zero(), I, Vec3(std::cos(a), std::sin(a), 0), I);
  EXPECT_TRUE(u.broke);
  EXPECT_EQ(c.mode, 2);
}

TEST(BeamBond, BendingSaturatesAtThePlasticMoment) {
  Bond b;
  b.n0 = b.d_i = b.d_j = Vec3::UnitX();
  b.e_i = b.e_j = Vec3::UnitZ();
  b.k_n = 1; b.k_s = 0.1; b.k_b = 0.05; b.k_t = 0.01; b.M_p = 0.002;
  const BondLimits lim{0.01, 0.4};
  double M = 0;
  double work = 0;
  for (int s = 1; s <= 2000; ++s) {
    const double beta = 0.0002 * s;  // half of the relative rotation
    BondUpdate u = bond_update(b, lim, 0, Vec3::Zero(), rot(Vec3(0, beta, 0)), Vec3(1, 0, 0), rot(Vec3(0, -beta, 0)));
    M = u.load.tau_j.norm();
    work += u.plastic_work;
    EXPECT_LE(b.k_b * bond_strain(b, Vec3::Zero(), rot(Vec3(0, beta, 0)), Vec3(1, 0, 0), rot(Vec3(0, -beta, 0))).b.norm(),
              b.M_p * (1 + 1e-9));
  }
  EXPECT_NEAR(M, b.M_p, 1e-3 * b.M_p);
  // plastic work = M_p times the plastic rotation (0.8 total rotation minus the elastic part);
  // each step's elastic overshoot 1/2 k_b dpsi^2 is lost too (0.4% here)
  EXPECT_NEAR(work, b.M_p * (0.8 - b.M_p / b.k_b), 0.02 * b.M_p * 0.8);
}

// With elastic transverse shear (the Kirchhoff constraint of the thin sheet, kept elastic), only
// the in-plane sway s . c' yields: a chord tilted out of the sheet's plane stays elastic however
// far it tilts (until fracture), an in-plane sway returns to |s . c'| = eps_y with positive
// plastic work, and the transverse part of s is left as it was. A rigid rotation of the whole
// state changes none of this.
TEST(BeamBond, ElasticTransverseShearYieldsOnlyInPlane) {
  Bond b0;
  b0.n0 = b0.d_i = b0.d_j = Vec3::UnitX();
  b0.e_i = b0.e_j = Vec3::UnitZ();
  b0.k_n = 1; b0.k_s = 0.1; b0.k_b = 0.05; b0.k_t = 0.01; b0.M_p = 1e9;
  BondLimits lim{0.01, 0.4};
  lim.elastic_transverse_shear = true;
  for (const Vec3& rigid : {Vec3(0, 0, 0), Vec3(0.7, -1.2, 2.0)}) {
    const Mat3 Q = rot(rigid);
    // out of plane: chord tilted by 0.2 rad towards z, both ends untouched
    Bond b = b0;
    const Vec3 xt = Q * Vec3(std::cos(0.2), 0, std::sin(0.2));
    BondUpdate u = bond_update(b, lim, 0, Vec3::Zero(), Q, xt, Q);
    EXPECT_FALSE(u.broke);
    EXPECT_FALSE(b.rotated);
    EXPECT_EQ(u.plastic_work, 0.0);
    EXPECT_NEAR(u.energy.shear, 0.5 * b.k_s * std::sin(0.2) * std::sin(0.2), 1e-12);
    // in plane: the same tilt towards y yields back to the limit
    b = b0;
    const Vec3 xs = Q * Vec3(std::cos(0.2), std::sin(0.2), 0);
    u = bond_update(b, lim, 0, Vec3::Zero(), Q, xs, Q);
    EXPECT_TRUE(b.rotated);
    EXPECT_GT(u.plastic_work, 0.0);
    const BondStrain st = bond_strain(b, Vec3::Zero(), Q, xs, Q);
    EXPECT_NEAR(st.s.norm(), 0.01, 1e-9);
    EXPECT_NEAR(u.plastic_work, 0.5 * b.k_s * (std::sin(0.2) * std::sin(0.2) - 1e-4), 1e-9);
    // both at once: the in-plane part returns, the transverse part stays
    b = b0;
    const Vec3 dir = Vec3(1, 0.1, 0.15).normalized();
    const Vec3 xb = Q * dir;
    const BondStrain s0 = bond_strain(b, Vec3::Zero(), Q, xb, Q);
    u = bond_update(b, lim, 0, Vec3::Zero(), Q, xb, Q);
    const BondStrain s1 = bond_strain(b, Vec3::Zero(), Q, xb, Q);
    const Vec3 cp = Q * Vec3::UnitZ();  // the ends' normal
    const Vec3 n = xb.normalized();
    const Vec3 c_perp = (cp - n * n.dot(cp)).normalized();
    EXPECT_NEAR(std::abs(s1.s.dot(c_perp)), 0.01, 1e-9);
    EXPECT_NEAR((s1.s - c_perp * s1.s.dot(c_perp)).norm(), (s0.s - c_perp * s0.s.dot(c_perp)).norm(), 1e-12);
    EXPECT_GT(u.plastic_work, 0.0);
  }
  // the default (every mode yields) returns the transverse tilt too
  Bond b = b0;
  const BondUpdate u = bond_update(b, BondLimits{0.01, 0.4}, 0, Vec3::Zero(), Mat3::Identity(),
                                   Vec3(std::cos(0.2), 0, std::sin(0.2)), Mat3::Identity());
  EXPECT_TRUE(b.rotated);
  EXPECT_GT(u.plastic_work, 0.0);
}

// After plastic flow (rest length, chord and normal directors moved by the return mapping, with
// transverse shear plastic or elastic): the loads are still the exact negative gradient of the
// energy, at the state where the bond flowed and at states around it, the energy is invariant
// under a large rigid rotation, and the flow dissipated energy.
TEST(BeamBond, LoadsAreMinusTheGradientAfterPlasticFlow) {
  std::mt19937_64 g(23);
  std::uniform_real_distribution<double> U01(-1, 1);
  for (const bool elastic_transverse : {false, true}) {
    BondLimits lim{0.01, 10.0};  // fracture out of reach
    lim.elastic_transverse_shear = elastic_transverse;
    int flowed = 0;
    for (int trial = 0; trial < 40; ++trial) {
      BondCase c = random_case(g, 0.6, 3.0);
      c.b.M_p = 0.002;
      const Bond before = c.b;
      const BondUpdate u = bond_update(c.b, lim, 0, c.xi, c.Ri, c.xj, c.Rj);
      EXPECT_GE(u.plastic_work, 0.0);
      if (c.b.rotated || c.b.L0 != before.L0 || c.b.e_i != before.e_i) ++flowed;
      for (int k = 0; k < 2; ++k) {
        BondCase p = c;
        if (k == 1) {  // a state around it
          p.xj += 0.05 * Vec3(U01(g), U01(g), U01(g));
          p.Ri = rot(0.1 * Vec3(U01(g), U01(g), U01(g))) * p.Ri;
          p.Rj = rot(0.1 * Vec3(U01(g), U01(g), U01(g))) * p.Rj;
        }
        expect_loads_match_fd(p);
        EXPECT_NEAR(U(rotated(p, rot(Vec3(-1.9, 0.4, 2.2)))), U(p), 1e-12 * (1 + U(p)));
      }
    }
    EXPECT_GE(flowed, 35) << "the random states should mostly be beyond yield";
  }
}
