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
