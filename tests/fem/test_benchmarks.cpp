// Shell benchmarks with published or closed-form references (see docs/fem.md for the table of
// measured values):
//  - cantilever strip rolled up into a closed circle by a prescribed end rotation (analytic:
//    Sze, Liu & Lo, Finite Elem. Anal. Des. 40, 1551 (2004), problem (ii));
//  - the same roll-up under the end moment M = 2 pi EI/L of Sze et al.'s problem (ii) (an edge moment);
//  - cantilever under end shear force (Sze, Liu & Lo 2004, problem (i): W = 6.698, -U = 3.286 at
//    P = 4, L = 10, b = 1, h = 0.1, E = 1.2e6, nu = 0);
//  - the plastic hinge of a cantilever strip: collapse load P_c = M_p b / L, M_p = sigma_y h^2/4;
//  - Newton's quadratic convergence on a smooth nonlinear step;
//  - PETSc's -snes_test_jacobian on the assembled Hessian.
#include <gtest/gtest.h>

#include <petscsys.h>

#include <algorithm>
#include <cmath>


#include "fem/shell_solver.hpp"
#include "strip_mesh.hpp"

using namespace tearlab::fem;
using tearlab::fem::testing::strip_mesh;

namespace {
constexpr double kPi = 3.14159265358979323846;

ShellSolverOptions quiet_options() {
  ShellSolverOptions o;
  o.newton.atol = 1e-9;
  o.newton.rtol = 1e-10;
  return o;
}

// Sze, Liu & Lo (2004) problem (i): L = 10, b = 1, h = 0.1, E = 1.2e6, nu = 0, clamped at x = 0,
// the end shear P (4 in the paper) along z on the group x1; the cells x 2 strip (40 x 2 here).
ShellModel sze_end_shear_cantilever(int cells = 40, double P = 4.0) {
  ShellParams p;
  p.material = J2Material{1.2e6, 0.0, std::numeric_limits<double>::infinity()};
  p.thickness = 0.1;
  std::vector<Support> sup{{"x0", SupportKind::Clamped, {}, 0.0}};
  std::vector<Load> loads{{LoadKind::PointForce, "x1", Eigen::Vector3d(0, 0, P), 0.0}};
  return ShellModel(strip_mesh(10.0, 1.0, cells, 2), p, sup, loads);
}

// Index of the first of a step's residuals below `bound` (res.size() if none).
std::size_t first_below(const std::vector<double>& res, double bound, std::size_t from = 0) {
  std::size_t k = from;
  while (k < res.size() && !(res[k] < bound)) ++k;
  return k;
}

// mean of a DOF component over a node group
double group_mean(const ShellModel& m, const Eigen::VectorXd& x, const std::string& g, int c) {
  double s = 0;
  for (int v : m.mesh().groups.at(g)) s += x[3 * v + c] - m.mesh().X(c, v);
  return s / m.mesh().groups.at(g).size();
}

}  // namespace

TEST(FemBenchmark, CantileverRollsUpIntoACircleUnderEndRotation) {
  const double L = 12, b = 1, h = 0.1, E = 1.2e6;
  ShellParams p;
  p.material = J2Material{E, 0.0, std::numeric_limits<double>::infinity()};
  p.thickness = h;
  std::vector<Support> sup{{"x0", SupportKind::Clamped, {}, 0.0},
                           {"x1", SupportKind::Rotation, Eigen::Vector3d(0, -1, 0), 2 * kPi}};
  ShellModel model(strip_mesh(L, b, 48, 2), p, sup, {});
  ShellSolver solver(model, quiet_options());
  for (double lam : {0.25, 0.5, 0.75, 1.0}) {
    const StepReport r = solver.advance(lam, 0.02);
    ASSERT_TRUE(r.converged) << r.message;
    const double a = 2 * kPi * lam;
    const double ux = group_mean(model, solver.x(), "x1", 0), uz = group_mean(model, solver.x(), "x1", 2);
    const double ux_ref = L * (std::sin(a) / a - 1), uz_ref = L * (1 - std::cos(a)) / a;
    RecordProperty("lambda_" + std::to_string(lam), std::to_string(ux) + " " + std::to_string(uz));
    std::printf("roll-up lambda %.2f: u_x %.5f (analytic %.5f), u_z %.5f (analytic %.5f)\n", lam, ux, ux_ref, uz,
                uz_ref);
    EXPECT_NEAR(ux, ux_ref, 0.01 * L) << lam;
    EXPECT_NEAR(uz, uz_ref, 0.01 * L) << lam;
    // bending energy of the uniform curvature a/L: 1/2 EI (a/L)^2 L, EI = E b h^3/12
    const double U_ref = 0.5 * E * b * h * h * h / 12 * a * a / L;
    EXPECT_NEAR(solver.energy().elastic, U_ref, 0.01 * U_ref) << lam;
  }
}

// Sze, Liu & Lo (2004) problem (ii) as posed there: the end moment (here L = 12, M_max = 2 pi EI/L,
// LoadKind::EdgeMoment on the edge x = L, m = M/b per length) rolls the strip into a circle; the
// tip follows the pure-bending arc of angle phi = lambda M L/EI, and the work of the moment,
// lambda M dphi integrated, equals the bending energy 1/2 EI phi^2/L.
TEST(FemBenchmark, CantileverRollsUpIntoACircleUnderEndMoment) {
  const double L = 12, b = 1, h = 0.1, E = 1.2e6;
  const double EI = E * b * h * h * h / 12, M = 2 * kPi * EI / L;
  ShellParams p;
  p.material = J2Material{E, 0.0, std::numeric_limits<double>::infinity()};
  p.thickness = h;
  std::vector<Support> sup{{"x0", SupportKind::Clamped, {}, 0.0}};
  std::vector<Load> loads{{LoadKind::EdgeMoment, "x1", Eigen::Vector3d::Zero(), M / b}};
  // 4 cells across: on 48 x 2 the tip's sideways drift ends the load stepping at lambda = 0.975
  ShellModel model(strip_mesh(L, b, 48, 4), p, sup, loads);
  ShellSolverOptions o = quiet_options();
  o.newton.atol = 1e-9 * M / (L / 48);
  ShellSolver solver(model, o);
  int its = 0;
  for (int k = 1; k <= 20; ++k) {
    const double lam = 0.05 * k;
    const StepReport r = solver.advance(lam, 0.05);
    ASSERT_TRUE(r.converged) << r.message;
    its += r.newton_iterations;
    if (k % 5) continue;
    const double a = 2 * kPi * lam;
    const double ux = group_mean(model, solver.x(), "x1", 0), uz = group_mean(model, solver.x(), "x1", 2);
    const double ux_ref = L * (std::sin(a) / a - 1), uz_ref = L * (1 - std::cos(a)) / a;
    const double U_ref = 0.5 * EI * a * a / L;
    std::printf("end moment lambda %.2f: u_x %.5f (analytic %.5f), u_z %.5f (analytic %.5f), U/U_ref %.5f, "
                "W_ext/U %.6f, Newton %d so far\n",
                lam, ux, ux_ref, uz, uz_ref, solver.energy().elastic / U_ref,
                solver.energy().external_work / solver.energy().elastic, its);
    EXPECT_NEAR(ux, ux_ref, 0.01 * L) << lam;
    EXPECT_NEAR(uz, uz_ref, 0.01 * L) << lam;
    EXPECT_NEAR(solver.energy().elastic, U_ref, 0.02 * U_ref) << lam;
    // measured 5.0e-4 U at lambda = 1 (the moment is not exactly conservative, docs/fem.md)
    EXPECT_NEAR(solver.energy().external_work, solver.energy().elastic, 1e-3 * U_ref) << lam;
    // the tip edge's accumulated rotation is the arc angle
    for (const MomentEdge& me : model.moment_edges()) EXPECT_NEAR(me.theta_c, a, 0.02 * a) << lam;
  }
}

TEST(FemBenchmark, CantileverUnderEndShearMatchesSze2004) {
  ShellModel model = sze_end_shear_cantilever();
  ShellSolver solver(model, quiet_options());
  // Sze et al. (2004) Table: tip W and -U at P/Pmax = 0.05 .. 1.00 (every second value tested)
  const double W_ref[] = {0.663, 1.309, 1.922, 2.493, 3.015, 3.488, 3.912, 4.292, 4.631, 4.933,
                          5.202, 5.444, 5.660, 5.855, 6.031, 6.190, 6.335, 6.467, 6.588, 6.698};
  const double U_ref[] = {0.026, 0.103, 0.224, 0.381, 0.563, 0.763, 0.971, 1.184, 1.396, 1.604,
                          1.807, 2.002, 2.190, 2.370, 2.541, 2.705, 2.861, 3.010, 3.151, 3.286};
  for (int k = 0; k < 20; ++k) {
    const double lam = 0.05 * (k + 1);
    const StepReport r = solver.advance(lam, 0.05);
    ASSERT_TRUE(r.converged) << r.message;
    const double W = group_mean(model, solver.x(), "x1", 2), U = -group_mean(model, solver.x(), "x1", 0);
    std::printf("end shear P/Pmax %.2f: W %.4f (Sze %.3f), -U %.4f (Sze %.3f), Newton %d\n", lam, W, W_ref[k], U,
                U_ref[k], r.newton_iterations);
    EXPECT_NEAR(W, W_ref[k], 0.015 * W_ref[19]) << lam;
    EXPECT_NEAR(U, U_ref[k], 0.015 * U_ref[19]) << lam;
  }
}

TEST(FemBenchmark, PlasticHingeOfACantileverStripAtMpOverL) {
  // The hinge forms at the clamped root, where the clamp holds the width straight (kappa_yy = 0,
  // eps_yy = 0): plastic flow there is in plane strain, so the collapse moment is the plane-strain
  // one, M_p = sigma_y h^2 / (2 sqrt 3) = 1.155 x the plane-stress sigma_y h^2 / 4 (J2 flow is
  // isochoric whatever nu; docs/fem.md). The elastic limit P_y = M_y b / L, M_y = sigma_y h^2/6,
  // is checked at the first step.
  const double L = 10, b = 1, h = 0.1, E = 1.0e4, sy = 1.0;  // sigma_y / E = 1e-4
  ShellParams p;
  p.material = J2Material{E, 0.0, sy};
  p.thickness = h;
  p.points = 9;
  const double Pc = sy * h * h / 4 * b / L;       // plane stress
  const double Pc_ps = Pc * 2 / std::sqrt(3.0);    // plane strain at the clamped root
  // yield deflection of the tip: P_y = M_y b / L, delta_y = P_y L^3 / (3 EI)
  const double delta_y = (sy * h * h / 6 * b / L) * L * L * L / (3 * E * b * h * h * h / 12);
  std::vector<Support> sup{{"x0", SupportKind::Clamped, {}, 0.0},
                           {"x1", SupportKind::Displacement, Eigen::Vector3d(0, 0, 12 * delta_y), 0.0, {false, false, true}}};
  ShellModel model(strip_mesh(L, b, 40, 2), p, sup, {});
  ShellSolver solver(model, quiet_options());
  double Pmax = 0;
  for (int k = 1; k <= 12; ++k) {
    const StepReport r = solver.advance(k / 12.0, 1.0 / 48);
    ASSERT_TRUE(r.converged) << r.message;
    double P = 0;
    const Eigen::VectorXd R = solver.reactions();
    for (int v : model.mesh().groups.at("x1")) P += R[3 * v + 2];
    Pmax = std::max(Pmax, P);
    std::printf("plastic hinge: tip %.2f delta_y, P/Pc = %.4f, P/Pc_plane_strain = %.4f\n", k * 1.0, P / Pc,
                P / Pc_ps);
    if (k == 1) {
      EXPECT_NEAR(P / Pc, 2.0 / 3.0, 0.005);  // elastic, P_y / P_c = M_y / M_p
    }
  }
  EXPECT_GT(Pmax / Pc_ps, 0.98);
  EXPECT_LT(Pmax / Pc_ps, 1.01);
  EXPECT_GT(solver.energy().plastic, 0.0);
  // energy balance of the displacement-driven run
  EXPECT_LT(std::abs(solver.energy().balance_error()), 0.01 * solver.energy().external_work);
}

// Exact Hessians: Newton's quadratic tail in four load steps to a large rotation (W ~ 3.5 of
// L = 10, about 0.9 per step). In each step, once |F| is below 1e-6 of the step's first residual,
// at most two iterations reach the rounding floor (E h eps max|X| sqrt(dofs) = 3.7e-9 here; a
// linear rate of 0.1 would take five or more); with the shell problems' full steps. Measured:
// 3.3e-4 -> 1.3e-4 -> 5.4e-10 in the last step (|F_0| = 978).
// Not one step from the reference state: its far phase (twenty iterations and more, |F| up to
// 2e3 from 0.58) depends on rounding. The jets' Hessian and the closed-form contraction
// (fem/midedge_hessian.hpp), equal to 1e-16 of the assembled matrix, took that step in 34
// iterations and in a cut-back and 108 with bt on the potential, and in 24 and 37 (an l2 tail)
// with full steps; bt's own tail stops at the potential's rounding (docs/fem.md, "Line search of
// the shell problems"). In these four steps the two give the same residuals to the digits printed.
TEST(FemNewton, ConvergesQuadraticallyOnASmoothNonlinearStep) {
  const double L = 10, h = 0.1, E = 1.2e6;  // those of sze_end_shear_cantilever
  ShellModel model = sze_end_shear_cantilever(20, 1.0);
  ShellSolverOptions o = quiet_options();
  o.newton.atol = 1e-13;
  o.newton.rtol = 1e-14;
  o.line_search = ShellSolverOptions::LineSearch::FullStep;
  o.fallback_line_searches = {ShellSolverOptions::LineSearch::Residual};
  ShellSolver solver(model, o);
  const double floor = E * h * 2.2e-16 * L * std::sqrt(static_cast<double>(model.dofs()));
  for (int k = 1; k <= 4; ++k) {
    const StepReport r = solver.advance(0.25 * k, 0.25);
    ASSERT_TRUE(r.converged) << r.message;
    EXPECT_EQ(r.cutbacks, 0) << "step " << k;
    std::printf("step %d, Newton residuals:", k);
    for (double v : r.residuals) std::printf(" %.3e", v);
    std::printf("\n");
    const std::vector<double>& res = r.residuals;
    const std::size_t first = first_below(res, 1e-6 * res.front());
    ASSERT_LT(first, res.size()) << "step " << k << " never below 1e-6 of its first residual";
    const std::size_t done = first_below(res, floor, first);
    ASSERT_LT(done, res.size()) << "step " << k << " never reached the rounding floor " << floor;
    EXPECT_LE(done - first, 2u) << "step " << k << ": iterations from |F| < 1e-6 |F_0| to the floor";
  }
  const double W = group_mean(model, solver.x(), "x1", 2);
  EXPECT_GT(W, 3.0);
  EXPECT_LT(W, 4.0);
}

// The shell problems' stepping (fem/shell_run.cpp): full Newton steps with the residual search as
// the fallback. Sze's cantilever in its 20 load steps: every step converges without a cut-back,
// and its Newton tail does not crawl: once |F| is below 1e-6 of the step's first residual (the
// secant predictor's), at most two iterations follow, as at Newton's quadratic rate
// (measured: 4.99e-5 -> 1.12e-9 in one iteration; the residual norm is not monotone before
// that, so the rate itself is not tested there). With bt on the potential the same steps crawl
// at the rounding of the potential (docs/fem.md, "Line search of the shell problems": on the
// 857-node mesh 14 iterations followed 8.7e-5 in one step). On this strip the test fails with
// line_search = Potential (step 4: three iterations after; 125 in all against 105). The tip
// follows Sze's table as in CantileverUnderEndShearMatchesSze2004.
TEST(FemNewton, FullStepsEndEveryLoadStepOfTheCantileverWithoutACrawlingTail) {
  ShellModel model = sze_end_shear_cantilever();
  ShellSolverOptions o = quiet_options();
  // |F| to 1e-7 (shell_run's rule, 16 x the rounding floor estimate E h eps max|X| sqrt(dofs),
  // is 8e-8 here; at 1e-9 Newton would only stagnate on the floor)
  o.newton.atol = 1e-7;
  o.line_search = ShellSolverOptions::LineSearch::FullStep;
  o.fallback_line_searches = {ShellSolverOptions::LineSearch::Residual};
  ShellSolver solver(model, o);
  const double W_ref = 6.698, U_ref = 3.286;  // at Pmax
  int iterations = 0;
  for (int k = 0; k < 20; ++k) {
    const StepReport r = solver.advance(0.05 * (k + 1), 0.05);
    ASSERT_TRUE(r.converged) << r.message;
    EXPECT_EQ(r.cutbacks, 0) << "step " << k + 1;
    iterations += r.newton_iterations;
    const std::vector<double>& res = r.residuals;
    const std::size_t first = first_below(res, 1e-6 * res.front());
    ASSERT_LT(first, res.size()) << "step " << k + 1 << " never went below 1e-6 of its first residual";
    EXPECT_LE(res.size() - 1 - first, 2u) << "step " << k + 1 << ": iterations after |F| < 1e-6 |F_0|";
  }
  const double W = group_mean(model, solver.x(), "x1", 2), U = -group_mean(model, solver.x(), "x1", 0);
  std::printf("full Newton steps: %d iterations in 20 load steps; W %.4f (Sze %.3f), -U %.4f (Sze %.3f)\n", iterations,
              W, W_ref, U, U_ref);
  EXPECT_NEAR(W, W_ref, 0.015 * W_ref);
  EXPECT_NEAR(U, U_ref, 0.015 * U_ref);
}

TEST(FemNewton, PetscJacobianTestAgreesWithTheAssembledHessian) {
  const double L = 4, b = 1, h = 0.1;
  ShellParams p;
  p.material = J2Material{1.0, 0.3, std::numeric_limits<double>::infinity()};
  p.thickness = h;
  std::vector<Support> sup{{"x0", SupportKind::Clamped, {}, 0.0}};
  std::vector<Load> loads{{LoadKind::PointForce, "x1", Eigen::Vector3d(0, 0.2, 1.0) * 1e-4, 0.0}};
  ShellModel model(strip_mesh(L, b, 6, 2), p, sup, loads);
  PetscOptionsSetValue(nullptr, "-jt_snes_test_jacobian", nullptr);
  PetscOptionsSetValue(nullptr, "-jt_snes_max_it", "2");
  ShellSolverOptions o;
  o.newton.prefix = "jt_";
  o.min_increment = 0.9;  // one attempt
  ::testing::internal::CaptureStdout();
  {
    ShellSolver solver(model, o);
    solver.advance(1.0, 1.0);
  }
  const std::string out = ::testing::internal::GetCapturedStdout();
  PetscOptionsClearValue(nullptr, "-jt_snes_test_jacobian");
  // "||J - Jfd||_F/||J||_F = 1.2e-08, ||J - Jfd||_F = ..."
  const auto pos = out.find("||J - Jfd||_F/||J||_F = ");
  ASSERT_NE(pos, std::string::npos) << out;
  const double rel = std::stod(out.substr(pos + 24));
  std::printf("-snes_test_jacobian: ||J - Jfd||_F/||J||_F = %.3e\n", rel);
  EXPECT_LT(rel, 1e-5);
}
