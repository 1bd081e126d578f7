// Element-level checks of the shell kernels: jets, fundamental forms, J2 return map and tangent,
// section integration, element gradient/Hessian against central finite differences at random
// deformed states (elastic and after plastic flow), zero energy under large rigid rotation,
// membrane and bending patch tests.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <random>

#include "fem/jet.hpp"
#include "fem/material.hpp"
#include "fem/midedge_hessian.hpp"
#include "fem/shell_element.hpp"
#include "fem/shell_geometry.hpp"
#include "stencil_helpers.hpp"

using namespace tearlab::fem;
using namespace tearlab::fem::testing;

namespace {

}  // namespace

TEST(FemJet, FundamentalFormsMatchFiniteDifferences) {
  for (EdgeRule rule : {EdgeRule::Interior, EdgeRule::Free, EdgeRule::Clamped, EdgeRule::Symmetry}) {
    std::array<EdgeBC, 3> bc = interior_bc();
    bc[1].rule = rule;
    bc[1].vec = rule == EdgeRule::Symmetry ? Eigen::Vector3d(1, 0.3, 0).normalized()
                                           : Eigen::Vector3d(0.1, -0.2, 1).normalized();
    const StencilPositions x = perturbed(flat_stencil(), 0.15, 7);
    const FundamentalFormsJet J = fundamental_forms_jet(x, bc);
    const FundamentalFormsGradient G = fundamental_forms_gradient(x, bc);
    const FundamentalForms F = fundamental_forms(x, bc);
    const StencilVector x0 = flatten(x);
    const double h = 1e-6;
    for (int q = 0; q < 6; ++q) {
      const ScalarJet<18>& j = q < 3 ? J.a[q] : J.b[q - 3];
      EXPECT_NEAR(j.v, q < 3 ? F.a[q] : F.b[q - 3], 1e-14);
      // the first-order jets (residual evaluation) give the same value and gradient
      const ScalarJet<18, 1>& g1 = q < 3 ? G.a[q] : G.b[q - 3];
      EXPECT_NEAR(g1.v, j.v, 1e-15 * (1 + std::abs(j.v)));
      EXPECT_LT((g1.g - j.g).norm(), 1e-14 * (1 + j.g.norm())) << "rule " << int(rule) << " q " << q;
      for (int d = 0; d < 18; ++d) {
        StencilVector xp = x0, xm = x0;
        xp[d] += h;
        xm[d] -= h;
        const FundamentalFormsJet jp = fundamental_forms_jet(unflatten(xp), bc),
                                  jm = fundamental_forms_jet(unflatten(xm), bc);
        const ScalarJet<18>& a = q < 3 ? jp.a[q] : jp.b[q - 3];
        const ScalarJet<18>& b = q < 3 ? jm.a[q] : jm.b[q - 3];
        EXPECT_NEAR(j.g[d], (a.v - b.v) / (2 * h), 1e-7) << "rule " << int(rule) << " q " << q << " d " << d;
        const StencilVector hd = (a.g - b.g) / (2 * h);
        EXPECT_LT((j.H.col(d) - hd).norm(), 1e-6 * (1 + hd.norm())) << "rule " << int(rule) << " q " << q;
      }
    }
  }
}

// The closed-form contraction of the mid-edge forms' Hessians (fem/midedge_hessian.hpp) against
// the second-order jets (themselves checked against finite differences above) and against central
// differences of its own gradients, for every edge rule, on a bent stencil and on one turned by a
// large rotation.
TEST(FemMidEdgeHessian, ContractedHessianMatchesTheJetsAndFiniteDifferences) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uw(-1.0, 1.0);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(2.1, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  for (EdgeRule rule : {EdgeRule::Interior, EdgeRule::Free, EdgeRule::Clamped, EdgeRule::Symmetry}) {
    for (int variant = 0; variant < 2; ++variant) {
      std::array<EdgeBC, 3> bc = interior_bc();
      bc[variant == 0 ? 1 : 2].rule = rule;
      bc[variant == 0 ? 1 : 2].vec = rule == EdgeRule::Symmetry ? Eigen::Vector3d(1, 0.3, 0).normalized()
                                                                : Eigen::Vector3d(0.1, -0.2, 1).normalized();
      if (variant == 1) bc[0].rule = EdgeRule::Free;
      StencilPositions x = perturbed(flat_stencil(), 0.15, 7 + variant);
      if (variant == 1)
        for (auto& p : x) p = R * p;
      const MidEdgeFormsDerivatives d(x, bc);
      const FundamentalFormsJet J = fundamental_forms_jet(x, bc);
      const Eigen::Vector3d wa(uw(rng), uw(rng), uw(rng)), wb(uw(rng), uw(rng), uw(rng));
      StencilMatrix Hj = StencilMatrix::Zero();
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(d.a[k], J.a[k].v, 1e-14 * (1 + std::abs(J.a[k].v)));
        EXPECT_NEAR(d.b[k], J.b[k].v, 1e-14 * (1 + std::abs(J.b[k].v)));
        EXPECT_LT((d.Ja.row(k).transpose() - J.a[k].g).norm(), 1e-14 * (1 + J.a[k].g.norm()));
        EXPECT_LT((d.Jb.row(k).transpose() - J.b[k].g).norm(), 1e-13 * (1 + J.b[k].g.norm()))
            << "rule " << int(rule) << " k " << k;
        Hj += wa[k] * J.a[k].H + wb[k] * J.b[k].H;
      }
      const StencilMatrix H = d.contracted_hessian(wa, wb);
      EXPECT_LT((H - Hj).norm(), 1e-12 * (1 + Hj.norm())) << "rule " << int(rule) << " variant " << variant;
      // central differences of the contracted gradient wa . Ja + wb . Jb
      const StencilVector x0 = flatten(x);
      const double h = 1e-6;
      for_each_central_pair(x0, h, [&](int c, const StencilVector& xp, const StencilVector& xm) {
        const MidEdgeFormsDerivatives dp(unflatten(xp), bc), dm(unflatten(xm), bc);
        const StencilVector fd = ((dp.Ja.transpose() * wa + dp.Jb.transpose() * wb) -
                                  (dm.Ja.transpose() * wa + dm.Jb.transpose() * wb)) /
                                 (2 * h);
        EXPECT_LT((H.col(c) - fd).norm(), 1e-6 * (1 + fd.norm())) << "rule " << int(rule) << " dof " << c;
      });
    }
  }
}

// The regular patch: an equilateral face and its three mirror images (each neighbour point-symmetric
// to the face about the shared edge's midpoint), where the mid-edge normals are exact to O(h^2).
StencilPositions regular_stencil() {
  const double s3 = std::sqrt(3.0) / 2;
  StencilPositions x;
  x[0] = {0, 0, 0};
  x[1] = {1, 0, 0};
  x[2] = {0.5, s3, 0};
  x[3] = {1.5, s3, 0};
  x[4] = {-0.5, s3, 0};
  x[5] = {0.5, -s3, 0};
  return x;
}

TEST(FemGeometry, SphereCapGivesMetricOverRadius) {
  // all six nodes on a sphere of radius R: b = a / R (outward normal) on the regular patch
  const double R = 50.0;
  auto on_sphere = [&](double u, double v) {
    const Eigen::Vector3d d(u, v, R);
    return Eigen::Vector3d(R * d.normalized() - Eigen::Vector3d(0, 0, R));
  };
  StencilPositions f = regular_stencil();
  for (auto& p : f) p = on_sphere(p.x(), p.y());
  const FundamentalForms F = fundamental_forms(f, interior_bc());
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(F.b[k], F.a[k] / R, 2e-3 * F.a.norm() / R) << k;
  // on a distorted patch (flat_stencil) the mid-edge average is not consistent: measured
  // deviations up to 16 % of |a|/R (documented in docs/fem.md); asserted as a bound so that a
  // change of the discretisation shows up here
  StencilPositions g = flat_stencil();
  for (auto& p : g) p = on_sphere(p.x(), p.y());
  const FundamentalForms G = fundamental_forms(g, interior_bc());
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(G.b[k], G.a[k] / R, 0.2 * G.a.norm() / R) << k;
}

TEST(FemMaterial, ReturnMapStaysOnYieldSurfaceAndTangentIsConsistent) {
  J2Material m{1.0, 0.3, 0.01};
  const PointState s0;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (int trial = 0; trial < 20; ++trial) {
    const Voigt eps(u(rng), u(rng), u(rng));
    const PointResponse r = j2_point(m, eps, s0);
    const double seq2 = r.sigma[0] * r.sigma[0] - r.sigma[0] * r.sigma[1] + r.sigma[1] * r.sigma[1] +
                        3 * r.sigma[2] * r.sigma[2];
    EXPECT_LE(std::sqrt(seq2), m.sigma_y * (1 + 1e-10));
    if (r.plastic) {
      EXPECT_NEAR(std::sqrt(seq2), m.sigma_y, 1e-10);
    }
    EXPECT_GE(r.dissipation, -1e-16);
    // gradient of W is sigma, derivative of sigma is the tangent
    const double h = 1e-7;
    for (int d = 0; d < 3; ++d) {
      Voigt ep = eps, em = eps;
      ep[d] += h;
      em[d] -= h;
      const PointResponse rp = j2_point(m, ep, s0), rm = j2_point(m, em, s0);
      EXPECT_NEAR(r.sigma[d], (rp.W - rm.W) / (2 * h), 1e-8);
      EXPECT_LT((r.tangent.col(d) - (rp.sigma - rm.sigma) / (2 * h)).norm(), 1e-5 * r.tangent.norm());
    }
  }
}

TEST(FemMaterial, UniaxialStressYieldsAtSigmaY) {
  J2Material m{2.0, 0.25, 0.02};
  // uniaxial stress path: eps11 = e, eps22 chosen so that sigma22 = 0 (elastic: -nu e)
  const PointResponse r = j2_point(m, Voigt(0.005, -0.25 * 0.005, 0), PointState{});
  EXPECT_FALSE(r.plastic);
  EXPECT_NEAR(r.sigma[0], 0.01, 1e-14);
  const PointResponse r2 = j2_point(m, Voigt(0.05, -0.025, 0), PointState{});
  EXPECT_TRUE(r2.plastic);
}

TEST(FemMaterial, ThicknessRulesIntegrateBendingAndPlasticMoment) {
  const double h = 0.7;
  for (int n : {5, 9, 13}) {  // n - 1 divisible by 4: the kink of |z| at z = 0 is a panel end
    const ThicknessQuadrature q = thickness_quadrature(ThicknessRule::Simpson, n, h);
    double w = 0, z2 = 0, za = 0;
    for (std::size_t k = 0; k < q.z.size(); ++k) {
      w += q.w[k];
      z2 += q.w[k] * q.z[k] * q.z[k];
      za += q.w[k] * std::abs(q.z[k]);
    }
    EXPECT_NEAR(w, h, 1e-14);
    EXPECT_NEAR(z2, h * h * h / 12, 1e-14);
    EXPECT_NEAR(za, h * h / 4, 1e-14);  // M_p = sigma_y h^2 / 4 exactly
  }
  const ThicknessQuadrature g = thickness_quadrature(ThicknessRule::Gauss, 5, 2.0);
  double za = 0, z2 = 0;
  for (std::size_t k = 0; k < g.z.size(); ++k) {
    za += g.w[k] * std::abs(g.z[k]);
    z2 += g.w[k] * g.z[k] * g.z[k];
  }
  EXPECT_NEAR(z2, 8.0 / 12, 1e-13);
  EXPECT_NEAR(za, 0.944852, 1e-5);  // 5.5 % low
  EXPECT_THROW(thickness_quadrature(ThicknessRule::Simpson, 4, 1.0), std::invalid_argument);
}

namespace {
struct ElementCase {
  FaceReference ref;
  J2Material mat;
  ThicknessQuadrature q;
  std::array<EdgeBC, 3> bc;
  std::vector<PointState> st;
};
ElementCase make_case(double sigma_y, EdgeRule rule1) {
  ElementCase c;
  c.bc = interior_bc();
  c.bc[1].rule = rule1;
  c.bc[1].vec = Eigen::Vector3d::UnitZ();
  c.ref = make_face_reference(flat_stencil(), c.bc);
  c.mat = J2Material{1.0, 0.3, sigma_y};
  c.q = thickness_quadrature(ThicknessRule::Simpson, 5, 0.1);
  c.st.assign(5, PointState{});
  return c;
}
}  // namespace

TEST(FemElement, GradientAndHessianMatchFiniteDifferences) {
  for (double sy : {std::numeric_limits<double>::infinity(), 2e-3}) {
    for (EdgeRule rule : {EdgeRule::Interior, EdgeRule::Free, EdgeRule::Clamped}) {
      ElementCase c = make_case(sy, rule);
      const StencilPositions x = perturbed(flat_stencil(), 0.08, 11);
      if (std::isfinite(sy)) {
        // plastic flow first: commit a state from another deformed shape, then test about x
        const ElementResult pre = shell_element(c.ref, c.mat, c.q, perturbed(flat_stencil(), 0.1, 5), c.bc, c.st,
                                                EvalLevel::Value, true);
        double eqp = 0;
        for (const auto& s : pre.updated) eqp = std::max(eqp, s.eq_plastic);
        EXPECT_GT(eqp, 0.0) << "the pre-deformation must yield";
        c.st = pre.updated;
      }
      const ElementResult r = shell_element(c.ref, c.mat, c.q, x, c.bc, c.st, EvalLevel::Hessian);
      const StencilVector x0 = flatten(x);
      const double h = 1e-6;
      double gscale = r.grad.norm(), hscale = r.hess.norm();
      for (int d = 0; d < 18; ++d) {
        StencilVector xp = x0, xm = x0;
        xp[d] += h;
        xm[d] -= h;
        const ElementResult rp = shell_element(c.ref, c.mat, c.q, unflatten(xp), c.bc, c.st, EvalLevel::Gradient);
        const ElementResult rm = shell_element(c.ref, c.mat, c.q, unflatten(xm), c.bc, c.st, EvalLevel::Gradient);
        EXPECT_NEAR(r.grad[d], (rp.U - rm.U) / (2 * h), 1e-6 * gscale) << "d " << d;
        // with plasticity the tangent jumps where a point crosses the yield surface; the chosen
        // states are away from it (checked by the tolerance holding)
        EXPECT_LT((r.hess.col(d) - (rp.grad - rm.grad) / (2 * h)).norm(), 2e-5 * hscale) << "d " << d;
      }
      EXPECT_LT((r.hess - r.hess.transpose()).norm(), 1e-12 * hscale);
    }
  }
}

TEST(FemElement, LargeRigidRotationCarriesNoEnergy) {
  ElementCase c = make_case(std::numeric_limits<double>::infinity(), EdgeRule::Interior);
  const StencilPositions X = flat_stencil();
  for (double ang : {0.3, 1.7, 3.0}) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(ang, Eigen::Vector3d(1, 2, -0.5).normalized()).toRotationMatrix();
    StencilPositions x;
    for (int k = 0; k < 6; ++k) x[k] = R * X[k] + Eigen::Vector3d(3, -1, 7);
    const ElementResult r = shell_element(c.ref, c.mat, c.q, x, c.bc, c.st, EvalLevel::Hessian);
    EXPECT_NEAR(r.U, 0.0, 1e-24);
    EXPECT_LT(r.grad.norm(), 1e-12);
    // the six rigid modes are in the Hessian's null space
    for (int m = 0; m < 6; ++m) {
      StencilVector v;
      for (int k = 0; k < 6; ++k) {
        const Eigen::Vector3d e = Eigen::Vector3d::Unit(m % 3);
        v.segment<3>(3 * k) = m < 3 ? e : Eigen::Vector3d(e.cross(x[k]));
      }
      EXPECT_LT((r.hess * v).norm(), 1e-9 * r.hess.norm() * v.norm()) << "mode " << m;
    }
  }
}

TEST(FemElement, MembranePatchTestUniformStretch) {
  // a uniform in-plane strain F = [[1+a, g], [0, 1+b]] of the whole patch: the exact
  // Green–Lagrange strain, zero curvature
  ElementCase c = make_case(std::numeric_limits<double>::infinity(), EdgeRule::Interior);
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F(0, 0) = 1.1;
  F(0, 1) = 0.05;
  F(1, 1) = 0.93;
  StencilPositions x;
  for (int k = 0; k < 6; ++k) x[k] = F * flat_stencil()[k];
  const ElementResult r = shell_element(c.ref, c.mat, c.q, x, c.bc, c.st, EvalLevel::Value);
  const Eigen::Matrix2d C = F.topLeftCorner<2, 2>().transpose() * F.topLeftCorner<2, 2>();
  const Eigen::Matrix2d E = 0.5 * (C - Eigen::Matrix2d::Identity());
  EXPECT_NEAR(r.eps_m[0], E(0, 0), 1e-14);
  EXPECT_NEAR(r.eps_m[1], E(1, 1), 1e-14);
  EXPECT_NEAR(r.eps_m[2], 2 * E(0, 1), 1e-14);
  EXPECT_LT(r.kappa.norm(), 1e-14);
}

TEST(FemElement, CylindricalBendingPatchGivesCurvature) {
  // wrap the regular patch onto cylinders of radius R with axes at several in-plane angles: the
  // exact curvature change and the bending energy density
  const double R = 40.0;
  std::array<EdgeBC, 3> bc = interior_bc();
  const FaceReference ref = make_face_reference(regular_stencil(), bc);
  const J2Material mat{1.0, 0.3, std::numeric_limits<double>::infinity()};
  const ThicknessQuadrature q = thickness_quadrature(ThicknessRule::Simpson, 5, 0.1);
  const std::vector<PointState> st(5);
  for (double ang : {0.0, 0.5, 1.0}) {
    // cylinder axis in the plane at angle ang + pi/2 from x: kappa = (c^2, s^2, 2 c s) / R
    const double c = std::cos(ang), s = std::sin(ang);
    StencilPositions x;
    for (int k = 0; k < 6; ++k) {
      const Eigen::Vector3d p = regular_stencil()[k];
      const double u = c * p.x() + s * p.y(), v = -s * p.x() + c * p.y();
      const double th = u / R;
      const double uu = R * std::sin(th);
      x[k] = Eigen::Vector3d(c * uu - s * v, s * uu + c * v, R * std::cos(th) - R);
    }
    const ElementResult r = shell_element(ref, mat, q, x, bc, st, EvalLevel::Value);
    EXPECT_NEAR(r.kappa[0], c * c / R, 2e-3 / R) << ang;
    EXPECT_NEAR(r.kappa[1], s * s / R, 2e-3 / R) << ang;
    EXPECT_NEAR(r.kappa[2], 2 * c * s / R, 4e-3 / R) << ang;
    // bending energy density D kappa^2 / 2 per area, D = E h^3 / (12 (1 - nu^2)) (a single
    // curvature, kappa_yy = 0 in the bending frame: W = D/2 (k1^2) for uniaxial curvature)
    const double D = 1.0 * std::pow(0.1, 3) / (12 * (1 - 0.09));
    EXPECT_NEAR(r.U / ref.area, 0.5 * D / (R * R), 0.01 * 0.5 * D / (R * R)) << ang;
  }
}

// The edge rotation of fem/shell_geometry.hpp, the work conjugate of an edge moment: its jet against
// central differences of the value-only function at a random deformed face with a committed normal
// 0.7 rad away and a committed angle; value equal to the value-only function.
TEST(FemEdgeMoment, RotationJetMatchesFiniteDifferences) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  std::array<Eigen::Vector3d, 3> x = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.3, 0.8, 0)};
  for (auto& p : x) p += Eigen::Vector3d(u(rng), u(rng), u(rng));
  const Eigen::Vector3d n_c = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 0.2, -0.1).normalized()) *
                              (x[1] - x[0]).cross(x[2] - x[0]).normalized();
  const double theta_c = 1.3;
  const ScalarJet<9> j = edge_rotation_jet(x, n_c, theta_c);
  EXPECT_NEAR(j.v, edge_rotation(x, n_c, theta_c), 1e-15);
  EXPECT_GT(std::abs(j.v - theta_c), 0.3);  // the state is away from the committed one
  auto moved = [&](int d, double e) {
    std::array<Eigen::Vector3d, 3> y = x;
    y[d / 3][d % 3] += e;
    return y;
  };
  const double h = 1e-6;
  for (int d = 0; d < 9; ++d) {
    const double fd = (edge_rotation(moved(d, h), n_c, theta_c) - edge_rotation(moved(d, -h), n_c, theta_c)) / (2 * h);
    EXPECT_NEAR(j.g[d], fd, 1e-8) << "d " << d;
    const Eigen::Matrix<double, 9, 1> hd =
        (edge_rotation_jet(moved(d, h), n_c, theta_c).g - edge_rotation_jet(moved(d, -h), n_c, theta_c).g) / (2 * h);
    EXPECT_LT((j.H.col(d) - hd).norm(), 1e-6 * (1 + hd.norm())) << "d " << d;
  }
  EXPECT_LT((j.H - j.H.transpose()).norm(), 1e-12 * j.H.norm());
}

// Turning the face about its edge by alpha gives theta = alpha (positive when the outward direction
// t x n turns towards n); committed step by step, the angle accumulates past 180 degrees (the full
// circle of a rolled-up strip and beyond). The moment follows the edge: a rigid motion of the face
// and its committed normal together leaves theta unchanged, and at a turned state the gradient is zero
// along rigid translations and along the in-plane spin about the face normal.
TEST(FemEdgeMoment, RotationAboutTheEdgeAccumulatesPastHalfATurnAndFollowsTheEdge) {
  const std::array<Eigen::Vector3d, 3> x0 = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0),
                                             Eigen::Vector3d(0.3, 0.8, 0)};
  const Eigen::Vector3d n0 = Eigen::Vector3d::UnitZ(), t = Eigen::Vector3d::UnitX();
  auto turned = [&](double alpha) {  // about -t through a
    std::array<Eigen::Vector3d, 3> y;
    for (int k = 0; k < 3; ++k) y[k] = Eigen::AngleAxisd(alpha, -t) * x0[k];
    return y;
  };
  EXPECT_NEAR(edge_rotation(turned(0.4), n0, 0.0), 0.4, 1e-14);
  EXPECT_NEAR(edge_rotation(turned(-0.4), n0, 0.0), -0.4, 1e-14);
  // outward point (0.5, -1, 0) turned by +0.4 rises to +z: the edge curls towards n
  EXPECT_GT((Eigen::AngleAxisd(0.4, -t) * Eigen::Vector3d(0.5, -1, 0)).z(), 0.0);
  Eigen::Vector3d n_c = n0;
  double theta_c = 0.0;
  const double step = 50.0 * M_PI / 180.0;
  for (int k = 1; k <= 8; ++k) {  // 400 degrees in 8 steps
    const std::array<Eigen::Vector3d, 3> y = turned(k * step);
    theta_c = edge_rotation(y, n_c, theta_c);
    n_c = (y[1] - y[0]).cross(y[2] - y[0]).normalized();
    EXPECT_NEAR(theta_c, k * step, 1e-13) << "step " << k;
  }
  // rigid motion of the face and its committed normal
  const Eigen::Matrix3d R = Eigen::AngleAxisd(2.1, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  const Eigen::Vector3d c(3, -2, 5);
  const std::array<Eigen::Vector3d, 3> y = turned(0.9);
  std::array<Eigen::Vector3d, 3> z;
  for (int k = 0; k < 3; ++k) z[k] = R * y[k] + c;
  EXPECT_NEAR(edge_rotation(z, R * n0, 0.2), 0.9 + 0.2, 1e-13);
  const ScalarJet<9> j = edge_rotation_jet(z, R * n0, 0.2);
  Eigen::Matrix<double, 9, 1> trans, spin, about;
  const Eigen::Vector3d nz = (z[1] - z[0]).cross(z[2] - z[0]).normalized(), tz = (z[1] - z[0]).normalized();
  for (int k = 0; k < 3; ++k) {
    trans.segment<3>(3 * k) = Eigen::Vector3d(1, 2, 3);
    spin.segment<3>(3 * k) = nz.cross(z[k] - z[0]);
    about.segment<3>(3 * k) = (-tz).cross(z[k] - z[0]);
  }
  EXPECT_LT(std::abs(j.g.dot(trans)), 1e-12 * j.g.norm() * trans.norm());
  EXPECT_LT(std::abs(j.g.dot(spin)), 1e-12 * j.g.norm() * spin.norm());
  EXPECT_NEAR(j.g.dot(about), 1.0, 1e-12);  // the turn about -t: d theta / d alpha = 1
}
