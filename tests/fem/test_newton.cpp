// The Newton driver's Hessian hook (fem/petsc_newton.hpp NonlinearProblem::before_hessian) and the
// hybrid strategy ShellSolver builds on it (fem/shell_solver.hpp, step 3): on an energy whose exact
// Hessian is indefinite at the start, exact Newton with the bt line search on the energy cannot
// descend; a Hessian made positive far from the solution and exact near it reaches the minimum with
// quadratic convergence at the end.
//
// Energy (one node, 3 DOFs, no constraints): Pi(x) = sum_i (x_i^4 / 4 - x_i^2 / 2), a double well
// per component with minima at x_i = +-1 (Pi = -1/4 each) and a maximum at 0; the exact Hessian
// 3 x_i^2 - 1 is negative for |x_i| < 1/sqrt(3). "Projected" here: each diagonal entry clamped to
// at least 0.1, plus 1 — positive everywhere and, like the face-wise projection of the shell (whose
// sum differs from the exact Hessian also at a stable equilibrium), not the exact Hessian at the
// solution, so that alone it converges only linearly (contraction 1/3 near x_i = +-1).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "fem/petsc_newton.hpp"

#include <petscsnes.h>

using namespace tearlab::fem;

namespace {

class DoubleWell : public NonlinearProblem {
 public:
  enum class Mode { Exact, Projected, Hybrid };
  explicit DoubleWell(Mode m) : mode_(m) {}
  int dofs() const override { return 3; }
  const std::vector<char>& constrained() const override { return mask_; }
  double energy(const Eigen::VectorXd& x) const override {
    double e = 0;
    for (int i = 0; i < 3; ++i) e += 0.25 * std::pow(x[i], 4) - 0.5 * x[i] * x[i];
    return e;
  }
  void gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const override {
    for (int i = 0; i < 3; ++i) g[i] += x[i] * x[i] * x[i] - x[i];
  }
  void hessian(const Eigen::VectorXd& x, HessianSink& s) const override {
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    for (int i = 0; i < 3; ++i)
      H(i, i) = projected_ ? std::max(3 * x[i] * x[i] - 1, 0.1) + 1.0 : 3 * x[i] * x[i] - 1;
    const int d[3] = {0, 1, 2};
    s.add(d, 3, H.data());
  }
  void before_hessian(const NewtonProgress& p) override {
    seen.push_back(p);
    if (mode_ == Mode::Projected) projected_ = true;
    if (mode_ == Mode::Hybrid) projected_ = !hybrid_wants_exact(p);  // the rule ShellSolver uses
    if (!projected_) ++exact_hessians;
  }
  std::vector<NewtonProgress> seen;
  int exact_hessians = 0;

 private:
  Mode mode_;
  bool projected_ = false;
  std::vector<char> mask_ = std::vector<char>(3, 0);
};

}  // namespace

TEST(FemNewton, HybridHessianReachesTheMinimumWhereExactNewtonCannotDescend) {
  const Eigen::Vector3d x0(0.3, 0.2, -0.25);  // all three components where the exact Hessian is < 0
  NewtonOptions opt;
  opt.prefix = "fem_test_newton_";
  opt.atol = 1e-12;
  opt.rtol = 1e-14;
  PetscNewton newton(false, 1, {{0}}, opt);

  // exact Hessian: the Newton direction points uphill (towards the maximum at 0)
  DoubleWell exact(DoubleWell::Mode::Exact);
  Eigen::VectorXd x = x0;
  const NewtonReport re = newton.solve(exact, x);
  const bool at_minimum = (x.cwiseAbs() - Eigen::Vector3d::Ones()).norm() < 1e-6;
  EXPECT_FALSE(re.converged && at_minimum) << "exact Newton was expected not to reach a minimum from x0";
  std::printf("exact: converged %d after %d iterations (%s), x = (%.4g, %.4g, %.4g)\n", re.converged,
              re.iterations, re.reason_text.c_str(), x[0], x[1], x[2]);

  // projected only: reaches the minimum, linearly
  DoubleWell projected(DoubleWell::Mode::Projected);
  x = x0;
  const NewtonReport rp = newton.solve(projected, x);
  ASSERT_TRUE(rp.converged) << rp.reason_text;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::abs(x[i]), 1.0, 1e-9) << "component " << i;

  // hybrid (hybrid_wants_exact, ShellSolver's rule): projected until |F| < 1e-3 |F0| after a full
  // step, then exact
  DoubleWell hybrid(DoubleWell::Mode::Hybrid);
  x = x0;
  const NewtonReport rh = newton.solve(hybrid, x);
  ASSERT_TRUE(rh.converged) << rh.reason_text;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::abs(x[i]), 1.0, 1e-9) << "component " << i;
  EXPECT_NEAR(hybrid.energy(x), -0.75, 1e-12);
  EXPECT_GE(hybrid.exact_hessians, 1);
  EXPECT_LT(rh.iterations, rp.iterations) << "the exact end game should save iterations";
  std::printf("iterations: projected only %d, hybrid %d (%d exact Hessians)\n", rp.iterations, rh.iterations,
              hybrid.exact_hessians);
  // the hook saw every Hessian: iteration 0 first, |F0| kept, step lengths in (0, 1]
  ASSERT_FALSE(hybrid.seen.empty());
  EXPECT_EQ(hybrid.seen.front().iteration, 0);
  EXPECT_DOUBLE_EQ(hybrid.seen.front().fnorm, hybrid.seen.front().fnorm0);
  for (std::size_t k = 0; k < hybrid.seen.size(); ++k) {
    EXPECT_EQ(hybrid.seen[k].iteration, static_cast<int>(k));
    EXPECT_DOUBLE_EQ(hybrid.seen[k].fnorm0, hybrid.seen.front().fnorm0);
    EXPECT_GT(hybrid.seen[k].last_step, 0.0);
    EXPECT_LE(hybrid.seen[k].last_step, 1.0);
  }
  // quadratic at the end: r_{k+1} <= C r_k^2 over the last iterations above the rounding floor
  const std::vector<double>& r = rh.residuals;
  std::printf("hybrid residuals:");
  for (double v : r) std::printf(" %.2e", v);
  std::printf("\n");
  ASSERT_GE(r.size(), 4u);
  int quadratic = 0;
  for (std::size_t k = 1; k + 1 < r.size(); ++k)
    if (r[k] < 1e-3 * r[0] && r[k + 1] > 1e-14 && r[k + 1] <= 10.0 * r[k] * r[k]) ++quadratic;
  EXPECT_GE(quadratic, 1) << "no quadratic step near the solution";
}

// A failed line search is no convergence. PETSc 3.18's Newton loop (SNESSolve_NEWTONLS) ends a
// solve CONVERGED_SNORM_RELATIVE when a line search fails with its step norm below stol |x|,
// before counting the iteration, and a search that fails to reduce does not update its norms: the
// test reads the last step of the previous solve. Here a first solve (projected Hessian) converges
// to the minimum with a last step far below stol |x| (stol 1e-6 here); a second solve from x0 with
// the exact Hessian, whose Newton direction points uphill, fails its first search and SNES says
// "converged" at iteration 0 with |F| = |F_0|. The driver must report it as not converged (the
// caller then cuts the load step back; fem/petsc_newton.cpp, docs/fem.md).
TEST(FemNewton, AStepNormEndAfterAFailedLineSearchIsNotConvergence) {
  PetscOptionsSetValue(nullptr, "-fem_test_stale_snes_stol", "1e-6");
  NewtonOptions opt;
  opt.prefix = "fem_test_stale_";
  opt.atol = 1e-12;
  opt.rtol = 1e-14;
  PetscNewton newton(false, 1, {{0}}, opt);
  Eigen::VectorXd x0(3);
  x0 << 0.3, 0.2, -0.25;
  DoubleWell projected(DoubleWell::Mode::Projected);
  Eigen::VectorXd x = x0;
  const NewtonReport first = newton.solve(projected, x);
  ASSERT_TRUE(first.converged) << first.reason_text;
  DoubleWell exact(DoubleWell::Mode::Exact);
  x = x0;
  const NewtonReport r = newton.solve(exact, x);
  std::printf("second solve: %s after %d iterations, |F| %.3g from %.3g\n", r.reason_text.c_str(), r.iterations,
              r.residuals.empty() ? -1.0 : r.residuals.back(), r.residuals.empty() ? -1.0 : r.residuals.front());
  EXPECT_EQ(r.reason, static_cast<int>(SNES_CONVERGED_SNORM_RELATIVE)) << "what SNES says: " << r.reason_text;
  EXPECT_FALSE(r.converged) << r.reason_text;
  PetscOptionsClearValue(nullptr, "-fem_test_stale_snes_stol");
}

// The contact look-ahead (NewtonOptions::contact_lookahead, fem/petsc_newton.hpp). Problem: n nodes
// on a line, each held at height z = 1 by a soft spring k_s (its x and y by stiff ones), pushed
// down by a force f, above a floor z = 0 carried by the penalty kappa/2 (-z)^2 for z < 0 (a
// ContactForm on a plane: phi = z, delta = 0); neighbours coupled by springs k_c in z. Every node
// starts out of contact and the full Newton step takes each to 1 - f/k_s < 0, deep into the floor;
// the potential is piecewise quadratic, so the model with the right active set is exact. Without the
// look-ahead, bt cuts the step where the potential stops falling and Newton needs several iterations
// to find the set; with it, the first direction already holds the floor's penalty (model_terms as
// ContactForm::lookahead forms it), so the solve ends after one full step. Both must reach the
// same state: only the direction changes, never F or J.
namespace {

class ChainOnAFloor : public NonlinearProblem {
 public:
  explicit ChainOnAFloor(int n) : n_(n), mask_(static_cast<std::size_t>(3 * n), 0) {}
  int dofs() const override { return 3 * n_; }
  const std::vector<char>& constrained() const override { return mask_; }
  double energy(const Eigen::VectorXd& x) const override {
    double e = 0;
    for (int v = 0; v < n_; ++v) {
      const double z = x[3 * v + 2];
      e += 0.5 * kxy * (x[3 * v] * x[3 * v] + x[3 * v + 1] * x[3 * v + 1]) + 0.5 * ks * (z - 1) * (z - 1) + f * z;
      if (z < 0) e += 0.5 * kappa * z * z;
      if (v + 1 < n_) e += 0.5 * kc * std::pow(x[3 * v + 5] - z, 2);
    }
    return e;
  }
  void gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const override {
    for (int v = 0; v < n_; ++v) {
      const double z = x[3 * v + 2];
      g[3 * v] += kxy * x[3 * v];
      g[3 * v + 1] += kxy * x[3 * v + 1];
      g[3 * v + 2] += ks * (z - 1) + f + (z < 0 ? kappa * z : 0.0);
      if (v + 1 < n_) {
        const double d = x[3 * v + 5] - z;
        g[3 * v + 2] -= kc * d;
        g[3 * v + 5] += kc * d;
      }
    }
  }
  void hessian(const Eigen::VectorXd& x, HessianSink& s) const override {
    for (int v = 0; v < n_; ++v) {
      Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
      H(0, 0) = H(1, 1) = kxy;
      H(2, 2) = ks + (x[3 * v + 2] < 0 ? kappa : 0.0);
      const int d[3] = {3 * v, 3 * v + 1, 3 * v + 2};
      s.add(d, 3, H.data());
      if (v + 1 < n_) {
        const int dz[2] = {3 * v + 2, 3 * v + 5};
        const double Hc[4] = {kc, -kc, -kc, kc};
        s.add(dz, 2, Hc);
      }
    }
  }
  void model_terms(const Eigen::VectorXd& x, const Eigen::VectorXd& step,
                   std::vector<NodeModelTerm>& out) const override {
    for (int v = 0; v < n_; ++v) {
      const double z = x[3 * v + 2];
      if (z < 0 || z + step[3 * v + 2] >= 0) continue;  // in contact already, or staying out
      NodeModelTerm t;
      t.node = v;
      t.a = kappa * z * Eigen::Vector3d::UnitZ();  // kappa (phi - delta) grad phi
      t.H(2, 2) = kappa;                           // kappa grad phi grad phi^T
      out.push_back(t);
    }
  }
  double kxy = 1.0, ks = 0.01, kc = 0.05, kappa = 1e3, f = 0.1;

 private:
  int n_;
  std::vector<char> mask_;
};

std::vector<std::vector<int>> chain_adjacency(int n) {
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) {
    if (v > 0) adj[v].push_back(v - 1);
    adj[v].push_back(v);
    if (v + 1 < n) adj[v].push_back(v + 1);
  }
  return adj;
}

}  // namespace

TEST(FemNewton, ContactLookAheadFindsTheActiveSetInTheDirectionAndReachesTheSameState) {
  const int n = 8;
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(3 * n);
  for (int v = 0; v < n; ++v) x0[3 * v + 2] = 1.0 + 0.05 * v;  // heights 1 .. 1.35: all out of contact
  NewtonReport r[2];
  Eigen::VectorXd x[2];
  for (int on = 0; on < 2; ++on) {
    for (const LinearSolver ls : {LinearSolver::Lu, LinearSolver::IluGmres}) {
      NewtonOptions opt;
      opt.prefix = "fem_test_lookahead_";
      opt.atol = 1e-12;
      opt.rtol = 1e-14;
      opt.linear = ls;
      opt.contact_lookahead = on == 1;
      PetscNewton newton(false, n, chain_adjacency(n), opt);
      EXPECT_EQ(newton.contact_lookahead(), on == 1);
      ChainOnAFloor p(n);
      Eigen::VectorXd xi = x0;
      const NewtonReport ri = newton.solve(p, xi);
      ASSERT_TRUE(ri.converged) << "look-ahead " << on << ": " << ri.reason_text;
      std::printf("look-ahead %d, %s: %d iterations, %d directions replaced, %d extra linear solves\n", on,
                  ls == LinearSolver::Lu ? "LU" : "GMRES + ILU", ri.iterations, ri.lookahead_directions,
                  ri.lookahead_solves);
      if (ls == LinearSolver::IluGmres) {  // the LU's state; GMRES' relative 1e-6 may leave one more iteration
        for (int i = 0; i < 3 * n; ++i) EXPECT_NEAR(xi[i], x[on][i], 1e-9) << "DOF " << i;
        EXPECT_LE(ri.iterations, r[on].iterations + 1);
        EXPECT_EQ(ri.lookahead_directions > 0, r[on].lookahead_directions > 0);
      } else {
        r[on] = ri;
        x[on] = xi;
      }
    }
  }
  // the same equilibrium: every node on the floor, pressed in by f - k_s (1 - z) ~ kappa |z|
  for (int i = 0; i < 3 * n; ++i) EXPECT_NEAR(x[1][i], x[0][i], 1e-10) << "DOF " << i;
  for (int v = 0; v < n; ++v) {
    EXPECT_LT(x[1][3 * v + 2], 0.0) << "node " << v;
    EXPECT_GT(x[1][3 * v + 2], -1e-3) << "node " << v;
  }
  // without: bt and several iterations; with: the first full step is the solution (the model with
  // the floor in it is exact), and F = 0 at the next iterate ends the solve
  EXPECT_EQ(r[0].lookahead_directions, 0);
  EXPECT_GE(r[0].iterations, 3);
  EXPECT_GE(r[1].lookahead_directions, 1);
  EXPECT_LE(r[1].iterations, 2);
  EXPECT_LT(r[1].iterations, r[0].iterations);
}
