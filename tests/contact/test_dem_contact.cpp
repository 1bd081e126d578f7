// Explicit contact: spring–dashpot normal force, Cundall–Strack friction (stick, slip,
// dissipation), a point pushed by a moving cylinder, and the tool reaction / work bookkeeping.
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "contact/dem_contact.hpp"
#include "contact/tool.hpp"
#include "finite_difference.hpp"

namespace tearlab::contact {
namespace {

using test::close;

// The contact law of the many-point tests: k_n 50, gamma_n 1, k_t 40, mu 0.25.
DemContactParams many_point_params() {
  DemContactParams p;
  p.kn = 50.0;
  p.gamma_n = 1.0;
  p.kt = 40.0;
  p.mu = 0.25;
  return p;
}

TEST(DemContact, NormalSpringAndDashpot) {
  SdfEval e;
  e.phi = 0.3;
  e.grad = Eigen::Vector3d(0.0, 0.6, 0.8);
  DemContactParams p;
  p.kn = 200.0;
  p.gamma_n = 4.0;
  p.kt = 100.0;
  p.mu = 0.5;
  Eigen::Vector3d xi = Eigen::Vector3d::Zero();
  // Approaching at v_n = -0.5: f_n = k_n delta + gamma_n 0.5 = 200 * 0.2 + 2 = 42.
  const DemContactResult r = dem_contact_force(e, 0.5, -0.5 * e.grad, 1e-3, p, xi);
  EXPECT_TRUE(r.in_contact);
  EXPECT_NEAR(r.overlap, 0.2, 1e-15);
  EXPECT_NEAR(r.normal_force, 42.0, 1e-12);
  EXPECT_TRUE(close(r.force, 42.0 * e.grad, 0.0, 1e-12));
  EXPECT_FALSE(r.sliding);
  EXPECT_NEAR(r.damping_dissipation, 4.0 * 0.25 * 1e-3, 1e-15);
  // Separating fast: the dashpot would pull, the clamp gives f_n = 0.
  const DemContactResult s = dem_contact_force(e, 0.5, 100.0 * e.grad, 1e-3, p, xi);
  EXPECT_EQ(s.normal_force, 0.0);
  EXPECT_GE(s.damping_dissipation, 0.0);
  // Out of contact: zero force, history released and its energy booked.
  xi = Eigen::Vector3d(0.01, 0.0, 0.0);
  e.phi = 0.6;
  const DemContactResult o = dem_contact_force(e, 0.5, Eigen::Vector3d::Zero(), 1e-3, p, xi);
  EXPECT_FALSE(o.in_contact);
  EXPECT_TRUE(close(o.force, Eigen::Vector3d::Zero(), 0.0, 0.0));
  EXPECT_TRUE(close(xi, Eigen::Vector3d::Zero(), 0.0, 0.0));
  EXPECT_NEAR(o.dissipation, 0.5 * 100.0 * 1e-4, 1e-15);
}

TEST(DemContact, HistoryIsRotatedIntoTheTangentPlane) {
  DemContactParams p;
  p.kn = 1000.0;
  p.kt = 100.0;
  p.mu = 10.0;  // never slides here
  SdfEval e;
  e.phi = 0.4;
  const double th = 0.3;
  e.grad = Eigen::Vector3d(std::sin(th), 0.0, std::cos(th));
  Eigen::Vector3d xi(0.02, 0.01, 0.0);  // tangent to the old normal z_hat
  const double len = xi.norm();
  const DemContactResult r = dem_contact_force(e, 0.5, Eigen::Vector3d::Zero(), 1e-3, p, xi);
  EXPECT_NEAR(xi.dot(e.grad), 0.0, 1e-15);
  EXPECT_NEAR(xi.norm(), len, 1e-15);
  EXPECT_TRUE(close(r.force, p.kn * 0.1 * e.grad - p.kt * xi, 0.0, 1e-12));
}

// A point of mass m resting on the substrate under a normal load N, dragged along x at a
// prescribed speed: it sticks until k_t xi = mu N, then slides with |f_t| = mu N, and the
// friction loss equals mu N times the slip distance.
TEST(DemFriction, PrescribedDragSticksThenSlidesAtMuN) {
  const Tool substrate = make_substrate(0.0);
  DemContactParams p;
  p.kn = 1000.0;
  p.gamma_n = 30.0;
  p.kt = 800.0;
  p.mu = 0.3;
  const double r = 0.5, m = 1.0, load = 10.0, dt = 1e-3, speed = 0.05;
  Eigen::Vector3d x(0.0, 0.0, r), v = Eigen::Vector3d::Zero(), xi = Eigen::Vector3d::Zero();
  // 1. Settle under the load (x, y fixed).
  for (int s = 0; s < 3000; ++s) {
    const DemContactResult c = dem_contact_force(substrate.eval(x, 0.0), r, v, dt, p, xi);
    v.z() += dt * (c.force.z() - load) / m;
    x.z() += dt * v.z();
  }
  ASSERT_NEAR(r - x.z(), load / p.kn, 1e-6);
  // 2. Drag at constant speed along x; z stays dynamic.
  const double stick_limit = p.mu * load / p.kt;  // spring stretch at the onset of slip
  double loss = 0.0, dragged = 0.0;
  int first_slide = -1;
  for (int s = 0; s < 4000; ++s) {
    v.x() = speed;
    const DemContactResult c = dem_contact_force(substrate.eval(x, 0.0), r, v, dt, p, xi);
    loss += c.dissipation;
    if (c.sliding && first_slide < 0) first_slide = s;
    if (first_slide < 0) {
      EXPECT_EQ(c.dissipation, 0.0);
      EXPECT_NEAR(c.force.x(), -p.kt * (dragged + speed * dt), 1e-9);  // elastic stick
    }
    if (s > 500) {
      ASSERT_TRUE(c.sliding);
      EXPECT_NEAR(-c.force.x(), p.mu * load, 0.01 * p.mu * load);
      EXPECT_NEAR(c.normal_force, load, 1e-6 * load);
    }
    v.z() += dt * (c.force.z() - load) / m;
    x.z() += dt * v.z();
    x.x() += dt * speed;
    dragged += dt * speed;
  }
  // Onset when the stretch reaches mu N / k_t (step count within one step).
  EXPECT_NEAR(first_slide * speed * dt, stick_limit, 1.5 * speed * dt);
  const double slip = dragged - xi.norm();
  EXPECT_NEAR(xi.norm(), stick_limit, 1e-9);
  EXPECT_NEAR(loss, p.mu * load * slip, 1e-3 * p.mu * load * slip);
}

// Force-driven block: below mu N it sticks (displacement = elastic stretch F / k_t, bounded by
// mu N / k_t); above mu N it slides and the contact force is mu N.
TEST(DemFriction, ForceDrivenStickBelowAndSlipAboveThreshold) {
  const Tool substrate = make_substrate(-1.0);
  DemContactParams p;
  p.kn = 1000.0;
  p.gamma_n = 30.0;
  p.kt = 800.0;
  p.mu = 0.3;
  const double r = 0.5, m = 1.0, load = 10.0, dt = 1e-3, drag = 25.0;
  Eigen::Vector3d x(0.0, 0.0, -1.0 + r - load / p.kn), v = Eigen::Vector3d::Zero();
  Eigen::Vector3d xi = Eigen::Vector3d::Zero();
  const Eigen::Vector3d dir = Eigen::Vector3d(1.0, 1.0, 0.0).normalized();
  const auto step = [&](double ft) {
    const DemContactResult c = dem_contact_force(substrate.eval(x, 0.0), r, v, dt, p, xi);
    Eigen::Vector3d f = c.force + ft * dir - Eigen::Vector3d(0.0, 0.0, load);
    f.head<2>() -= drag * v.head<2>();  // viscous medium, tangential only
    v += dt * f / m;
    x += dt * v;
    return c;
  };
  const double below = 0.8 * p.mu * load;
  double max_disp = 0.0, loss = 0.0;
  for (int s = 0; s < 3000; ++s) {
    const double ft = below * std::min(1.0, s / 1000.0);
    const DemContactResult c = step(ft);
    loss += c.dissipation;
    max_disp = std::max(max_disp, x.head<2>().norm());
    EXPECT_FALSE(c.sliding) << "step " << s;
  }
  EXPECT_EQ(loss, 0.0);
  EXPECT_LT(max_disp, p.mu * load / p.kt);                 // never beyond the elastic limit
  EXPECT_NEAR(x.head<2>().norm(), below / p.kt, 1e-6);    // = F / k_t: it sticks
  EXPECT_LT(v.norm(), 1e-6);

  const double above = 1.2 * p.mu * load;
  const Eigen::Vector2d x0 = x.head<2>();
  int sliding_steps = 0;
  for (int s = 0; s < 3000; ++s) {
    const DemContactResult c = step(above);
    if (s > 1000) {
      ASSERT_TRUE(c.sliding);
      ++sliding_steps;
      const double ft = (c.force - c.force.dot(Eigen::Vector3d::UnitZ()) * Eigen::Vector3d::UnitZ()).norm();
      EXPECT_NEAR(ft, p.mu * load, 0.01 * p.mu * load);
      EXPECT_LT(c.force.dot(dir), 0.0);  // opposes the motion
    }
  }
  EXPECT_EQ(sliding_steps, 1999);
  // Terminal speed (F - mu N)/drag for ~2 time units: far beyond any elastic stretch.
  EXPECT_GT((x.head<2>() - x0).norm(), 10.0 * p.mu * load / p.kt);
  EXPECT_NEAR(v.head<2>().norm(), (above - p.mu * load) / drag, 1e-3 * (above - p.mu * load) / drag);
}

// A free point in a viscous medium, hit off-centre by a cylinder moving along +x: it is pushed
// forward, slides around the surface and leaves beside the cylinder, never penetrating deeply;
// the tool's work is accounted for by the losses.
TEST(DemTool, MovingCylinderPushesPointAside) {
  ToolSpec ts;
  ts.shape = "cylinder";
  ts.diameter = 10.0;
  ts.direction = {1.0, 0.0, 0.0};
  ts.speed = 0.05;
  const Tool tool = make_tool(ts);
  DemContactParams p;
  p.kn = 100.0;
  p.gamma_n = 5.0;
  p.kt = 80.0;
  p.mu = 0.1;
  const double r = 0.5, m = 1.0, drag = 1.0, dt = 0.01;
  Eigen::Matrix3Xd X(3, 1), V = Eigen::Matrix3Xd::Zero(3, 1), H, F(3, 1);
  X.col(0) = Eigen::Vector3d(6.0, 1.5, 0.0);
  const Eigen::Vector3d x0 = X.col(0);
  ToolReaction reaction;
  double max_overlap = 0.0, drag_loss = 0.0;
  long contact_steps = 0;
  const int steps = 60000;  // the tool travels 30
  for (int s = 0; s < steps; ++s) {
    const double t = s * dt;
    F.setZero();
    contact_steps += apply_tool_contact(tool, t, dt, X, V, r, p, H, F, reaction);
    max_overlap = std::max(max_overlap, r - tool.eval(X.col(0), t).phi);
    const Eigen::Vector3d f = F.col(0) - drag * V.col(0);
    drag_loss += drag * V.col(0).squaredNorm() * dt;
    V.col(0) += dt * f / m;
    X.col(0) += dt * V.col(0);
  }
  const Eigen::Vector3d xf = X.col(0);
  const double tf = steps * dt;
  EXPECT_GT(contact_steps, 1000);
  EXPECT_GT(tool.eval(xf, tf).phi, r);            // ends outside the cylinder, out of contact
  EXPECT_GT(xf.x() - x0.x(), 3.0);                 // moved in the push direction
  EXPECT_GT(xf.y(), 0.9 * (0.5 * ts.diameter + r)); // went round the side it was hit on
  EXPECT_LT(xf.x(), tool.position(tf).x());        // and was left behind
  EXPECT_LT(max_overlap, 0.02);                    // no deep penetration (c V / k_n ~ 5e-4)
  EXPECT_NEAR(xf.z(), 0.0, 1e-12);
  // Energy: work of the tool = kinetic energy + drag loss + friction loss + dashpot loss
  // (+ stored contact energy, zero at the end). Explicit integration: a few % slack.
  const double ke = 0.5 * m * V.col(0).squaredNorm();
  const double spent = ke + drag_loss + reaction.friction_loss + reaction.damping_loss;
  EXPECT_GT(reaction.work, 0.0);
  EXPECT_GT(reaction.friction_loss, 0.0);
  EXPECT_NEAR(spent, reaction.work, 0.03 * reaction.work);
}

TEST(DemTool, ReactionIsMinusSumOfPointForcesAndWorkIsIntegrated) {
  ToolSpec ts;
  ts.shape = "blade";
  ts.blade_width = 6.0;
  ts.blade_thickness = 1.0;
  ts.height = 8.0;
  ts.tilt_rad = 0.7;
  ts.direction = {1.0, 0.2, 0.0};
  ts.speed = 0.1;
  ts.start = {0.0, 0.0, -1.0};
  const Tool tool = make_tool(ts);
  const DemContactParams p = many_point_params();
  const int n = 20000;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(-4.0, 8.0), uy(-5.0, 5.0), uz(-2.0, 2.0), uv(-0.2, 0.2);
  Eigen::Matrix3Xd X(3, n), V(3, n);
  for (int j = 0; j < n; ++j) {
    X.col(j) = Eigen::Vector3d(ux(rng), uy(rng), uz(rng));
    V.col(j) = Eigen::Vector3d(uv(rng), uv(rng), uv(rng));
  }
  const double dt = 0.05, r = 0.5;
  Eigen::Matrix3Xd H, F(3, n);
  ToolReaction reaction;
  double work = 0.0;
  for (int s = 0; s < 5; ++s) {
    const double t = 10.0 + s * dt;
    F.setZero();
    const long nc = apply_tool_contact(tool, t, dt, X, V, r, p, H, F, reaction);
    EXPECT_GT(nc, 100);
    const Eigen::Vector3d sum = F.rowwise().sum();
    EXPECT_TRUE(close(reaction.force, -sum, 1e-12, 1e-12));
    EXPECT_GT(reaction.force.norm(), 0.0);
    work += sum.dot(tool.velocity(t)) * dt;
    EXPECT_NEAR(reaction.work, work, 1e-12 * std::abs(work) + 1e-15);
    X += 0.3 * dt * V;  // move the points a little between steps
  }
  // Thread count must not change the result (fixed blocks, ordered sums).
#ifdef _OPENMP
  Eigen::Matrix3Xd H1 = H, H2 = H, F1 = Eigen::Matrix3Xd::Zero(3, n), F2 = F1;
  ToolReaction r1 = reaction, r2 = reaction;
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  apply_tool_contact(tool, 11.0, dt, X, V, r, p, H1, F1, r1);
  omp_set_num_threads(2);
  apply_tool_contact(tool, 11.0, dt, X, V, r, p, H2, F2, r2);
  omp_set_num_threads(saved);
  EXPECT_EQ(r1.force, r2.force);
  EXPECT_EQ(r1.work, r2.work);
  EXPECT_EQ(r1.friction_loss, r2.friction_loss);
  EXPECT_EQ(F1, F2);
  EXPECT_EQ(H1, H2);
#endif
}

// Blocks of points far from the tool are skipped (apply_tool_contact culls them with the SDF's
// distance bound); forces and histories are those of the plain loop over every point, also for a
// far point that still carries a history (it must be released).
TEST(DemTool, CullingFarBlocksChangesNothing) {
  ToolSpec ts;
  ts.shape = "cylinder";
  ts.diameter = 10.0;
  ts.height = 6.0;
  ts.direction = {1.0, 0.0, 0.0};
  ts.speed = 0.1;
  ts.start = {0.0, 0.0, 0.0};
  const Tool tool = make_tool(ts);
  const DemContactParams p = many_point_params();
  const int n = 5 * 4096;  // five blocks along a strip; the tool near the second one
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> uy(-3.0, 3.0), uz(-0.5, 0.5), uv(-0.2, 0.2);
  Eigen::Matrix3Xd X(3, n), V(3, n);
  for (int j = 0; j < n; ++j) {
    X.col(j) = Eigen::Vector3d(-30.0 + 120.0 * j / n, uy(rng), uz(rng));  // ordered along x
    V.col(j) = Eigen::Vector3d(uv(rng), uv(rng), uv(rng));
  }
  const double dt = 0.05, r = 0.5, t = 0.0;
  Eigen::Matrix3Xd H = Eigen::Matrix3Xd::Zero(3, n), F = Eigen::Matrix3Xd::Zero(3, n);
  H.col(n - 10) = Eigen::Vector3d(0.01, 0.0, 0.0);  // far, with a history
  Eigen::Matrix3Xd Hr = H, Fr = F;
  ToolReaction reaction;
  const long nc = apply_tool_contact(tool, t, dt, X, V, r, p, H, F, reaction);
  long nr = 0;
  const Eigen::Vector3d pos = tool.position(t), vt = tool.velocity(t);
  for (int j = 0; j < n; ++j) {
    const SdfEval e = tool.eval_at(X.col(j), pos);
    Eigen::Vector3d xi = Hr.col(j);
    if (!(e.phi < r) && xi.squaredNorm() == 0.0) continue;
    const DemContactResult c = dem_contact_force(e, r, V.col(j) - vt, dt, p, xi);
    Hr.col(j) = xi;
    if (!c.in_contact) continue;
    Fr.col(j) += c.force;
    ++nr;
  }
  EXPECT_GT(nc, 100);
  EXPECT_EQ(nc, nr);
  EXPECT_EQ(F, Fr);
  EXPECT_EQ(H, Hr);
  EXPECT_EQ(H.col(n - 10).squaredNorm(), 0.0);
}

// The substrate does no work, but the friction it exerts dissipates energy, mu N per unit slip.
TEST(DemTool, SubstrateBooksFrictionButNoWork) {
  const Tool substrate = make_substrate(0.0);
  DemContactParams p;
  p.kn = 1000.0;
  p.kt = 500.0;
  p.mu = 0.4;
  const double r = 0.5, delta = 0.01, dt = 1e-3, speed = 0.2;
  Eigen::Matrix3Xd X(3, 1), V(3, 1), H, F(3, 1);
  X.col(0) = Eigen::Vector3d(0.0, 0.0, r - delta);
  V.col(0) = Eigen::Vector3d(0.0, speed, 0.0);
  ToolReaction reaction;
  for (int s = 0; s < 2000; ++s) {
    F.setZero();
    apply_tool_contact(substrate, s * dt, dt, X, V, r, p, H, F, reaction);
    X(1, 0) += speed * dt;
  }
  const double load = p.kn * delta;
  const double slip = 2000 * speed * dt - p.mu * load / p.kt;
  EXPECT_EQ(reaction.work, 0.0);
  EXPECT_NEAR(reaction.friction_loss, p.mu * load * slip, 1e-9);
  EXPECT_NEAR(reaction.force.y(), p.mu * load, 1e-9);  // the substrate is dragged along +y
  EXPECT_EQ(reaction.sliding, 1);
  EXPECT_EQ(reaction.contacts, 1);
}

}  // namespace
}  // namespace tearlab::contact
