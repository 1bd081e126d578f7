// Tools: prescribed motion, world-frame evaluation, the factory and the blade's lean.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "contact/tool.hpp"
#include "finite_difference.hpp"

namespace tearlab::contact {
namespace {

using test::close;
constexpr double kPi = 3.14159265358979323846;

TEST(Tool, MotionClampsAtTravel) {
  ToolSpec s;
  s.shape = "cylinder";
  s.diameter = 10.0;
  s.start = {-5.0, 1.0, 0.0};
  s.direction = {2.0, 0.0, 0.0};  // normalised by the factory
  s.speed = 0.5;
  s.travel = 3.0;
  const Tool t = make_tool(s);
  EXPECT_TRUE(close(t.direction(), Eigen::Vector3d::UnitX(), 0.0, 0.0));
  EXPECT_DOUBLE_EQ(t.travelled(-1.0), 0.0);
  EXPECT_DOUBLE_EQ(t.travelled(4.0), 2.0);
  EXPECT_DOUBLE_EQ(t.travelled(100.0), 3.0);
  EXPECT_TRUE(close(t.position(4.0), Eigen::Vector3d(-3.0, 1.0, 0.0), 0.0, 1e-15));
  EXPECT_TRUE(close(t.position(100.0), Eigen::Vector3d(-2.0, 1.0, 0.0), 0.0, 1e-15));
  EXPECT_TRUE(close(t.velocity(1.0), Eigen::Vector3d(0.5, 0.0, 0.0), 0.0, 0.0));
  EXPECT_TRUE(close(t.velocity(6.0), Eigen::Vector3d::Zero(), 0.0, 0.0));  // arrived
  EXPECT_TRUE(close(t.velocity(-1.0), Eigen::Vector3d::Zero(), 0.0, 0.0));
  // World SDF follows the tool: surface point at p(t) + R x_hat.
  EXPECT_NEAR(t.eval({2.0, 1.0, 7.0}, 4.0).phi, 0.0, 1e-14);
  EXPECT_NEAR(t.eval({2.0, 1.0, 7.0}, 0.0).phi, 2.0, 1e-14);
  EXPECT_FALSE(t.is_static());
}

TEST(Tool, SubstrateIsStaticHalfSpace) {
  const Tool s = make_substrate(-0.75);
  EXPECT_TRUE(s.is_static());
  EXPECT_DOUBLE_EQ(s.eval({3.0, -2.0, 0.25}, 10.0).phi, 1.0);
  EXPECT_TRUE(close(s.velocity(5.0), Eigen::Vector3d::Zero(), 0.0, 0.0));
  EXPECT_TRUE(close(s.position(5.0), Eigen::Vector3d::Zero(), 0.0, 0.0));
}

TEST(Tool, BladeLeansIntoItsMotion) {
  ToolSpec s;
  s.shape = "blade";
  s.blade_width = 15.0;
  s.blade_thickness = 1.0;
  s.height = 20.0;
  s.tilt_rad = kPi / 4.0;
  s.start = {0.0, 0.0, -0.5};
  for (const Eigen::Vector3d& d : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0),
                                  Eigen::Vector3d(-1, 1, 0).normalized()}) {
    s.direction = d;
    s.speed = 1.0;
    const Tool t = make_tool(s);
    // Top-face centre: p0 + H (sin a d + cos a z): ahead of the bottom edge along d.
    const Eigen::Vector3d top =
        s.start + 20.0 * (std::sin(s.tilt_rad) * d + std::cos(s.tilt_rad) * Eigen::Vector3d::UnitZ());
    EXPECT_NEAR(t.eval(top, 0.0).phi, 0.0, 1e-12);
    EXPECT_GT((top - s.start).dot(d), 14.0);
    // Front face normal points forward and down: ahead of the face centre at mid-height.
    const Eigen::Vector3d front_n =
        std::cos(s.tilt_rad) * d - std::sin(s.tilt_rad) * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d mid = 0.5 * (top + s.start) + 0.5 * front_n;  // on the front face
    const SdfEval e = t.eval(mid + 0.25 * front_n, 0.0);
    EXPECT_NEAR(e.phi, 0.25, 1e-12);
    EXPECT_TRUE(close(e.grad, front_n, 0.0, 1e-12));
    EXPECT_LT(e.grad.z(), 0.0);
    EXPECT_GT(e.grad.dot(d), 0.0);
  }
}

TEST(Tool, WorldDerivativesThroughRotationAndTranslation) {
  ToolSpec s;
  s.shape = "blade";
  s.blade_width = 3.0;
  s.blade_thickness = 1.0;
  s.height = 6.0;
  s.tilt_rad = 0.6;
  s.start = {1.0, -2.0, 0.5};
  s.direction = {1.0, 2.0, 0.0};
  s.speed = 0.3;
  const Tool t = make_tool(s);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(-5.0, 5.0);
  const double time = 2.0, h = 1e-5;
  int checked = 0;
  for (int k = 0; k < 400; ++k) {
    const Eigen::Vector3d x = t.position(time) + Eigen::Vector3d(uni(rng), uni(rng), uni(rng));
    const SdfEval e = t.eval(x, time);
    bool same = true;
    for (int a = 0; a < 3; ++a)
      for (double sg : {-1.0, 1.0}) {
        Eigen::Vector3d y = x;
        y(a) += sg * h;
        same = same && t.eval(y, time).feature == e.feature;
      }
    if (!same || std::abs(e.phi) < 0.05) continue;
    const auto phi = [&](const Eigen::VectorXd& y) { return t.eval(y, time).phi; };
    const auto grad = [&](const Eigen::VectorXd& y) -> Eigen::VectorXd { return t.eval(y, time).grad; };
    EXPECT_TRUE(close(e.grad, test::fd_gradient(phi, x, h), 1e-7, 1e-8));
    EXPECT_TRUE(close(e.hess, test::fd_jacobian(grad, x, h), 1e-5, 1e-6));
    ++checked;
  }
  EXPECT_GT(checked, 300);
}

TEST(Tool, FactoryShapesAndErrors) {
  ToolSpec s;
  s.shape = "cone";
  s.half_angle_rad = kPi / 4.0;
  s.start = {0.0, 0.0, 3.0};
  s.direction = {0.0, 0.0, -1.0};
  s.speed = 1.0;
  const Tool cone = make_tool(s);
  EXPECT_EQ(cone.shape().name(), "cone");
  // After t = 3 the apex is at the sheet plane; the hole radius at z = 0 grows as z tan(beta).
  EXPECT_NEAR(cone.eval({0.0, 0.0, 0.0}, 3.0).phi, 0.0, 1e-15);
  EXPECT_NEAR(cone.eval({1.0, 0.0, 0.0}, 4.0).phi, 0.0, 1e-14);  // rho = 1 at depth 1
  s.height = 0.0;  // <= 0: infinite
  EXPECT_NO_THROW(make_tool(s));
  s.shape = "sphere";
  EXPECT_THROW(make_tool(s), std::invalid_argument);
  s.shape = "blade";
  s.blade_width = 1.0;
  s.blade_thickness = 1.0;
  s.direction = {0.0, 0.0, -1.0};  // no horizontal part: the lean is undefined
  EXPECT_THROW(make_tool(s), std::invalid_argument);
  s.shape = "cylinder";
  s.diameter = -1.0;
  EXPECT_THROW(make_tool(s), std::invalid_argument);
}

}  // namespace
}  // namespace tearlab::contact
