// The shell's form in its projected mode (fem/forms.hpp, ShellForm with psd = true): the projected
// Newton of IPC clamps each face's negative eigenvalues at 0, and skips the eigen-decomposition of
// a face whose block is positive semi-definite already (a Cholesky test). Asserted on a strip:
//   * stretched uniformly (every block PSD): the projected Hessian is the exact one;
//   * compressed and wrinkled (blocks indefinite): the projected Hessian is PSD, and differs from
//     the exact one, which is not.
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "contact/penalty_potential.hpp"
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

// ContactForm::lookahead (the contact look-ahead's terms, fem/forms.hpp): against the substrate, a
// plane (phi = z - z_s, linear), the term of a node the step takes into contact is the penalty
// itself along the step: a.s + s^T H s / 2 + kappa/2 (delta - phi(x))^2 = kappa/2 (delta - phi(x+s))^2.
// A node already in contact at x, or one that the step leaves out of it, gets no term.
TEST(FemContactForm, LookAheadTermOfANodeTheStepTakesIntoThePlaneIsThePenaltyAlongTheStep) {
  ShellParams p;
  p.material = J2Material{1.0, 0.3, std::numeric_limits<double>::infinity()};
  p.thickness = 0.05;
  const ShellModel m(tearlab::fem::testing::strip_mesh(4, 1, 4, 1), p, {}, {});
  const int n = m.nodes();
  Obstacle ob{"substrate", tearlab::contact::make_substrate(-1.0), Eigen::Vector3d::Zero(), 50.0, 0.5, 0.0, 1e-3, {}};
  const ContactForm form(m, ob, Partition{});
  // every node out of contact (phi = 1.8 > delta = 0.5) except node 1 (phi = 0.3)
  Eigen::VectorXd x = m.reference_positions();
  for (int v = 0; v < n; ++v) x[3 * v + 2] = 0.8;
  x[3 * 1 + 2] = -0.7;  // phi = 0.3 < delta
  Eigen::VectorXd s = Eigen::VectorXd::Zero(3 * n);
  for (int v = 0; v < n; ++v) s.segment<3>(3 * v) = Eigen::Vector3d(0.1 * v, -0.05, v % 2 == 0 ? -2.0 : -1.0);
  std::vector<NodeModelTerm> terms;
  form.lookahead(x, s, terms);
  // into contact: the even nodes (phi(x + s) = -0.2 < 0.5) other than node 1; the odd ones stay out
  // (phi = 0.8 >= 0.5) and node 1 is in contact already
  std::vector<int> expect;
  for (int v = 0; v < n; v += 2) expect.push_back(v);
  ASSERT_EQ(terms.size(), expect.size());
  for (std::size_t i = 0; i < terms.size(); ++i) {
    const NodeModelTerm& t = terms[i];
    EXPECT_EQ(t.node, expect[i]);
    const Eigen::Vector3d d = s.segment<3>(3 * t.node);
    const double phi0 = x[3 * t.node + 2] + 1.0, phi1 = phi0 + d.z();
    const double model = t.a.dot(d) + 0.5 * d.dot(t.H * d) + 0.5 * ob.kappa * std::pow(ob.delta - phi0, 2);
    EXPECT_NEAR(model, 0.5 * ob.kappa * std::pow(ob.delta - phi1, 2), 1e-12) << "node " << t.node;
    // the penalty's own energy at the step's end is the same (the plane's SDF is exact)
    Eigen::VectorXd xs = x;
    xs.segment<3>(3 * t.node) += d;
    EXPECT_NEAR(model, tearlab::contact::penalty_energy(ob.tool.eval_at(xs.segment<3>(3 * t.node), ob.position),
                                                        ob.kappa, ob.delta)
                           .value,
                1e-12)
        << "node " << t.node;
  }
}
