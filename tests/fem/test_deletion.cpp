// Element deletion: a strip pulled in tension deletes its elements when the Green–Lagrange strain
// reaches gamma_s (no regularisation), carries no force after separation, and books the released
// energy; the failure rule's thickness-majority and mode logic.
#include <gtest/gtest.h>

#include <cmath>

#include <fmt/format.h>

#include "fem/failure.hpp"
#include "fem/run_common.hpp"
#include "io/scenario.hpp"
#include "strip_mesh.hpp"

using namespace tearlab::fem;

TEST(FemDeletion, FailureRuleNeedsMostOfTheThicknessAndNamesTheMode) {
  const ThicknessQuadrature q = thickness_quadrature(ThicknessRule::Simpson, 5, 1.0);
  double score = 0;
  // pure bending with outer fibre strain 1.5 gamma: only the outer 2 of 5 points fail -> intact
  // The failure ratio (the third largest of the five points' ratios): at z = -h/2 .. h/2 the
  // fibres' ratios are 0.75 (shear of the compressed fibre: (0 + 0.15)/2 / 0.1), 0.375, 0, 0.75, 1.5
  double ratio = 0;
  EXPECT_EQ(face_failure(q, Voigt::Zero(), Voigt(3 * 0.1, 0, 0), 0.1, &score, &ratio), 0);
  EXPECT_NEAR(score, 1.5, 1e-12);
  EXPECT_NEAR(ratio, 0.75, 1e-12);
  // uniaxial tension above gamma everywhere -> tension, every point at e1 / gamma = 1.1
  EXPECT_EQ(face_failure(q, Voigt(0.11, -0.03, 0), Voigt::Zero(), 0.1, &score, &ratio), 1);
  EXPECT_NEAR(ratio, 1.1, 1e-12);
  // pure shear 2 E12 = 0.25: e1 = 0.125 > 0.1 -> tension first (e1 > gamma before (e1-e2)/2 > gamma)
  EXPECT_EQ(face_failure(q, Voigt(0, 0, 0.25), Voigt::Zero(), 0.1, &score), 1);
  // compression and shear: e1 small, (e1 - e2)/2 large -> shear
  EXPECT_EQ(face_failure(q, Voigt(-0.3, -0.05, 0), Voigt::Zero(), 0.1, &score), 2);
}

namespace {
// The strip of the tearing tests: L x b, thickness h, brittle (gamma_s), 20 x 4 cells, pinned at
// x0, its end x1 moved along x by 0.1 L lambda (y free).
constexpr double L = 10, b = 2, h = 0.2, gamma_s = 0.05;
// Backward Euler with damping 0.05, dt = 200 d(lambda) (2.5 time units per step of the strip
// below, fast against its stretch wave), Newton to atol and rtol 1e-12.
ShellSolverOptions backward_euler_options(double atol) {
  ShellSolverOptions o;
  o.newton.atol = atol;
  o.newton.rtol = 1e-12;
  o.dynamic = true;
  o.integrator = ShellSolverOptions::Integrator::BackwardEuler;
  o.damping = 0.05;
  o.time_scale = 200;
  return o;
}
ShellModel tensile_strip() {
  ShellParams p;
  p.material = J2Material{1.0, 0.3, std::numeric_limits<double>::infinity()};
  p.thickness = h;
  std::vector<Support> sup{{"x0", SupportKind::Pinned, {}, 0.0, {true, true, true}},
                           {"x1", SupportKind::Displacement, Eigen::Vector3d(0.1 * L, 0, 0), 0.0, {true, false, true}}};
  return ShellModel(tearlab::fem::testing::strip_mesh(L, b, 20, 4, -0.5 * b), p, sup, {});
}
}  // namespace

// The scenario's factor on gamma_s: the lattice calibration's by default (its value for the band's
// mesh), 1 with it off, times
// failure_strain_scale; and the key's description states the factor the code uses.
TEST(FemDeletion, ScenarioFailureFactorIsTheCalibrationsTimesTheScale) {
  tearlab::io::Scenario s;
  EXPECT_EQ(s.fem.failure_calibration, "lattice");
  EXPECT_DOUBLE_EQ(detail::scenario_failure_factor(s), kLatticeToughnessFactor);
  s.fem.failure_strain_scale = 2;
  EXPECT_DOUBLE_EQ(detail::scenario_failure_factor(s), 2 * kLatticeToughnessFactor);
  s.fem.band_mesh = "random";
  EXPECT_DOUBLE_EQ(detail::scenario_failure_factor(s), 2 * kLatticeToughnessFactorRandomBand);
  s.fem.failure_calibration = "none";
  EXPECT_DOUBLE_EQ(detail::scenario_failure_factor(s), 2.0);
  const tearlab::io::KeyDef* k = tearlab::io::scenario_spec().find("solver.fem.failure_calibration");
  ASSERT_NE(k, nullptr);
  EXPECT_NE(k->doc.find(fmt::format("x {:g}", kLatticeToughnessFactor)), std::string::npos) << k->doc;
  EXPECT_NE(k->doc.find(fmt::format("x {:g}", kLatticeToughnessFactorRandomBand)), std::string::npos) << k->doc;
}

TEST(FemDeletion, TensileStripBreaksAtGammaSAndUnloads) {
  ShellModel model = tensile_strip();
  ShellSolverOptions o;
  o.newton.atol = 1e-12;
  o.regularisation = 1e-8;
  ShellSolver solver(model, o);
  const std::vector<double> gamma = failure_strains(model, gamma_s, false);
  // the strain is uniform except at the pinned end (lateral contraction held): the first deletion
  // comes when the Green–Lagrange strain u/L + (u/L)^2/2 reaches gamma_s near the clamp corner
  const double u_crit = L * (std::sqrt(1 + 2 * gamma_s) - 1);
  double peak = 0, u_first = -1, F_after = -1;
  int deleted = 0;
  for (int k = 1; k <= 80 && F_after < 0; ++k) {
    const double lam = k / 80.0 * 0.7;  // up to u = 0.07 L
    const StepReport r = solver.advance(lam, 0.7 / 80);
    ASSERT_TRUE(r.converged) << r.message;
    double F = 0;
    const Eigen::VectorXd R = solver.reactions();
    for (int v : model.mesh().groups.at("x1")) F += R[3 * v];
    peak = std::max(peak, F);
    const DeletionReport d = delete_failed_faces(solver, model, gamma, 200, 4, nullptr);
    ASSERT_TRUE(d.converged) << d.message;
    if (d.deleted > 0 && u_first < 0) u_first = lam * L * 0.1;
    deleted += d.deleted;
    if (deleted > 0) {
      double F1 = 0;
      const Eigen::VectorXd R1 = solver.reactions();
      for (int v : model.mesh().groups.at("x1")) F1 += R1[3 * v];
      if (F1 < 0.05 * peak) F_after = F1;
    }
  }
  std::printf("tensile strip: first deletion at u = %.4f (u_crit %.4f), %d faces deleted, F after %.3g (peak %.3g), "
              "deleted energy %.4g\n",
              u_first, u_crit, deleted, F_after, peak, solver.energy().deleted);
  ASSERT_GT(u_first, 0) << "nothing was deleted";
  EXPECT_GT(u_first, 0.9 * u_crit);
  EXPECT_LT(u_first, 1.1 * u_crit);
  EXPECT_GE(F_after, -0.05 * peak);
  EXPECT_LT(F_after, 0.05 * peak);
  EXPECT_GT(solver.energy().deleted, 0.0);
  // energy: work in = elastic + deleted (+ tiny regularisation)
  EXPECT_LT(std::abs(solver.energy().balance_error()), 0.01 * solver.energy().external_work);
}

// Backward Euler dynamics with damping, deleting once per step without re-solves (the next steps
// carry the release): the book closes to solver tolerance, because its numerical dissipation is
// booked from its exact identity (fem/shell_solver.hpp) and the kinetic energy of the mass that
// deleted faces take with them goes to the deleted account. A wrong term in any account (the
// end-point work of the support, the acceleration after deletion, the mass that leaves) shows
// here at the size of the released energy, orders of magnitude above the bound.
TEST(FemDeletion, BackwardEulerTearingStripClosesItsEnergyBook) {
  ShellModel model = tensile_strip();
  ShellSolver solver(model, backward_euler_options(1e-12));
  const std::vector<double> gamma = failure_strains(model, gamma_s, false);
  int deleted = 0;
  for (int k = 1; k <= 80; ++k) {
    const StepReport r = solver.advance(k / 80.0 * 0.7, 0.7 / 80);
    ASSERT_TRUE(r.converged) << r.message;
    deleted += delete_failed_faces(solver, model, gamma, 1, 4, nullptr, false).deleted;
  }
  const EnergyBook& e = solver.energy();
  std::printf("backward Euler strip: %d faces deleted; work %.6g = elastic %.4g + deleted %.4g + damping %.4g + "
              "numerical %.4g + kinetic %.4g; balance error %.3g\n",
              deleted, e.external_work, e.elastic, e.deleted, e.damping, e.numerical, e.kinetic, e.balance_error());
  ASSERT_GT(deleted, 0);
  EXPECT_GT(e.deleted, 0.0);
  EXPECT_GT(e.numerical, 0.0);
  EXPECT_GT(e.damping, 0.0);
  EXPECT_LT(std::abs(e.balance_error()), 1e-7 * e.external_work);
}

// A square plate (clamped edges) pushed up plastically at its centre node (backward Euler as in
// the test above, whose book is exact) loses a face at the tip of the dome. The faces around the
// hole see another curvature at the same positions (free-edge normals), and their return map from
// the committed states flows: the deletion's fracture account must be the drop of the shell's
// incremental potential, whose flow the next step's commit books as plastic work, so that the
// book still closes. Booking the returned elastic energy without the flow's dissipation (the old
// rule) booked the flow twice: measured, a balance error of -1.86e-6, the flow's 1.86e-6 exactly.
// The fracture account of this deletion is negative (-1.7e-6): the free-edge curvature raises the
// potential of the faces around the hole by more than the deleted face held.
TEST(FemDeletion, PlasticDomeKeepsItsBookClosedAcrossADeletion) {
  ShellParams p;
  p.material = J2Material{1.0, 0.3, 0.0003};
  p.thickness = h;
  ShellMesh mesh = tearlab::fem::testing::strip_mesh(4, 4, 8, 8, -2);
  int centre = -1;
  for (int v = 0; v < mesh.X.cols(); ++v)
    if ((mesh.X.col(v) - Eigen::Vector3d(2, 0, 0)).norm() < 1e-9) centre = v;
  ASSERT_GE(centre, 0);
  mesh.groups["centre"] = {centre};
  std::vector<Support> sup{{"x0", SupportKind::Clamped, {}, 0.0, {true, true, true}},
                           {"x1", SupportKind::Clamped, {}, 0.0, {true, true, true}},
                           {"y0", SupportKind::Clamped, {}, 0.0, {true, true, true}},
                           {"y1", SupportKind::Clamped, {}, 0.0, {true, true, true}},
                           {"centre", SupportKind::Displacement, Eigen::Vector3d(0, 0, 1.0), 0.0, {false, false, true}}};
  ShellModel model(std::move(mesh), p, sup, {});
  ShellSolver solver(model, backward_euler_options(1e-13));
  for (int k = 1; k <= 10; ++k) ASSERT_TRUE(solver.advance(0.05 * k, 0.05).converged);
  const double plastic_before = solver.energy().plastic;
  ASSERT_GT(plastic_before, 0.0);
  EXPECT_LT(std::abs(solver.energy().balance_error()), 1e-9 * solver.energy().external_work);
  // a face at the centre node
  int f0 = -1;
  for (int f = 0; f < model.faces() && f0 < 0; ++f)
    for (int v : model.face(f))
      if (v == centre) f0 = f;
  solver.delete_faces({f0});
  double flow = 0;
  for (int f = 0; f < model.faces(); ++f)
    if (model.alive(f)) flow += model.face_value(f, solver.x(), solver.lambda(), p.material).dissipation;
  EXPECT_GT(flow, 1e-4 * plastic_before) << "the deletion should make the faces around the hole flow";
  EXPECT_LT(std::abs(solver.energy().balance_error()), 1e-9 * solver.energy().external_work);
  for (int k = 11; k <= 12; ++k) ASSERT_TRUE(solver.advance(0.05 * k, 0.05).converged);
  const EnergyBook& e = solver.energy();
  std::printf("plastic dome: flow at the deletion %.4g, work %.6g, plastic %.4g, deleted %.4g, balance error %.3g\n",
              flow, e.external_work, e.plastic, e.deleted, e.balance_error());
  EXPECT_LT(std::abs(e.balance_error()), 1e-9 * e.external_work);
  EXPECT_LT(std::abs(e.balance_error()), 1e-3 * flow);
}
