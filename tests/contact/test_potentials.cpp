// Implicit potentials: penalty contact through any SDF, IPC lagged friction, pair repulsion.
// Finite-difference checks of every gradient and Hessian plus the documented properties.
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "contact/friction_potential.hpp"
#include "contact/pair_repulsion.hpp"
#include "contact/point_edge_repulsion.hpp"
#include "contact/penalty_potential.hpp"
#include "contact/sdf.hpp"
#include "finite_difference.hpp"

namespace tearlab::contact {
namespace {

using test::close;
using test::fd_gradient;
using test::fd_jacobian;
constexpr double kPi = 3.14159265358979323846;

double min_eigenvalue(const Eigen::Matrix3d& a) {
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(a).eigenvalues().minCoeff();
}

/// A symmetric 6 x 6 matrix is PSD (to a tolerance) iff A + tol I has a Cholesky factor.
bool is_psd6(const Eigen::Matrix<double, 6, 6>& a, double tol) {
  const Eigen::Matrix<double, 6, 6> shifted = a + tol * Eigen::Matrix<double, 6, 6>::Identity();
  return Eigen::LLT<Eigen::Matrix<double, 6, 6>>(shifted).info() == Eigen::Success;
}

// ------------------------------------------------------------------ penalty

TEST(PenaltyPotential, FiniteDifferencesThroughEveryShape) {
  std::vector<std::shared_ptr<SdfShape>> shapes{
      std::make_shared<CylinderSdf>(4.0, 3.0), std::make_shared<BladeSdf>(3.0, 1.0, 5.0, kPi / 4.0),
      std::make_shared<ConeSdf>(kPi / 5.0, 4.0), std::make_shared<ConeSdf>(kPi / 3.0),
      std::make_shared<HalfSpaceSdf>(Eigen::Vector3d(0.2, 0.1, 1.0), 0.3)};
  const double kappa = 37.0, delta = 0.5, h = 1e-6;
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> uni(-5.0, 5.0);
  for (const auto& shape : shapes) {
    int checked = 0;
    for (int s = 0; s < 4000 && checked < 150; ++s) {
      const Eigen::Vector3d x(uni(rng), uni(rng), uni(rng));
      const SdfEval e = shape->eval(x);
      if (!(e.phi < delta - 1e-3) || e.phi < -1.0 || std::hypot(x.x(), x.y()) < 0.2) continue;
      bool same = true;
      for (int a = 0; a < 3; ++a)
        for (double sg : {-1.0, 1.0}) {
          Eigen::Vector3d y = x;
          y(a) += sg * h;
          same = same && shape->eval(y).feature == e.feature;
        }
      if (!same || std::abs(e.phi) < 0.05) continue;
      SCOPED_TRACE(::testing::Message() << shape->name() << " at " << x.transpose());
      const auto value = [&](const Eigen::VectorXd& y) {
        return penalty_energy(shape->eval(y), kappa, delta).value;
      };
      const auto grad = [&](const Eigen::VectorXd& y) -> Eigen::VectorXd {
        return penalty_energy(shape->eval(y), kappa, delta).gradient;
      };
      const PointPotential p = penalty_energy(e, kappa, delta, HessianMode::EXACT);
      EXPECT_NEAR(p.value, 0.5 * kappa * (delta - e.phi) * (delta - e.phi), 1e-12);
      EXPECT_TRUE(close(p.gradient, fd_gradient(value, x, h), 1e-7, 1e-7));
      EXPECT_TRUE(close(p.hessian, fd_jacobian(grad, x, h), 1e-5, 1e-5));
      // Force = -gradient = lambda_n * grad phi (pushes out of the obstacle).
      EXPECT_TRUE(close(-p.gradient, penalty_normal_force(e.phi, kappa, delta) * e.grad, 1e-14, 1e-14));
      // PSD = Gauss–Newton = the PSD projection of the exact Hessian for these convex shapes.
      const PointPotential q = penalty_energy(e, kappa, delta, HessianMode::PSD);
      EXPECT_TRUE(close(q.hessian, kappa * e.grad * e.grad.transpose(), 1e-14, 1e-14));
      EXPECT_GT(min_eigenvalue(q.hessian), -1e-12);
      EXPECT_TRUE(close(q.hessian, project_to_psd<3>(p.hessian), 1e-10, 1e-10));
      ++checked;
    }
    EXPECT_GE(checked, 150) << shape->name();
  }
}

TEST(PenaltyPotential, ZeroOutsideTheOffset) {
  SdfEval e;
  e.phi = 0.6;
  const PointPotential p = penalty_energy(e, 10.0, 0.5);
  EXPECT_EQ(p.value, 0.0);
  EXPECT_EQ(p.gradient, Eigen::Vector3d::Zero());
  EXPECT_EQ(p.hessian, Eigen::Matrix3d::Zero());
  EXPECT_EQ(penalty_normal_force(0.6, 10.0, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(penalty_normal_force(0.1, 10.0, 0.5), 4.0);
}

// ------------------------------------------------------------------ friction

TEST(FrictionMollifier, ContinuityAndLimits) {
  const double eps = 0.02;
  EXPECT_NEAR(friction_f0(eps * (1 - 1e-12), eps), friction_f0(eps, eps), 1e-12);
  EXPECT_NEAR(friction_f1(eps * (1 - 1e-12), eps), 1.0, 1e-10);
  EXPECT_DOUBLE_EQ(friction_f1(0.0, eps), 0.0);
  EXPECT_DOUBLE_EQ(friction_f0(0.0, eps), eps / 3.0);
  EXPECT_DOUBLE_EQ(friction_f1_over_y(0.0, eps), 2.0 / eps);
  EXPECT_DOUBLE_EQ(friction_f1(5.0 * eps, eps), 1.0);
  // f1 = d f0 / dy (central differences on both branches).
  for (double y : {0.1 * eps, 0.5 * eps, 0.9 * eps, 1.5 * eps, 10.0 * eps}) {
    const double d = 1e-7 * eps;
    EXPECT_NEAR((friction_f0(y + d, eps) - friction_f0(y - d, eps)) / (2 * d), friction_f1(y, eps), 1e-7);
    EXPECT_NEAR(friction_f1_over_y(y, eps), friction_f1(y, eps) / y, 1e-9 / eps);
  }
}

TEST(FrictionBasis, OrthonormalAndRightHanded) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector3d n = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const Eigen::Matrix<double, 3, 2> t = tangent_basis(n);
    EXPECT_TRUE(close(t.transpose() * t, Eigen::Matrix2d::Identity(), 0.0, 1e-14));
    EXPECT_TRUE(close(t.transpose() * n, Eigen::Vector2d::Zero(), 0.0, 1e-14));
    EXPECT_TRUE(close(t.col(0).cross(t.col(1)), n, 0.0, 1e-14));
  }
  const Eigen::Matrix<double, 3, 2> z = tangent_basis(Eigen::Vector3d::UnitZ());
  EXPECT_TRUE(close(z.col(0), Eigen::Vector3d::UnitX(), 0.0, 0.0));
  EXPECT_TRUE(close(z.col(1), Eigen::Vector3d::UnitY(), 0.0, 0.0));
}

void check_friction_fd(double ymin, double ymax, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double mu = 0.3, eps = 0.01;
  for (int k = 0; k < 60; ++k) {
    SdfEval lagged;
    lagged.grad = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const Eigen::Vector3d xref(g(rng), g(rng), g(rng));
    const FrictionLag lag = make_friction_lag(lagged, 2.5, xref);
    const double y = ymin + (ymax - ymin) * uni(rng);
    const double ang = 2 * kPi * uni(rng);
    const Eigen::Vector2d u(y * std::cos(ang), y * std::sin(ang));
    const Eigen::Vector3d x = xref + lag.basis * u + 0.1 * g(rng) * lagged.grad;
    const double h = 1e-4 * eps;
    const auto value = [&](const Eigen::VectorXd& z) { return friction_potential(z, lag, mu, eps).value; };
    const auto grad = [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
      return friction_potential(z, lag, mu, eps).gradient;
    };
    const PointPotential p = friction_potential(x, lag, mu, eps, HessianMode::EXACT);
    SCOPED_TRACE(::testing::Message() << "y/eps = " << y / eps);
    EXPECT_NEAR(p.value, mu * 2.5 * friction_f0(y, eps), 1e-14);
    EXPECT_TRUE(close(p.gradient, fd_gradient(value, x, h), 1e-6, 1e-9));
    EXPECT_TRUE(close(p.hessian, fd_jacobian(grad, x, h), 1e-5, 1e-6));
    EXPECT_NEAR(p.gradient.dot(lagged.grad), 0.0, 1e-14);       // no normal component
    EXPECT_GT(p.gradient.dot(lag.basis * u), 0.0);               // force opposes the slip
    EXPECT_LE(p.gradient.norm(), mu * 2.5 * (1.0 + 1e-14));      // Coulomb bound
    const PointPotential q = friction_potential(x, lag, mu, eps, HessianMode::PSD);
    EXPECT_GT(min_eigenvalue(q.hessian), -1e-12 * q.hessian.norm());
    // For this mollifier the exact Hessian is already PSD: the projection is an identity.
    EXPECT_TRUE(close(q.hessian, p.hessian, 1e-10, 1e-12));
  }
}

TEST(FrictionPotential, FiniteDifferencesBelowEps) { check_friction_fd(0.05 * 0.01, 0.95 * 0.01, 31); }
TEST(FrictionPotential, FiniteDifferencesAboveEps) { check_friction_fd(1.05 * 0.01, 20.0 * 0.01, 32); }

TEST(FrictionPotential, KineticLimitGradientIsMuLambda) {
  SdfEval lagged;
  lagged.grad = Eigen::Vector3d(0.0, 0.6, 0.8);
  const double mu = 0.25, lambda = 4.0, eps = 1e-3;
  const FrictionLag lag = make_friction_lag(lagged, lambda, Eigen::Vector3d(1.0, 2.0, 3.0));
  for (double y : {2.0 * eps, 100.0 * eps, 1e4 * eps}) {
    const Eigen::Vector3d x = lag.x_ref + y * lag.basis.col(0) * 0.6 + y * lag.basis.col(1) * 0.8;
    const PointPotential p = friction_potential(x, lag, mu, eps);
    EXPECT_NEAR(p.gradient.norm(), mu * lambda, 1e-12 * mu * lambda);
    EXPECT_NEAR(p.value, mu * lambda * y, 1e-12 * mu * lambda * y);
  }
  // Static limit: at zero slip no force, and the stiffness is 2 mu lambda / eps across T.
  const PointPotential z = friction_potential(lag.x_ref, lag, mu, eps);
  EXPECT_EQ(z.gradient.norm(), 0.0);
  EXPECT_TRUE(close(z.hessian, (2.0 * mu * lambda / eps) * lag.basis * lag.basis.transpose(), 1e-14, 0.0));
}

// ------------------------------------------------------------------ pair repulsion

TEST(PairRepulsion, FiniteDifferencesAndForce) {
  std::mt19937 rng(41);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> uni(0.05, 0.98);
  const double k = 12.0, range = 1.2, h = 1e-6;
  for (int s = 0; s < 100; ++s) {
    const Eigen::Vector3d xi(g(rng), g(rng), g(rng));
    const Eigen::Vector3d dir = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const double r = range * uni(rng);
    const Eigen::Vector3d xj = xi - r * dir;
    Eigen::Matrix<double, 6, 1> x6;
    x6 << xi, xj;
    const auto value = [&](const Eigen::VectorXd& z) {
      return pair_repulsion(z.head<3>(), z.tail<3>(), k, range).value;
    };
    const auto grad = [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
      return pair_repulsion(z.head<3>(), z.tail<3>(), k, range).gradient;
    };
    const PairPotential p = pair_repulsion(xi, xj, k, range, HessianMode::EXACT);
    EXPECT_NEAR(p.value, 0.5 * k * (range - r) * (range - r), 1e-13);
    EXPECT_NEAR(pair_repulsion_energy(xi, xj, k, range), p.value, 1e-14);
    EXPECT_TRUE(close(p.gradient, fd_gradient(value, x6, h), 1e-7, 1e-7));
    EXPECT_TRUE(close(p.hessian, fd_jacobian(grad, x6, h), 1e-5, 1e-5));
    // Explicit force = -gradient; repulsive along x_i - x_j; magnitude k (range - r).
    const Eigen::Vector3d f = pair_repulsion_force(xi, xj, k, range);
    EXPECT_TRUE(close(f, -p.gradient.head<3>(), 1e-14, 1e-14));
    EXPECT_TRUE(close(-f, -p.gradient.tail<3>(), 1e-14, 1e-14));
    EXPECT_NEAR(f.dot(dir), k * (range - r), 1e-12);
    // PSD mode: blocks [Hp -Hp; -Hp Hp] with Hp = k n n^T = the PSD projection of the exact
    // block H; the 6 x 6 matrix is then the PSD projection of the exact 6 x 6 Hessian (its
    // eigenvalues are 2 eig(H) and 0).
    const PairPotential q = pair_repulsion(xi, xj, k, range, HessianMode::PSD);
    const Eigen::Matrix3d hb = p.hessian.topLeftCorner<3, 3>();
    const Eigen::Matrix3d hp = project_to_psd<3>(hb);
    EXPECT_TRUE(close(p.hessian.topRightCorner<3, 3>(), -hb, 0.0, 0.0));
    EXPECT_TRUE(close(p.hessian.bottomRightCorner<3, 3>(), hb, 0.0, 0.0));
    EXPECT_TRUE(close(q.hessian.topLeftCorner<3, 3>(), hp, 1e-10, 1e-10));
    EXPECT_TRUE(close(q.hessian.topRightCorner<3, 3>(), -hp, 1e-10, 1e-10));
    EXPECT_TRUE(close(q.hessian.bottomLeftCorner<3, 3>(), -hp, 1e-10, 1e-10));
    EXPECT_TRUE(close(q.hessian.bottomRightCorner<3, 3>(), hp, 1e-10, 1e-10));
    EXPECT_TRUE(is_psd6(q.hessian, 1e-9));
    EXPECT_LT(min_eigenvalue(hb), 0.0);        // the exact Hessian is indefinite ...
    EXPECT_FALSE(is_psd6(p.hessian, 1e-9));    // ... also as a 6 x 6 matrix
  }
  const PairPotential out = pair_repulsion(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 1.3), k, range);
  EXPECT_EQ(out.value, 0.0);
  EXPECT_EQ(out.gradient, (Eigen::Matrix<double, 6, 1>::Zero()));
  EXPECT_EQ(pair_repulsion_force(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), k, range),
            Eigen::Vector3d::Zero());
}

// The point-edge repulsion E = w(s) k/2 (rc - d)^2 (contact/point_edge_repulsion.hpp): its value
// against the formula, its gradient and Hessian against central differences, rigid translation
// and rotation invariance (gradient blocks sum to zero; no torque), the PSD mode, the fade to
// zero at the edge's ends (C^1: value and gradient vanish there) and zero outside the range.
TEST(PointEdgeRepulsion, FiniteDifferencesInvarianceAndEnds) {
  std::mt19937 rng(43);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> uni(0.05, 0.95);
  const double k = 7.0, range = 1.1, h = 1e-6;
  int indefinite = 0;
  for (int t = 0; t < 100; ++t) {
    const Eigen::Vector3d a(g(rng), g(rng), g(rng));
    const Eigen::Vector3d e = (1.0 + 2.0 * uni(rng)) * Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const Eigen::Vector3d b = a + e;
    Eigen::Vector3d n = e.unitOrthogonal();
    n = Eigen::AngleAxisd(6.28 * uni(rng), e.normalized()) * n;
    const double s = uni(rng), d = range * uni(rng);
    const Eigen::Vector3d p = a + s * e + d * n;
    Eigen::Matrix<double, 9, 1> x9;
    x9 << p, a, b;
    const auto value = [&](const Eigen::VectorXd& z) {
      return point_edge_repulsion(z.segment<3>(0), z.segment<3>(3), z.segment<3>(6), k, range).value;
    };
    const auto grad = [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
      return point_edge_repulsion(z.segment<3>(0), z.segment<3>(3), z.segment<3>(6), k, range).gradient;
    };
    const PointEdgePotential pe = point_edge_repulsion(p, a, b, k, range);
    const double w = 16 * s * s * (1 - s) * (1 - s);
    EXPECT_NEAR(pe.value, w * 0.5 * k * (range - d) * (range - d), 1e-12);
    EXPECT_NEAR(point_edge_repulsion_energy(p, a, b, k, range), pe.value, 1e-14);
    EXPECT_TRUE(close(pe.gradient, fd_gradient(value, x9, h), 1e-7, 1e-7));
    EXPECT_TRUE(close(pe.hessian, fd_jacobian(grad, x9, h), 1e-5, 1e-5));
    EXPECT_TRUE(close(pe.hessian, pe.hessian.transpose().eval(), 1e-12, 1e-12));
    const Eigen::Vector3d fsum = pe.gradient.segment<3>(0) + pe.gradient.segment<3>(3) + pe.gradient.segment<3>(6);
    EXPECT_LT(fsum.norm(), 1e-12 * (1 + pe.gradient.norm()));
    const Eigen::Vector3d torque = p.cross(pe.gradient.segment<3>(0)) + a.cross(pe.gradient.segment<3>(3)) +
                                   b.cross(pe.gradient.segment<3>(6));
    EXPECT_LT(torque.norm(), 1e-11 * (1 + pe.gradient.norm()));
    // the force on the point pushes it away from the line
    EXPECT_GT(-pe.gradient.segment<3>(0).dot(n), 0.0);
    const PointEdgePotential ps = point_edge_repulsion(p, a, b, k, range, HessianMode::PSD);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> ex(pe.hessian), pp(ps.hessian);
    EXPECT_GT(pp.eigenvalues().minCoeff(), -1e-9 * (1 + pe.hessian.norm()));
    if (ex.eigenvalues().minCoeff() < -1e-9) ++indefinite;
    EXPECT_TRUE(close(ps.gradient, pe.gradient, 0.0, 0.0));
    const PointEdgePotential pg = point_edge_repulsion(p, a, b, k, range, HessianMode::EXACT, false);
    EXPECT_EQ(pg.hessian, (Eigen::Matrix<double, 9, 9>::Zero()));
    EXPECT_TRUE(close(pg.gradient, pe.gradient, 0.0, 0.0));
    // ends: value and gradient fade to zero (continuous with 0 beyond the span): at a distance
    // eps (in s) from an end, w ~ 16 eps^2 and w' ~ 32 eps, so E <= 8 eps^2 k rc^2 and
    // |grad E| <= |w'| |grad s| k rc^2 / 2 + w k rc |grad d|, with |grad s| ~ sqrt 2 / |e| near an
    // end (from p and from the end's node) and |e| >= 1 here: <= 23 eps k rc^2
    for (double se : {1e-4, 1 - 1e-4}) {
      const PointEdgePotential q = point_edge_repulsion(a + se * e + d * n, a, b, k, range);
      EXPECT_LT(q.value, 8.1e-8 * k * range * range);
      EXPECT_LT(q.gradient.norm(), 23e-4 * k * range * range);
    }
    EXPECT_EQ(point_edge_repulsion(a - 0.1 * e + d * n, a, b, k, range).value, 0.0);
    EXPECT_EQ(point_edge_repulsion(a + 1.1 * e + d * n, a, b, k, range).value, 0.0);
    EXPECT_EQ(point_edge_repulsion(a + s * e + 1.01 * range * n, a, b, k, range).value, 0.0);
  }
  EXPECT_GT(indefinite, 0);  // the exact Hessian is indefinite somewhere: the PSD mode is not a copy
}

TEST(PairRepulsion, AccumulatedForcesMatchPairFunction) {
  std::mt19937 rng(43);
  std::uniform_real_distribution<double> uni(0.0, 3.0);
  const int n = 200;
  Eigen::Matrix3Xd X(3, n);
  for (int j = 0; j < n; ++j) X.col(j) = Eigen::Vector3d(uni(rng), uni(rng), uni(rng));
  std::vector<IndexPair> pairs;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) pairs.push_back({i, j});  // includes pairs beyond the range
  const double k = 3.0, range = 0.5;
  Eigen::Matrix3Xd F = Eigen::Matrix3Xd::Zero(3, n), G = F;
  const double e = add_pair_repulsion_forces(X, pairs, k, range, F);
  double e2 = 0.0;
  for (const IndexPair& p : pairs) {
    const Eigen::Vector3d f = pair_repulsion_force(X.col(p.i), X.col(p.j), k, range);
    G.col(p.i) += f;
    G.col(p.j) -= f;
    e2 += pair_repulsion_energy(X.col(p.i), X.col(p.j), k, range);
  }
  EXPECT_GT(e, 0.0);
  EXPECT_NEAR(e, e2, 1e-12 * e);
  EXPECT_TRUE(close(F, G, 1e-12, 1e-12));
  EXPECT_TRUE(close(F.rowwise().sum(), Eigen::Vector3d::Zero(), 0.0, 1e-12));  // Newton's 3rd law
}

}  // namespace
}  // namespace tearlab::contact
