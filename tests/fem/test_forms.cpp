// The shell's form in its projected mode (fem/forms.hpp, ShellForm with psd = true): the projected
// Newton of IPC clamps each face's negative eigenvalues at 0, and skips the eigen-decomposition of
// a face whose block is positive semi-definite already (a Cholesky test). Asserted on a strip:
//   * stretched uniformly (every block PSD): the projected Hessian is the exact one;
//   * compressed and wrinkled (blocks indefinite): the projected Hessian is PSD, and differs from
//     the exact one, which is not.
#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "fem/forms.hpp"
#include "fem/shell_model.hpp"
#include "dense_sink.hpp"
#include "strip_mesh.hpp"

using namespace tearlab::fem;
using tearlab::fem::testing::DenseSink;

namespace {

Eigen::MatrixXd hessian(const ShellModel& m, const Eigen::VectorXd& x, bool psd) {
  const StepContext ctx;
  const ShellForm form(m, ctx, Partition{}, psd);
  DenseSink s(static_cast<int>(x.size()));
  form.add_hessian(x, s);
  return s.H;
}

}  // namespace

TEST(FemShellForm, ProjectedHessianIsExactWhereEveryBlockIsPsdAndPsdWhereNot) {
  ShellParams p;
  p.material = J2Material{1.0, 0.3, std::numeric_limits<double>::infinity()};
  p.thickness = 0.05;
  const ShellModel m(tearlab::fem::testing::strip_mesh(4, 1, 8, 2), p, {}, {});
  const Eigen::VectorXd X = m.reference_positions();

  // uniform stretch by 2 % in x and 1 % in y
  Eigen::VectorXd x = X;
  for (Eigen::Index v = 0; v < X.size() / 3; ++v) {
    x[3 * v] *= 1.02;
    x[3 * v + 1] *= 1.01;
  }
  const Eigen::MatrixXd He = hessian(m, x, false), Hp = hessian(m, x, true);
  EXPECT_LT((He - Hp).norm(), 1e-10 * He.norm()) << "a stretched strip's blocks are PSD: nothing to project";

  // compressed by 5 % in x and wrinkled
  for (Eigen::Index v = 0; v < X.size() / 3; ++v) {
    x[3 * v] = 0.95 * X[3 * v];
    x[3 * v + 1] = X[3 * v + 1];
    x[3 * v + 2] = 0.02 * std::sin(3.0 * X[3 * v]) * std::cos(2.0 * X[3 * v + 1]);
  }
  const Eigen::MatrixXd Ce = hessian(m, x, false), Cp = hessian(m, x, true);
  const double scale = Ce.norm();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ee(Ce), ep(Cp);
  EXPECT_LT(ee.eigenvalues().minCoeff(), -1e-6 * scale) << "the compressed strip should be indefinite";
  EXPECT_GT(ep.eigenvalues().minCoeff(), -1e-10 * scale) << "the projected Hessian is not PSD";
  EXPECT_GT((Ce - Cp).norm(), 1e-6 * scale) << "no block was projected";
}
