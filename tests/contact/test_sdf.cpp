// SDF shapes: closed-form distances and finite-difference checks of gradients and Hessians in
// every smooth piece (feature) of every shape.
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "contact/sdf.hpp"
#include "finite_difference.hpp"

namespace tearlab::contact {
namespace {

using test::close;
using test::fd_gradient;
using test::fd_jacobian;
constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// FD checks of one shape at random points of the box [lo, hi]; returns how many points were
/// checked per feature. A point is used only if all stencil points x +- h e_k lie in the same
/// feature (so the stencil does not straddle a kink), and it is away from the axis
/// (rho > axis_margin: the axisymmetric shapes are singular there) and from tiny |phi| in
/// vertex/edge pieces (Hessian ~ 1/phi, checked with a relative tolerance anyway).
std::map<int, int> fd_check_shape(const SdfShape& shape, const Eigen::Vector3d& lo,
                                  const Eigen::Vector3d& hi, int samples, double axis_margin,
                                  unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double h = 1e-5;
  std::map<int, int> checked;
  const auto phi = [&](const Eigen::VectorXd& x) { return shape.eval(x).phi; };
  const auto grad = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return shape.eval(x).grad; };
  for (int s = 0; s < samples; ++s) {
    Eigen::Vector3d x;
    for (int a = 0; a < 3; ++a) x(a) = lo(a) + (hi(a) - lo(a)) * uni(rng);
    if (std::hypot(x.x(), x.y()) < axis_margin) continue;
    const SdfEval e = shape.eval(x);
    bool same = true;
    for (int k = 0; k < 3 && same; ++k)
      for (double sgn : {-2.0, -1.0, 1.0, 2.0}) {
        Eigen::Vector3d y = x;
        y(k) += sgn * h;
        if (shape.eval(y).feature != e.feature) same = false;
      }
    if (!same || std::abs(e.phi) < 0.05) continue;
    SCOPED_TRACE(::testing::Message() << shape.name() << " feature " << e.feature << " at "
                                      << x.transpose() << " phi " << e.phi);
    EXPECT_NEAR(e.grad.norm(), 1.0, 1e-12);
    EXPECT_TRUE(close(e.grad, fd_gradient(phi, x, h), 1e-7, 1e-8));
    EXPECT_TRUE(close(e.hess, fd_jacobian(grad, x, h), 1e-5, 1e-6));
    EXPECT_TRUE(close(e.hess, e.hess.transpose(), 0.0, 1e-14));
    // Projection property of an exact SDF: x - phi grad is on the surface.
    EXPECT_NEAR(shape.eval(x - e.phi * e.grad).phi, 0.0, 1e-9 * (1.0 + std::abs(e.phi)));
    ++checked[e.feature];
  }
  return checked;
}

void expect_features(const std::map<int, int>& checked, const std::vector<int>& features,
                     int min_count) {
  for (int f : features) {
    const auto it = checked.find(f);
    EXPECT_TRUE(it != checked.end() && it->second >= min_count)
        << "feature " << f << " checked " << (it == checked.end() ? 0 : it->second) << " times";
  }
}

// ------------------------------------------------------------------ closed forms

TEST(SdfCylinder, InfiniteClosedForm) {
  const CylinderSdf c(10.0);
  EXPECT_DOUBLE_EQ(c.eval({8.0, 0.0, 3.0}).phi, 3.0);
  EXPECT_DOUBLE_EQ(c.eval({3.0, 4.0, 100.0}).phi, 0.0);
  EXPECT_DOUBLE_EQ(c.eval({1.0, 0.0, 0.0}).phi, -4.0);
  EXPECT_NEAR(c.eval({0.0, 0.0, 0.0}).phi, -5.0, 1e-15);
  const SdfEval e = c.eval({0.0, -7.0, 1.0});
  EXPECT_DOUBLE_EQ(e.phi, 2.0);
  EXPECT_TRUE(close(e.grad, Eigen::Vector3d(0.0, -1.0, 0.0), 0.0, 1e-15));
  // hess = az az^T / rho with az = x_hat here.
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  h(0, 0) = 1.0 / 7.0;
  EXPECT_TRUE(close(e.hess, h, 0.0, 1e-15));
}

TEST(SdfCylinder, FiniteClosedForm) {
  const CylinderSdf c(10.0, 6.0);  // R = 5, z in [-3, 3]
  EXPECT_DOUBLE_EQ(c.eval({0.0, 0.0, 5.0}).phi, 2.0);    // above the top cap
  EXPECT_DOUBLE_EQ(c.eval({1.0, 2.0, -4.0}).phi, 1.0);   // below the bottom cap
  EXPECT_EQ(c.eval({0.0, 0.0, 5.0}).feature, 1);
  EXPECT_EQ(c.eval({0.0, 0.0, -5.0}).feature, 3);
  const SdfEval rim = c.eval({8.0, 0.0, 7.0});           // beyond the top rim: (3, 4)
  EXPECT_DOUBLE_EQ(rim.phi, 5.0);
  EXPECT_EQ(rim.feature, 5);
  EXPECT_TRUE(close(rim.grad, Eigen::Vector3d(0.6, 0.0, 0.8), 0.0, 1e-15));
  EXPECT_DOUBLE_EQ(c.eval({0.0, 8.0, -7.0}).phi, 5.0);  // bottom rim
  EXPECT_EQ(c.eval({0.0, 8.0, -7.0}).feature, 4);
  EXPECT_DOUBLE_EQ(c.eval({0.0, 0.0, 2.5}).phi, -0.5);   // inside, nearest the top cap
  EXPECT_DOUBLE_EQ(c.eval({4.5, 0.0, 0.0}).phi, -0.5);   // inside, nearest the side
  EXPECT_DOUBLE_EQ(c.eval({7.0, 0.0, 1.0}).phi, 2.0);    // beside the lateral surface
}

TEST(SdfBlade, Tilted45ClosedForm) {
  // t = 2, b = 4, H = 10, alpha = 45 deg. Blade coordinates: u = (x - z)/sqrt2 (front normal),
  // v = y, w = (x + z)/sqrt2 (long axis); body |u| <= 1, |v| <= 2, 0 <= w <= 10.
  const BladeSdf b(4.0, 2.0, 10.0, kPi / 4.0);
  const double r2 = std::sqrt(2.0), c = 1.0 / r2;
  // Front face: a point at height z = 2 straight ahead of the face in +x. At 45 deg the
  // horizontal gap is sqrt2 times the normal distance.
  {
    const double s = 0.5, z = 2.0;
    const SdfEval e = b.eval({z + r2 * (1.0 + s), 0.0, z});
    EXPECT_NEAR(e.phi, s, 1e-14);
    EXPECT_EQ(e.feature, 2);
    EXPECT_TRUE(close(e.grad, Eigen::Vector3d(c, 0.0, -c), 0.0, 1e-15));  // forward and down
    EXPECT_TRUE(close(e.hess, Eigen::Matrix3d::Zero(), 0.0, 0.0));
  }
  // Back face.
  EXPECT_NEAR(b.eval({2.0 - r2 * 1.3, 0.0, 2.0}).phi, 0.3, 1e-14);
  EXPECT_EQ(b.eval({2.0 - r2 * 1.3, 0.0, 2.0}).feature, 1);
  // Side faces (y = +-b/2), at the box centre height w = 5: centre = 5 e_h = (5c, 0, 5c).
  EXPECT_NEAR(b.eval({5.0 * c, 2.7, 5.0 * c}).phi, 0.7, 1e-14);
  EXPECT_NEAR(b.eval({5.0 * c, -3.0, 5.0 * c}).phi, 1.0, 1e-14);
  // Bottom face: below the bottom centre along -e_h.
  EXPECT_NEAR(b.eval({-0.4 * c, 0.0, -0.4 * c}).phi, 0.4, 1e-14);
  EXPECT_EQ(b.eval({-0.4 * c, 0.0, -0.4 * c}).feature, 9);
  // Top face: beyond the top centre along e_h; the top centre is AHEAD of the bottom (x > 0).
  EXPECT_NEAR(b.eval({10.6 * c, 0.0, 10.6 * c}).phi, 0.6, 1e-14);
  EXPECT_NEAR(b.eval({10.0 * c, 0.0, 10.0 * c}).phi, 0.0, 1e-14);
  // Leading lower edge (u = 1, w = 0) is at (c, y, -c). Straight below it at depth s the
  // distance is s (the edge is the nearest feature: u = 1 + c s, w = -c s).
  {
    const SdfEval e = b.eval({c, 0.5, -c - 0.8});
    EXPECT_NEAR(e.phi, 0.8, 1e-14);
    EXPECT_EQ(e.feature, 2 + 9);
    EXPECT_TRUE(close(e.grad, Eigen::Vector3d(0.0, 0.0, -1.0), 0.0, 1e-14));
  }
  // Edge with offsets (a, b) = (0.3, 0.4) along e_n and -e_h: distance 0.5.
  {
    const Eigen::Vector3d en(c, 0.0, -c), eh(c, 0.0, c);
    EXPECT_NEAR(b.eval(1.3 * en - 0.4 * eh).phi, 0.5, 1e-14);
    // Corner (u = 1 + 0.2, v = 2 + 0.3, w = 10 + 0.6): sqrt(0.04 + 0.09 + 0.36) = 0.7.
    const SdfEval k = b.eval(1.2 * en + Eigen::Vector3d(0.0, 2.3, 0.0) + 10.6 * eh);
    EXPECT_NEAR(k.phi, 0.7, 1e-14);
    EXPECT_EQ(k.feature, 2 + 2 * 3 + 2 * 9);
    // Inside at the box centre: nearest faces are front/back at t/2.
    EXPECT_NEAR(b.eval(5.0 * eh).phi, -1.0, 1e-14);
  }
}

TEST(SdfBlade, ZeroTiltIsAxisAlignedBox) {
  const BladeSdf b(4.0, 2.0, 10.0, 0.0);
  EXPECT_DOUBLE_EQ(b.eval({3.0, 0.0, 5.0}).phi, 2.0);
  EXPECT_DOUBLE_EQ(b.eval({0.0, 0.0, -1.5}).phi, 1.5);
  EXPECT_DOUBLE_EQ(b.eval({0.0, 0.0, 12.0}).phi, 2.0);
  const BladeSdf tall(4.0, 2.0, kInf, 0.0);
  EXPECT_DOUBLE_EQ(tall.eval({0.0, 0.0, 1e6}).phi, -1.0);
}

TEST(SdfCone, ClosedForm) {
  const double beta = kPi / 6.0;  // 30 deg
  const ConeSdf c(beta);
  const double cb = std::cos(beta), sb = std::sin(beta);
  EXPECT_DOUBLE_EQ(c.eval({0.0, 0.0, -2.0}).phi, 2.0);          // on the axis below the apex
  EXPECT_EQ(c.eval({0.0, 0.0, -2.0}).feature, 3);
  EXPECT_NEAR(c.eval({0.0, 0.0, 4.0}).phi, -4.0 * sb, 1e-15);   // inside, on the axis
  const double z = 3.0;
  EXPECT_NEAR(c.eval({z * std::tan(beta), 0.0, z}).phi, 0.0, 1e-15);  // on the surface line
  EXPECT_NEAR(c.eval({0.0, -z * std::tan(beta), z}).phi, 0.0, 1e-15);
  EXPECT_NEAR(c.eval({5.0, 0.0, 2.0}).phi, 5.0 * cb - 2.0 * sb, 1e-14);  // off axis, lateral
  EXPECT_NEAR(c.eval({0.0, 5.0, 2.0}).phi, 5.0 * cb - 2.0 * sb, 1e-14);
  EXPECT_NEAR(c.eval({1.0, 0.0, -3.0}).phi, std::sqrt(10.0), 1e-14);     // apex region
  // Normal of the lateral surface: (cos b rho_hat, -sin b).
  EXPECT_TRUE(close(c.eval({4.0, 0.0, 1.0}).grad, Eigen::Vector3d(cb, 0.0, -sb), 0.0, 1e-15));
  EXPECT_NEAR(c.radius_at(2.0), 2.0 * std::tan(beta), 1e-15);

  const ConeSdf f(beta, 4.0);  // capped at z = 4, top radius 4 tan 30
  const double rt = 4.0 * std::tan(beta);
  EXPECT_NEAR(f.eval({0.0, 0.0, 5.0}).phi, 1.0, 1e-14);
  EXPECT_EQ(f.eval({0.0, 0.0, 5.0}).feature, 1);
  EXPECT_NEAR(f.eval({3.0, 0.0, 5.0}).phi, std::hypot(3.0 - rt, 1.0), 1e-14);  // rim
  EXPECT_EQ(f.eval({3.0, 0.0, 5.0}).feature, 4);
  EXPECT_NEAR(f.eval({0.0, 0.0, 3.9}).phi, -0.1, 1e-14);  // inside near the cap
  EXPECT_NEAR(f.eval({5.0, 0.0, 2.0}).phi, 5.0 * cb - 2.0 * sb, 1e-14);
  EXPECT_NEAR(f.eval({0.0, 0.0, -2.0}).phi, 2.0, 1e-14);
}

// The cone with a rounded tip (tool.tip_radius): RoundedSdf of the sharp cone shifted up by
// r / sin beta. Far from the tip it is the sharp cone; the tip is a sphere of radius r centred on
// the axis at r / sin beta; its lowest point is r (1/sin beta - 1) above the sharp apex.
TEST(SdfRounded, ConeWithARoundedTipKeepsTheLateralSurface) {
  const double beta = kPi / 4.0, r = 2.0;
  const auto sharp = std::make_shared<ConeSdf>(beta);
  const RoundedSdf c(sharp, r, Eigen::Vector3d(0.0, 0.0, r / std::sin(beta)));
  EXPECT_EQ(c.name(), "cone");
  const double zc = r / std::sin(beta);
  // the lowest point of the cap, on the axis
  EXPECT_NEAR(c.eval({0.0, 0.0, zc - r}).phi, 0.0, 1e-14);
  EXPECT_NEAR(c.eval({0.0, 0.0, -1.0}).phi, zc - r + 1.0, 1e-14);
  EXPECT_EQ(c.eval({0.0, 0.0, -1.0}).feature, 3);  // the cap is the inner cone's apex piece
  // inside on the axis at the cap's centre: r from the cap
  EXPECT_NEAR(c.eval({0.0, 0.0, zc}).phi, -r, 1e-14);
  // on the lateral surface above the tangency height r (1/sin b - sin b), and off it, the sharp cone's value
  for (double z : {3.0, 5.0, 10.0}) {
    EXPECT_NEAR(c.eval({z * std::tan(beta), 0.0, z}).phi, 0.0, 1e-13) << z;
    const Eigen::Vector3d x(z * std::tan(beta) + 1.5, 0.7, z);
    EXPECT_NEAR(c.eval(x).phi, sharp->eval(x).phi, 1e-13) << z;
    EXPECT_TRUE(close(c.eval(x).grad, sharp->eval(x).grad, 0.0, 1e-14));
  }
  // r = 0 is the inner shape itself
  const RoundedSdf same(sharp, 0.0);
  EXPECT_DOUBLE_EQ(same.eval({1.0, 2.0, 3.0}).phi, sharp->eval({1.0, 2.0, 3.0}).phi);
  EXPECT_THROW(RoundedSdf(nullptr, 1.0), std::invalid_argument);
  EXPECT_THROW(RoundedSdf(sharp, -1.0), std::invalid_argument);
  EXPECT_THROW(RoundedSdf(sharp, kInf), std::invalid_argument);
}

TEST(SdfHalfSpace, Substrate) {
  const HalfSpaceSdf s(Eigen::Vector3d(0.0, 0.0, 2.0), -1.5);  // z <= -1.5
  EXPECT_DOUBLE_EQ(s.eval({3.0, 4.0, 0.5}).phi, 2.0);
  EXPECT_DOUBLE_EQ(s.eval({3.0, 4.0, -2.0}).phi, -0.5);
  EXPECT_TRUE(close(s.eval({0, 0, 0}).grad, Eigen::Vector3d::UnitZ(), 0.0, 0.0));
  EXPECT_THROW(HalfSpaceSdf(Eigen::Vector3d::Zero(), 0.0), std::invalid_argument);
}

TEST(Sdf, InvalidParametersThrow) {
  EXPECT_THROW(CylinderSdf(0.0), std::invalid_argument);
  EXPECT_THROW(CylinderSdf(1.0, -1.0), std::invalid_argument);
  EXPECT_THROW(BladeSdf(1.0, 0.0, 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(BladeSdf(1.0, 1.0, 1.0, 2.0), std::invalid_argument);
  EXPECT_THROW(ConeSdf(0.0), std::invalid_argument);
  EXPECT_THROW(ConeSdf(1.6), std::invalid_argument);
}

// ------------------------------------------------------------------ finite differences

TEST(SdfDerivatives, CylinderInfinite) {
  const CylinderSdf c(4.0);
  const auto n = fd_check_shape(c, {-6, -6, -3}, {6, 6, 3}, 400, 0.2, 1);
  expect_features(n, {0}, 300);
}

TEST(SdfDerivatives, CylinderFinite) {
  const CylinderSdf c(4.0, 3.0);
  const auto n = fd_check_shape(c, {-5, -5, -4}, {5, 5, 4}, 3000, 0.2, 2);
  expect_features(n, {0, 1, 3, 4, 5}, 50);
}

TEST(SdfDerivatives, BladeTilted) {
  const BladeSdf b(3.0, 1.0, 6.0, kPi / 4.0);
  const auto n = fd_check_shape(b, {-4, -4, -4}, {8, 4, 7}, 8000, 0.0, 3);
  // All 6 faces, the 12 edges and the 8 corners.
  std::vector<int> all;
  for (int c0 = 0; c0 < 3; ++c0)
    for (int c1 = 0; c1 < 3; ++c1)
      for (int c2 = 0; c2 < 3; ++c2)
        if (c0 + c1 + c2 > 0) all.push_back(c0 + 3 * c1 + 9 * c2);
  expect_features(n, all, 10);
}

TEST(SdfDerivatives, BladeOtherTilt) {
  const BladeSdf b(2.0, 0.5, 4.0, -0.3);
  const auto n = fd_check_shape(b, {-3, -3, -3}, {3, 3, 6}, 3000, 0.0, 4);
  expect_features(n, {1, 2, 3, 6, 9, 18, 11, 20}, 5);
}

TEST(SdfDerivatives, ConeInfinite) {
  const ConeSdf c(kPi / 5.0);
  const auto n = fd_check_shape(c, {-5, -5, -4}, {5, 5, 6}, 1000, 0.2, 5);
  expect_features(n, {0, 3}, 100);
}

TEST(SdfDerivatives, ConeFinite) {
  const ConeSdf c(kPi / 4.0, 3.0);
  const auto n = fd_check_shape(c, {-6, -6, -3}, {6, 6, 6}, 3000, 0.2, 6);
  expect_features(n, {0, 1, 3, 4}, 50);
}

TEST(SdfDerivatives, ConeWithARoundedTip) {
  const double beta = kPi / 5.0, r = 1.5;
  const RoundedSdf c(std::make_shared<ConeSdf>(beta), r, Eigen::Vector3d(0.0, 0.0, r / std::sin(beta)));
  const auto n = fd_check_shape(c, {-6, -6, -3}, {6, 6, 8}, 2000, 0.2, 8);
  expect_features(n, {0, 3}, 100);
}

TEST(SdfDerivatives, HalfSpace) {
  const HalfSpaceSdf s(Eigen::Vector3d(0.3, -0.2, 1.0), 0.7);
  const auto n = fd_check_shape(s, {-3, -3, -3}, {3, 3, 3}, 100, 0.0, 7);
  expect_features(n, {0}, 90);
}

TEST(SdfDerivatives, ConeApexOnAxisHasFiniteHessian) {
  // Below the apex on the axis the SDF is |x|: its Hessian (I - z z^T)/|x| is finite on the
  // axis and must be returned exactly there.
  const ConeSdf c(kPi / 6.0, 5.0);
  const SdfEval e = c.eval({0.0, 0.0, -2.0});
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  h(0, 0) = h(1, 1) = 0.5;
  EXPECT_TRUE(close(e.hess, h, 0.0, 1e-15));
  const ConeSdf ci(kPi / 6.0);
  EXPECT_TRUE(close(ci.eval({0.0, 0.0, -2.0}).hess, h, 0.0, 1e-15));
}

}  // namespace
}  // namespace tearlab::contact
