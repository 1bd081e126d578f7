// The quadratic-patch curvature of fem/bending_patch.hpp: jets against central differences for
// every edge rule, exactness on quadratic surfaces over distorted patches (where the mid-edge
// average is not exact), the symmetry and clamp ghosts, rigid-motion invariance, and the element
// built on it (gradient and Hessian against differences, rigid modes in the null space).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <random>

#include "fem/bending_patch.hpp"
#include "fem/shell_element.hpp"
#include "fem/shell_model.hpp"
#include "stencil_helpers.hpp"

using namespace tearlab::fem;
using namespace tearlab::fem::testing;

namespace {

// z = (A x^2 + 2 B x y + C y^2) / 2 over the flat reference: exact second derivatives in the face's
// coordinates, x_,ab = (0, 0, E_a^T Hz E_b), with E_a the reference edge vectors.
Eigen::Vector3d lift(const Eigen::Vector3d& p, double A, double B, double C) {
  return {p.x(), p.y(), 0.5 * (A * p.x() * p.x() + 2 * B * p.x() * p.y() + C * p.y() * p.y())};
}

}  // namespace

TEST(FemPatch, JetsMatchFiniteDifferencesForEveryEdgeRule) {
  for (EdgeRule rule : {EdgeRule::Interior, EdgeRule::Free, EdgeRule::Clamped, EdgeRule::Symmetry}) {
    std::array<EdgeBC, 3> bc = interior_bc();
    bc[1].rule = rule;
    bc[1].vec = rule == EdgeRule::Symmetry ? Eigen::Vector3d(1, 0.3, 0).normalized()
                                           : Eigen::Vector3d(0.1, -0.2, 1).normalized();
    bc[2].rule = EdgeRule::Free;
    const PatchWeights W = make_patch_weights(flat_stencil(), bc);
    const StencilPositions x = perturbed(flat_stencil(), 0.15, 7);
    const FundamentalFormsJetOf<2> J = patch_forms_jet<2>(x, bc, W);
    const FundamentalFormsJetOf<1> G = patch_forms_jet<1>(x, bc, W);
    const FundamentalForms F = patch_forms(x, bc, W);
    const StencilVector x0 = flatten(x);
    const double h = 1e-6;
    for (int q = 0; q < 6; ++q) {
      const ScalarJet<18>& j = q < 3 ? J.a[q] : J.b[q - 3];
      EXPECT_NEAR(j.v, q < 3 ? F.a[q] : F.b[q - 3], 1e-14);
      const ScalarJet<18, 1>& g1 = q < 3 ? G.a[q] : G.b[q - 3];
      EXPECT_NEAR(g1.v, j.v, 1e-15 * (1 + std::abs(j.v)));
      EXPECT_LT((g1.g - j.g).norm(), 1e-14 * (1 + j.g.norm())) << "rule " << int(rule) << " q " << q;
      for (int d = 0; d < 18; ++d) {
        StencilVector xp = x0, xm = x0;
        xp[d] += h;
        xm[d] -= h;
        const auto jp = patch_forms_jet<2>(unflatten(xp), bc, W), jm = patch_forms_jet<2>(unflatten(xm), bc, W);
        const ScalarJet<18>& a = q < 3 ? jp.a[q] : jp.b[q - 3];
        const ScalarJet<18>& b = q < 3 ? jm.a[q] : jm.b[q - 3];
        EXPECT_NEAR(j.g[d], (a.v - b.v) / (2 * h), 1e-7) << "rule " << int(rule) << " q " << q << " d " << d;
        const StencilVector hd = (a.g - b.g) / (2 * h);
        EXPECT_LT((j.H.col(d) - hd).norm(), 1e-6 * (1 + hd.norm())) << "rule " << int(rule) << " q " << q;
      }
    }
  }
}

TEST(FemPatch, ExactOnQuadraticSurfacesOverDistortedPatches) {
  // b_ab = -t . x_,ab with t the face normal; for the lifted patch x_,ab = (0, 0, E_a^T Hz E_b)
  const StencilPositions X = flat_stencil();
  const PatchWeights W = make_patch_weights(X, interior_bc());
  const Eigen::Vector2d E1 = (X[1] - X[0]).head<2>(), E2 = (X[2] - X[0]).head<2>();
  for (const auto& [A, B, C] : {std::tuple{0.1, 0.0, 0.0}, {0.0, 0.07, 0.0}, {0.05, -0.03, 0.12}}) {
    StencilPositions x;
    for (int k = 0; k < 6; ++k) x[k] = lift(X[k], A, B, C);
    const FundamentalForms f = patch_forms(x, interior_bc(), W);
    Eigen::Matrix2d Hz;
    Hz << A, B, B, C;
    const Eigen::Vector3d t = (x[1] - x[0]).cross(x[2] - x[0]).normalized();
    const Eigen::Vector3d expect(-t.z() * E1.dot(Hz * E1), -t.z() * E1.dot(Hz * E2), -t.z() * E2.dot(Hz * E2));
    EXPECT_LT((f.b - expect).norm(), 1e-13) << A << " " << B << " " << C;
  }
  // the mid-edge average on the same patch is off by a finite amount (why the patch exists)
  StencilPositions x;
  for (int k = 0; k < 6; ++k) x[k] = lift(X[k], 0.05, -0.03, 0.12);
  const FundamentalForms p = patch_forms(x, interior_bc(), W), m = fundamental_forms(x, interior_bc());
  EXPECT_GT((p.b - m.b).norm(), 0.05 * p.b.norm());
}

TEST(FemPatch, SphereCapOnDistortedPatchGivesMetricOverRadius) {
  const double R = 50.0;
  auto on_sphere = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d d(p.x(), p.y(), R);
    return Eigen::Vector3d(R * d.normalized() - Eigen::Vector3d(0, 0, R));
  };
  const StencilPositions X = flat_stencil();
  const PatchWeights W = make_patch_weights(X, interior_bc());
  StencilPositions x;
  for (int k = 0; k < 6; ++k) x[k] = on_sphere(X[k]);
  const FundamentalForms f = patch_forms(x, interior_bc(), W);
  // exact to O((l/R)^2) on any patch; the mid-edge average errs by up to 16 % here
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(f.b[k], f.a[k] / R, 2e-3 * f.a.norm() / R) << k;
}

TEST(FemPatch, SymmetryGhostIsExactForSymmetricBending) {
  // z = A x^2 / 2 + C y^2 / 2 is symmetric about the plane x = 0; a face with an edge on x = 0
  // and the Symmetry rule there gives the exact curvature without the mirrored neighbour
  StencilPositions X;
  X[0] = {0.8, 0.3, 0};
  X[1] = {0, 1.0, 0};  // edge 0 (v1 v2) on x = 0
  X[2] = {0, -0.1, 0};
  X[3] = X[0];  // unused (ghost)
  X[4] = {0.6, -0.9, 0};
  X[5] = {1.1, 1.2, 0};
  std::array<EdgeBC, 3> bc = interior_bc();
  bc[0] = EdgeBC{EdgeRule::Symmetry, Eigen::Vector3d::UnitX()};
  const PatchWeights W = make_patch_weights(X, bc);
  const double A = 0.08, C = -0.05;
  StencilPositions x;
  for (int k = 0; k < 6; ++k) x[k] = lift(X[k], A, 0.0, C);
  const FundamentalForms f = patch_forms(x, bc, W);
  // the same face with the true mirrored neighbour
  StencilPositions y = x;
  y[3] = lift(Eigen::Vector3d(-X[0].x(), X[0].y(), 0), A, 0.0, C);
  const PatchWeights Wm = make_patch_weights(
      StencilPositions{X[0], X[1], X[2], Eigen::Vector3d(-X[0].x(), X[0].y(), 0), X[4], X[5]}, interior_bc());
  const FundamentalForms g = patch_forms(y, interior_bc(), Wm);
  EXPECT_LT((f.b - g.b).norm(), 1e-14);
  EXPECT_GT(f.b.norm(), 1e-3);
}

TEST(FemPatch, ClampGhostMakesTheEdgeNormalTheClampNormal) {
  // a clamp whose normal is tilted about the edge by angle phi: a face rotated rigidly about the
  // edge by the same angle carries no curvature; unrotated it carries the kink's curvature
  StencilPositions X;
  X[0] = {0.4, 0.9, 0};
  X[1] = {0, 0, 0};  // edge 0 (v1 v2) along x
  X[2] = {1.0, 0, 0};
  X[3] = X[0];
  X[4] = {1.2, 1.1, 0};
  X[5] = {-0.6, 0.8, 0};
  std::array<EdgeBC, 3> bc = interior_bc();
  bc[0] = EdgeBC{EdgeRule::Clamped, Eigen::Vector3d::UnitZ()};
  const PatchWeights W = make_patch_weights(X, bc);
  EXPECT_LT(patch_forms(X, bc, W).b.norm(), 1e-15);
  const double phi = 0.3;
  const Eigen::Matrix3d Rx = Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  StencilPositions x;
  for (int k = 0; k < 6; ++k) x[k] = Rx * X[k];
  std::array<EdgeBC, 3> turned = bc;
  turned[0].vec = Rx * bc[0].vec;
  EXPECT_LT(patch_forms(x, turned, W).b.norm(), 1e-14);
  EXPECT_GT(patch_forms(x, bc, W).b.norm(), 0.05);
}

TEST(FemPatch, RigidMotionLeavesTheFormsUnchanged) {
  std::array<EdgeBC, 3> bc = interior_bc();
  bc[2] = EdgeBC{EdgeRule::Free, Eigen::Vector3d::Zero()};
  const PatchWeights W = make_patch_weights(flat_stencil(), bc);
  const StencilPositions x = perturbed(flat_stencil(), 0.2, 3);
  const FundamentalForms f = patch_forms(x, bc, W);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(2.1, Eigen::Vector3d(0.3, -1, 0.5).normalized()).toRotationMatrix();
  StencilPositions y;
  for (int k = 0; k < 6; ++k) y[k] = R * x[k] + Eigen::Vector3d(5, -2, 1);
  const FundamentalForms g = patch_forms(y, bc, W);
  EXPECT_LT((f.a - g.a).norm(), 1e-13);
  EXPECT_LT((f.b - g.b).norm(), 1e-13);
}

TEST(FemPatch, ConicPatchIsRefused) {
  // six points on one circle: the quadratic interpolant is not unique
  StencilPositions X;
  const double a[6] = {0.0, 2.0, 4.0, 1.0, 3.0, 5.2};
  for (int k = 0; k < 6; ++k) X[k] = Eigen::Vector3d(std::cos(a[k]), std::sin(a[k]), 0);
  EXPECT_THROW(make_patch_weights(X, interior_bc()), std::invalid_argument);
  EXPECT_GT(patch_conditioning(flat_stencil(), interior_bc()), 1e-2);
}

TEST(FemPatch, ElementGradientAndHessianMatchFiniteDifferences) {
  const ThicknessQuadrature q = thickness_quadrature(ThicknessRule::Simpson, 5, 0.1);
  for (double sy : {std::numeric_limits<double>::infinity(), 2e-3}) {
    for (EdgeRule rule : {EdgeRule::Interior, EdgeRule::Free, EdgeRule::Clamped, EdgeRule::Symmetry}) {
      std::array<EdgeBC, 3> bc = interior_bc();
      bc[1].rule = rule;
      bc[1].vec = rule == EdgeRule::Symmetry ? Eigen::Vector3d(1, 0.3, 0).normalized() : Eigen::Vector3d::UnitZ();
      const FaceReference ref = make_face_reference(flat_stencil(), bc, Bending::QuadraticPatch);
      const J2Material mat{1.0, 0.3, sy};
      std::vector<PointState> st(5);
      if (std::isfinite(sy)) {
        const ElementResult pre = shell_element(ref, mat, q, perturbed(flat_stencil(), 0.1, 5), bc, st,
                                                EvalLevel::Value, true);
        st = pre.updated;
      }
      const StencilPositions x = perturbed(flat_stencil(), 0.08, 11);
      const ElementResult r = shell_element(ref, mat, q, x, bc, st, EvalLevel::Hessian);
      const StencilVector x0 = flatten(x);
      const double h = 1e-6;
      for (int d = 0; d < 18; ++d) {
        StencilVector xp = x0, xm = x0;
        xp[d] += h;
        xm[d] -= h;
        const ElementResult rp = shell_element(ref, mat, q, unflatten(xp), bc, st, EvalLevel::Gradient);
        const ElementResult rm = shell_element(ref, mat, q, unflatten(xm), bc, st, EvalLevel::Gradient);
        EXPECT_NEAR(r.grad[d], (rp.U - rm.U) / (2 * h), 1e-6 * r.grad.norm()) << "rule " << int(rule) << " d " << d;
        EXPECT_LT((r.hess.col(d) - (rp.grad - rm.grad) / (2 * h)).norm(), 2e-5 * r.hess.norm())
            << "rule " << int(rule) << " d " << d;
      }
    }
  }
}

TEST(FemPatch, ElementRigidModesAreInTheNullSpace) {
  const FaceReference ref = make_face_reference(flat_stencil(), interior_bc(), Bending::QuadraticPatch);
  const ThicknessQuadrature q = thickness_quadrature(ThicknessRule::Simpson, 5, 0.1);
  const J2Material mat{1.0, 0.3, std::numeric_limits<double>::infinity()};
  const std::vector<PointState> st(5);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(1.7, Eigen::Vector3d(1, 2, -0.5).normalized()).toRotationMatrix();
  StencilPositions x;
  for (int k = 0; k < 6; ++k) x[k] = R * flat_stencil()[k] + Eigen::Vector3d(3, -1, 7);
  const ElementResult r = shell_element(ref, mat, q, x, interior_bc(), st, EvalLevel::Hessian);
  EXPECT_NEAR(r.U, 0.0, 1e-24);
  EXPECT_LT(r.grad.norm(), 1e-12);
  for (int m = 0; m < 6; ++m) {
    StencilVector v;
    for (int k = 0; k < 6; ++k) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(m % 3);
      v.segment<3>(3 * k) = m < 3 ? e : Eigen::Vector3d(e.cross(x[k]));
    }
    EXPECT_LT((r.hess * v).norm(), 1e-9 * r.hess.norm() * v.norm()) << "mode " << m;
  }
}

// Irons' patch test for plate bending: on a flat mesh, the area-weighted sum of the faces'
// curvature changes under a deflection w_k of one interior node, sum_f A_f dkappa_f/dw_k, must
// vanish (a constant moment then does no work on a compactly supported deflection, and the
// discrete solution of a quadratic field is exact). The mid-edge average passes on every grid
// pattern (its hinge normal is shared by the two faces of an edge).
namespace {
// n x n skewed unit cells (node (i, j) at (i, 0.8 j + 0.1 i)), each cut along the same diagonal,
// or along alternating ones.
ShellMesh skewed_grid(int n, bool alternating) {
  ShellMesh m;
  m.X.resize(3, (n + 1) * (n + 1));
  auto id = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.X.col(id(i, j)) = Eigen::Vector3d(i, 0.8 * j + 0.1 * i, 0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if (!alternating || (i + j) % 2 == 0) {
        m.tris.push_back({a, b, c});
        m.tris.push_back({a, c, d});
      } else {
        m.tris.push_back({a, b, d});
        m.tris.push_back({b, c, d});
      }
    }
  return m;
}

double irons_patch_residual(bool alternating, Bending bending) {
  const int n = 8;
  const ShellMesh m = skewed_grid(n, alternating);
  auto id = [&](int i, int j) { return j * (n + 1) + i; };
  ShellParams p;
  p.bending = bending;
  const ShellModel model(m, p, {}, {});
  std::vector<Eigen::Vector3d> r(static_cast<std::size_t>(model.nodes()), Eigen::Vector3d::Zero());
  const Eigen::VectorXd X = model.reference_positions();
  for (int f = 0; f < model.faces(); ++f) {
    const auto bc = model.edge_bc(f, 0.0);
    const auto s = model.stencil_nodes(f);
    const FaceReference& ref = model.reference(f);
    const StencilPositions x = model.gather(f, X);
    const FundamentalFormsJetOf<1> J =
        bending == Bending::QuadraticPatch ? patch_forms_jet<1>(x, bc, ref.W) : fundamental_forms_gradient(x, bc);
    for (int k = 0; k < 6; ++k) {
      if (s[k] < 0) continue;
      const Eigen::Vector3d db(J.b[0].g[3 * k + 2], J.b[1].g[3 * k + 2], J.b[2].g[3 * k + 2]);
      r[static_cast<std::size_t>(s[k])] += ref.area * (ref.T * db);
    }
  }
  double worst = 0;
  for (int j = 2; j <= n - 2; ++j)
    for (int i = 2; i <= n - 2; ++i) worst = std::max(worst, r[static_cast<std::size_t>(id(i, j))].norm());
  return worst;
}
}  // namespace

TEST(FemPatchTest, MidEdgeAveragePassesIronsPatchTest) {
  EXPECT_LT(irons_patch_residual(false, Bending::MidEdgeAverage), 1e-12);
  EXPECT_LT(irons_patch_residual(true, Bending::MidEdgeAverage), 1e-12);
}

// The quadratic patch passes on the regular grid only (there it coincides with the mid-edge
// average); on the alternating grid the residual is O(1) (6.0 on this skewed grid, 5.7 on unit cells)
// and the plate converges to wrong limits (docs/fem.md). Disabled until the mid-side gradient is
// shared between neighbours (a larger stencil or an edge unknown): the correct value is zero.
TEST(DISABLED_FemPatchTest, QuadraticPatchPassesIronsPatchTest) {
  EXPECT_LT(irons_patch_residual(false, Bending::QuadraticPatch), 1e-12);
  EXPECT_LT(irons_patch_residual(true, Bending::QuadraticPatch), 1e-12);
}

// ---- the shared mid-side gradient (fem/bending_shared_gradient.hpp) ---------------------------

namespace {

WidePositions widen(const StencilPositions& x, unsigned seed) {
  // slots 0-5 from a stencil, 6-11 further points around it
  WidePositions w;
  for (int k = 0; k < 6; ++k) w[static_cast<std::size_t>(k)] = x[static_cast<std::size_t>(k)];
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int k = 6; k < kWideNodes; ++k) w[static_cast<std::size_t>(k)] = Eigen::Vector3d(u(rng), u(rng), 0.1 * u(rng));
  return w;
}

WideVector flatten_wide(const WidePositions& x) {
  WideVector v;
  for (int k = 0; k < kWideNodes; ++k) v.segment<3>(3 * k) = x[static_cast<std::size_t>(k)];
  return v;
}
WidePositions unflatten_wide(const WideVector& v) {
  WidePositions x;
  for (int k = 0; k < kWideNodes; ++k) x[static_cast<std::size_t>(k)] = v.segment<3>(3 * k);
  return x;
}

}  // namespace

TEST(FemSharedGradient, JetsMatchFiniteDifferencesForEveryEdgeRule) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  WideWeights W;
  for (int r = 0; r < 3; ++r)
    for (int j = 0; j < kWideNodes; ++j) W(r, j) = u(rng);
  for (EdgeRule rule : {EdgeRule::Interior, EdgeRule::Free, EdgeRule::Clamped, EdgeRule::Symmetry}) {
    std::array<EdgeBC, 3> bc = interior_bc();
    bc[1].rule = rule;
    bc[1].vec = rule == EdgeRule::Symmetry ? Eigen::Vector3d(1, 0.3, 0).normalized()
                                           : Eigen::Vector3d(0.1, -0.2, 1).normalized();
    const WidePositions x = widen(perturbed(flat_stencil(), 0.15, 7), 3);
    const auto J = shared_gradient_forms_jet<2>(x, bc, W);
    const auto G = shared_gradient_forms_jet<1>(x, bc, W);
    const FundamentalForms F = shared_gradient_forms(x, bc, W);
    const WideVector x0 = flatten_wide(x);
    const double h = 1e-6;
    for (int q = 0; q < 6; ++q) {
      const auto& j = q < 3 ? J.a[q] : J.b[q - 3];
      EXPECT_NEAR(j.v, q < 3 ? F.a[q] : F.b[q - 3], 1e-13);
      const auto& g1 = q < 3 ? G.a[q] : G.b[q - 3];
      EXPECT_LT((g1.g - j.g).norm(), 1e-13 * (1 + j.g.norm())) << "rule " << int(rule) << " q " << q;
      for (int d = 0; d < kWideDofs; ++d) {
        WideVector xp = x0, xm = x0;
        xp[d] += h;
        xm[d] -= h;
        const auto jp = shared_gradient_forms_jet<2>(unflatten_wide(xp), bc, W);
        const auto jm = shared_gradient_forms_jet<2>(unflatten_wide(xm), bc, W);
        const auto& a = q < 3 ? jp.a[q] : jp.b[q - 3];
        const auto& b = q < 3 ? jm.a[q] : jm.b[q - 3];
        EXPECT_NEAR(j.g[d], (a.v - b.v) / (2 * h), 1e-6 * (1 + j.g.norm())) << "rule " << int(rule) << " q " << q << " d " << d;
        const WideVector hd = (a.g - b.g) / (2 * h);
        EXPECT_LT((j.H.col(d) - hd).norm(), 1e-6 * (1 + hd.norm())) << "rule " << int(rule) << " q " << q;
      }
    }
  }
}

TEST(FemSharedGradient, LeastSquaresGradientIsExactForQuadratics) {
  // eight points around an edge from (0,0,0) to (1,0,0): the fitted gradient at the midpoint of a
  // quadratic field is its exact gradient; with four points the linear fit is used
  const std::vector<Eigen::Vector3d> P = {{0, 0, 0}, {1, 0, 0}, {0.4, 0.8, 0}, {0.6, -0.9, 0},
                                          {1.3, 0.7, 0}, {-0.5, 0.6, 0}, {1.2, -0.8, 0}, {-0.4, -0.7, 0}};
  auto q = [](const Eigen::Vector3d& p) { return 0.3 + 0.2 * p.x() - 0.5 * p.y() + 0.7 * p.x() * p.x() - 0.4 * p.x() * p.y() + 0.9 * p.y() * p.y(); };
  std::vector<double> wt, wm;
  const Eigen::Vector3d M(0.5, 0, 0), tau = Eigen::Vector3d::UnitX(), mu = Eigen::Vector3d::UnitY();
  EXPECT_TRUE(edge_gradient_weights(P, M, tau, mu, 1.0, wt, wm));
  double gt = 0, gm = 0;
  for (std::size_t j = 0; j < P.size(); ++j) {
    gt += wt[j] * q(P[j]);
    gm += wm[j] * q(P[j]);
  }
  EXPECT_NEAR(gt, 0.2 + 2 * 0.7 * 0.5, 1e-12);
  EXPECT_NEAR(gm, -0.5 - 0.4 * 0.5, 1e-12);
  const std::vector<Eigen::Vector3d> few(P.begin(), P.begin() + 4);
  EXPECT_FALSE(edge_gradient_weights(few, M, tau, mu, 1.0, wt, wm));
  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  EXPECT_THROW(edge_gradient_weights(line, M, tau, mu, 1.0, wt, wm), std::invalid_argument);
}

TEST(FemPatchTest, SharedGradientPassesIronsPatchTestOnEveryGrid) {
  EXPECT_LT(irons_patch_residual(false, Bending::SharedGradient), 1e-12);
  EXPECT_LT(irons_patch_residual(true, Bending::SharedGradient), 1e-12);
}

TEST(FemSharedGradient, ExactForAQuadraticDeflectionOnAnAlternatingGrid) {
  // every interior face of a skewed alternating grid lifted by z = (A x^2 + 2 B x y + C y^2) / 2
  // carries the exact curvature change (the consistency the mid-edge average lacks there)
  const int n = 8;
  const ShellMesh m = skewed_grid(n, true);
  for (Bending bending : {Bending::SharedGradient, Bending::MidEdgeAverage}) {
    ShellParams p;
    p.bending = bending;
    const ShellModel model(m, p, {}, {});
    Eigen::VectorXd x = model.reference_positions();
    const double A = 2e-3, B = -1e-3, C = 3e-3;
    for (int v = 0; v < model.nodes(); ++v) {
      const double X = x[3 * v], Y = x[3 * v + 1];
      x[3 * v + 2] = 0.5 * (A * X * X + 2 * B * X * Y + C * Y * Y);
    }
    double worst = 0;
    for (int f = 0; f < model.faces(); ++f) {
      const auto& t = model.face(f);
      bool interior = true;  // faces two rings away from the boundary
      for (int v : t) {
        const int i = v % (n + 1), j = v / (n + 1);
        interior = interior && i >= 2 && i <= n - 2 && j >= 2 && j <= n - 2;
      }
      if (!interior) continue;
      const FaceValue fv = model.face_value(f, x, 0.0, p.material);
      // kappa = -(z_xx, z_yy, 2 z_xy) to first order in the small slopes (b = -x_,ab . t, t up)
      worst = std::max(worst, (fv.kappa + Eigen::Vector3d(A, C, 2 * B)).norm() / std::hypot(A, C));
    }
    if (bending == Bending::SharedGradient)
      EXPECT_LT(worst, 5e-3) << "relative curvature error";  // second order in the slopes (~1e-2 here)
    else
      EXPECT_GT(worst, 0.05);  // the mid-edge average on this grid
  }
}

TEST(FemSharedGradient, ElementGradientAndHessianMatchFiniteDifferences) {
  // a face of a small mesh with a clamped edge, elastic and after plastic flow
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  WideWeights W;
  for (int r = 0; r < 3; ++r)
    for (int j = 0; j < kWideNodes; ++j) W(r, j) = 0.3 * u(rng);
  std::array<EdgeBC, 3> bc = interior_bc();
  bc[2] = EdgeBC{EdgeRule::Clamped, Eigen::Vector3d::UnitZ()};
  const WidePositions X = widen(flat_stencil(), 2);
  const FaceReference ref = make_wide_face_reference(X, bc, W);
  const ThicknessQuadrature q = thickness_quadrature(ThicknessRule::Simpson, 5, 0.1);
  for (double sy : {std::numeric_limits<double>::infinity(), 2e-3}) {
    const J2Material mat{1.0, 0.3, sy};
    std::vector<PointState> st(5);
    WidePositions pre = X;
    for (auto& p : pre) p += 0.05 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    if (std::isfinite(sy)) st = wide_shell_element(ref, W, mat, q, pre, bc, st, EvalLevel::Value, true).updated;
    WidePositions x = X;
    for (auto& p : x) p += 0.04 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const WideElementResult r = wide_shell_element(ref, W, mat, q, x, bc, st, EvalLevel::Hessian);
    const WideVector x0 = flatten_wide(x);
    const double h = 1e-6;
    for_each_central_pair(x0, h, [&](int d, const WideVector& xp, const WideVector& xm) {
      const WideElementResult rp = wide_shell_element(ref, W, mat, q, unflatten_wide(xp), bc, st, EvalLevel::Gradient);
      const WideElementResult rm = wide_shell_element(ref, W, mat, q, unflatten_wide(xm), bc, st, EvalLevel::Gradient);
      EXPECT_NEAR(r.grad[d], (rp.U - rm.U) / (2 * h), 1e-6 * r.grad.norm()) << "d " << d;
      EXPECT_LT((r.hess.col(d) - (rp.grad - rm.grad) / (2 * h)).norm(), 2e-5 * r.hess.norm()) << "d " << d;
    });
  }
}
