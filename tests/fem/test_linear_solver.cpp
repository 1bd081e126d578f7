// The Newton driver's two linear solvers (fem/petsc_newton.hpp LinearSolver): MUMPS' LU, and
// GMRES preconditioned by ILU(1), whose failed linear solves redo the Newton solve with the LU.
//
// 1. A square net of nonlinear springs (grid lines and one diagonal) with a mass term on the
//    diagonal (the backward-Euler step of a dynamic run: Pi = sum_edges k/2 (|x_b - x_a| - L)^2 +
//    sum_nodes m/2 |x - x_prev|^2 - f . x, one edge of the net held; on a net ILU(1) is not the
//    exact factorisation it is on a chain): GMRES converges (more linear than Newton iterations, no fallback) to
//    the LU's solution within the Newton tolerance.
//    The serial assembly keeps each block's node-pair offsets from one assembly to the next
//    (PetscNewton's CsrSink memo): after springs are removed, so that the blocks that follow come
//    on other nodes, a solve with the same PetscNewton equals, bit for bit, one with a new one.
// 2. A saddle with a zero diagonal at the start (Pi = x0 x1 + x2^2/2 + eps/4 sum x_i^4 - f . x, one
//    node): ILU in its natural ordering meets a zero pivot at the first iteration, the solve is
//    redone with the LU (one fallback) and ends where the LU alone ends, to the last digits.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "fem/petsc_newton.hpp"

#include <petscsys.h>

using namespace tearlab::fem;

namespace {

class SpringNet : public NonlinearProblem {
 public:
  // an n x n grid of nodes, unit rest lengths along the grid lines and sqrt(2) along one diagonal
  explicit SpringNet(int n) : n_(n * n), mask_(static_cast<std::size_t>(3 * n * n), 0) {
    X_ = Eigen::VectorXd::Zero(3 * n_);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const int v = j * n + i;
        X_[3 * v] = i;
        X_[3 * v + 1] = j;
        if (i + 1 < n) edges_.push_back({v, v + 1});
        if (j + 1 < n) edges_.push_back({v, v + n});
        if (i + 1 < n && j + 1 < n) edges_.push_back({v, v + n + 1});
      }
    for (int j = 0; j < n; ++j)
      for (int c = 0; c < 3; ++c) mask_[3 * (j * n) + c] = 1;  // the edge i = 0 held
    f_ = Eigen::VectorXd::Zero(3 * n_);
    for (int v = 0; v < n_; ++v) f_.segment<3>(3 * v) = Eigen::Vector3d(0.05, 0.01 * std::sin(0.3 * v), -0.01);
  }
  int dofs() const override { return 3 * n_; }
  int nodes() const { return n_; }
  const std::vector<char>& constrained() const override { return mask_; }
  const Eigen::VectorXd& reference() const { return X_; }
  double rest(int a, int b) const { return (X_.segment<3>(3 * a) - X_.segment<3>(3 * b)).norm(); }
  double energy(const Eigen::VectorXd& x) const override {
    double e = 0;
    for (const auto& [a, b] : edges_) {
      const double s = (x.segment<3>(3 * b) - x.segment<3>(3 * a)).norm() - rest(a, b);
      e += 0.5 * k_ * s * s;
    }
    return e + 0.5 * m_ * (x - X_).squaredNorm() - f_.dot(x - X_);
  }
  void gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const override {
    for (const auto& [a, b] : edges_) {
      const Eigen::Vector3d d = x.segment<3>(3 * b) - x.segment<3>(3 * a);
      const double l = d.norm();
      const Eigen::Vector3d t = k_ * (l - rest(a, b)) / l * d;
      g.segment<3>(3 * b) += t;
      g.segment<3>(3 * a) -= t;
    }
    g += m_ * (x - X_) - f_;
  }
  void hessian(const Eigen::VectorXd& x, HessianSink& s) const override {
    for (const auto& [a, b] : edges_) {
      const Eigen::Vector3d d = x.segment<3>(3 * b) - x.segment<3>(3 * a);
      const double l = d.norm();
      const Eigen::Matrix3d uu = d * d.transpose() / (l * l);
      const Eigen::Matrix3d K = k_ * (uu + (l - rest(a, b)) / l * (Eigen::Matrix3d::Identity() - uu));
      Eigen::Matrix<double, 6, 6> H;
      H.topLeftCorner<3, 3>() = K;
      H.topRightCorner<3, 3>() = -K;
      H.bottomLeftCorner<3, 3>() = -K;
      H.bottomRightCorner<3, 3>() = K;
      const int dof[6] = {3 * a, 3 * a + 1, 3 * a + 2, 3 * b, 3 * b + 1, 3 * b + 2};
      s.add(dof, 6, H.data());
    }
    const Eigen::Matrix3d M = m_ * Eigen::Matrix3d::Identity();
    for (int v = 0; v < n_; ++v) {
      const int dof[3] = {3 * v, 3 * v + 1, 3 * v + 2};
      s.add(dof, 3, M.data());
    }
  }
  /// Every k-th spring removed (the later blocks of an assembly shift to other nodes).
  void drop_every(int k) {
    std::vector<std::pair<int, int>> kept;
    for (std::size_t e = 0; e < edges_.size(); ++e)
      if (e % static_cast<std::size_t>(k) != 0) kept.push_back(edges_[e]);
    edges_ = kept;
  }
  std::vector<std::vector<int>> adjacency() const {
    std::vector<std::vector<int>> adj(static_cast<std::size_t>(n_));
    for (int v = 0; v < n_; ++v) adj[v].push_back(v);
    for (const auto& [a, b] : edges_) {
      adj[a].push_back(b);
      adj[b].push_back(a);
    }
    for (auto& r : adj) std::sort(r.begin(), r.end());
    return adj;
  }

 private:
  int n_;
  double k_ = 1.0, m_ = 0.2;
  Eigen::VectorXd X_, f_;
  std::vector<std::pair<int, int>> edges_;
  std::vector<char> mask_;
};

class ZeroDiagonalSaddle : public NonlinearProblem {
 public:
  int dofs() const override { return 3; }
  const std::vector<char>& constrained() const override { return mask_; }
  double energy(const Eigen::VectorXd& x) const override {
    return x[0] * x[1] + 0.5 * x[2] * x[2] + 0.25 * eps_ * x.array().pow(4).sum() - f_.dot(x);
  }
  void gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const override {
    g[0] += x[1] + eps_ * std::pow(x[0], 3) - f_[0];
    g[1] += x[0] + eps_ * std::pow(x[1], 3) - f_[1];
    g[2] += x[2] + eps_ * std::pow(x[2], 3) - f_[2];
  }
  void hessian(const Eigen::VectorXd& x, HessianSink& s) const override {
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    H(0, 0) = 3 * eps_ * x[0] * x[0];
    H(1, 1) = 3 * eps_ * x[1] * x[1];
    H(0, 1) = H(1, 0) = 1.0;
    H(2, 2) = 1.0 + 3 * eps_ * x[2] * x[2];
    const int d[3] = {0, 1, 2};
    s.add(d, 3, H.data());
  }

 private:
  double eps_ = 0.1;
  Eigen::Vector3d f_{0.3, -0.2, 0.5};
  std::vector<char> mask_ = std::vector<char>(3, 0);
};

NewtonOptions options(const char* prefix, LinearSolver ls) {
  NewtonOptions o;
  o.prefix = prefix;
  o.atol = 1e-12;
  o.rtol = 1e-12;
  o.linear = ls;
  return o;
}

}  // namespace

TEST(FemLinearSolver, IluGmresSolvesADynamicStepAsTheLuDoes) {
  SpringNet p(20);
  PetscNewton lu(false, p.nodes(), p.adjacency(), options("fem_test_ls_lu_", LinearSolver::Lu));
  PetscNewton it(false, p.nodes(), p.adjacency(), options("fem_test_ls_it_", LinearSolver::IluGmres));
  ASSERT_EQ(it.linear_solver(), LinearSolver::IluGmres);
  ASSERT_EQ(lu.linear_solver(), LinearSolver::Lu);
  Eigen::VectorXd x_lu = p.reference(), x_it = p.reference();
  const NewtonReport r_lu = lu.solve(p, x_lu);
  const NewtonReport r_it = it.solve(p, x_it);
  ASSERT_TRUE(r_lu.converged) << r_lu.reason_text;
  ASSERT_TRUE(r_it.converged) << r_it.reason_text << " (" << r_it.iterations << " iterations, " << it.linear_fallbacks()
                               << " fallbacks, LU: " << r_lu.iterations << ")";
  EXPECT_EQ(it.linear_fallbacks(), 0);
  EXPECT_EQ(r_it.lu_fallback_iterations, 0);
  // GMRES did the solves: several linear iterations per Newton iteration (the LU's count one each)
  EXPECT_GT(r_it.linear_iterations, 2 * r_it.iterations);
  // the net moved by a quarter of its spacing (four Newton iterations), both to the same equilibrium
  const double moved = (x_lu - p.reference()).cwiseAbs().maxCoeff();
  EXPECT_GT(moved, 0.1);
  EXPECT_GE(r_lu.iterations, 3);
  EXPECT_LT((x_it - x_lu).cwiseAbs().maxCoeff(), 1e-9 * moved);
  std::printf("net of 20 x 20 nodes: LU %d Newton iterations; GMRES + ILU(1) %d Newton, %d GMRES iterations; "
              "max |x_it - x_lu| = %.2e (displacement %.3g)\n",
              r_lu.iterations, r_it.iterations, r_it.linear_iterations, (x_it - x_lu).cwiseAbs().maxCoeff(), moved);
}

TEST(FemLinearSolver, AFailedIluGmresSolveIsRedoneWithTheLu) {
  ZeroDiagonalSaddle p;
  PetscNewton lu(false, 1, {{0}}, options("fem_test_ls_saddle_lu_", LinearSolver::Lu));
  PetscNewton it(false, 1, {{0}}, options("fem_test_ls_saddle_it_", LinearSolver::IluGmres));
  // the saddle's Newton steps go uphill for the potential: full steps, no line search
  lu.set_line_search(PetscNewton::LineSearch::FullStep);
  it.set_line_search(PetscNewton::LineSearch::FullStep);
  Eigen::VectorXd x_lu = Eigen::VectorXd::Zero(3), x_it = Eigen::VectorXd::Zero(3);
  const NewtonReport r_lu = lu.solve(p, x_lu);
  const NewtonReport r_it = it.solve(p, x_it);
  ASSERT_TRUE(r_lu.converged) << r_lu.reason_text;
  ASSERT_TRUE(r_it.converged) << r_it.reason_text;
  EXPECT_EQ(it.linear_fallbacks(), 1);
  EXPECT_EQ(r_it.lu_fallback_iterations, 0);  // the zero pivot at the first iteration
  EXPECT_EQ(r_it.iterations, r_lu.iterations);
  EXPECT_LT((x_it - x_lu).norm(), 1e-14 * (1 + x_lu.norm()));
  Eigen::VectorXd g = Eigen::VectorXd::Zero(3);
  p.gradient(x_it, g);
  EXPECT_LT(g.norm(), 1e-11);
  // the next solve tries GMRES again (and meets the zero pivot again)
  Eigen::VectorXd x2 = Eigen::VectorXd::Zero(3);
  ASSERT_TRUE(it.solve(p, x2).converged);
  EXPECT_EQ(it.linear_fallbacks(), 2);
  EXPECT_EQ(it.linear_solver(), LinearSolver::IluGmres);
}

TEST(FemLinearSolver, BlocksThatMoveBetweenAssembliesAreAddedWhereTheyBelong) {
  SpringNet p(12);
  const auto adj = p.adjacency();  // the full net's pattern, kept after the springs go
  PetscNewton warm(false, p.nodes(), adj, options("fem_test_ls_warm_", LinearSolver::Lu));
  Eigen::VectorXd x = p.reference();
  ASSERT_TRUE(warm.solve(p, x).converged);
  p.drop_every(5);
  PetscNewton fresh(false, p.nodes(), adj, options("fem_test_ls_fresh_", LinearSolver::Lu));
  Eigen::VectorXd x_warm = x, x_fresh = x;
  const NewtonReport rw = warm.solve(p, x_warm);
  const NewtonReport rf = fresh.solve(p, x_fresh);
  ASSERT_TRUE(rw.converged) << rw.reason_text;
  ASSERT_TRUE(rf.converged) << rf.reason_text;
  EXPECT_GE(rw.iterations, 2);  // the net moved again: assembled more than once after the change
  EXPECT_EQ(rw.iterations, rf.iterations);
  EXPECT_EQ(rw.residuals, rf.residuals);
  EXPECT_EQ((x_warm - x_fresh).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT((x_warm - x).cwiseAbs().maxCoeff(), 1e-3);
}

// NewtonOptions::lu_scaling: false sets MUMPS' ICNTL(8) to 0 through the options database (the
// factor reads it: MatMumpsGetIcntl after a solve), and the solve ends where the scaled LU's does;
// a later PetscNewton with the default removes the entry again; an entry the user named is kept
// and read (lu_scaled).
TEST(FemLinearSolver, AnUnscaledLuSolvesAsTheScaledOneAndTheUsersEntryIsKept) {
  SpringNet p(12);
  NewtonOptions unscaled = options("fem_test_sc_", LinearSolver::Lu);
  unscaled.lu_scaling = false;
  Eigen::VectorXd x_u = p.reference(), x_s = p.reference();
  {
    PetscNewton a(false, p.nodes(), p.adjacency(), unscaled);
    EXPECT_FALSE(a.lu_scaled());
    const NewtonReport r = a.solve(p, x_u);
    ASSERT_TRUE(r.converged) << r.reason_text;
    EXPECT_EQ(a.lu_control(8), 0);
  }
  {
    PetscNewton b(false, p.nodes(), p.adjacency(), options("fem_test_sc_", LinearSolver::Lu));
    EXPECT_TRUE(b.lu_scaled());
    const NewtonReport r = b.solve(p, x_s);
    ASSERT_TRUE(r.converged) << r.reason_text;
    EXPECT_NE(b.lu_control(8), 0);  // MUMPS' own choice again (PETSc's default 77)
  }
  const double moved = (x_s - p.reference()).cwiseAbs().maxCoeff();
  EXPECT_GT(moved, 0.1);
  EXPECT_LT((x_u - x_s).cwiseAbs().maxCoeff(), 1e-9 * moved);
  // the user's entry wins over NewtonOptions, either way
  ASSERT_EQ(PetscOptionsSetValue(nullptr, "-fem_test_sc_user_mat_mumps_icntl_8", "77"), 0);
  PetscNewton c(false, p.nodes(), p.adjacency(), [&] {
    NewtonOptions o = unscaled;
    o.prefix = "fem_test_sc_user_";
    return o;
  }());
  EXPECT_TRUE(c.lu_scaled());
  Eigen::VectorXd x_c = p.reference();
  ASSERT_TRUE(c.solve(p, x_c).converged);
  EXPECT_EQ(c.lu_control(8), 77);
  PetscOptionsClearValue(nullptr, "-fem_test_sc_user_mat_mumps_icntl_8");
}
