// The shell's self-contact (fem/self_contact.hpp): the form's derivatives against finite
// differences on a crumpled sheet, nothing at rest, nothing when a slit's two sides slide along
// each other, and a cantilever bent onto a sheet below it,
// which without self-contact passes through it.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "fem/self_contact.hpp"
#include "fem/shell_solver.hpp"
#include "meshing/fem_mesh.hpp"
#include "dense_sink.hpp"
#include "strip_mesh.hpp"

using namespace tearlab::fem;
using tearlab::fem::testing::DenseSink;

namespace {

ShellParams elastic_params(double thickness) {
  ShellParams p;
  p.material = J2Material{1.0, 0.3, std::numeric_limits<double>::infinity()};
  p.thickness = thickness;
  return p;
}

// Two strips of 8 x 2 cells over [0, 4] x [0, 1]: A at z = 0, B at z = z0 above it (nodes of B
// after those of A). Groups of A: "A_all"; of B: "B_x0", "B_x1".
ShellMesh two_strips(double z0) {
  const ShellMesh a = tearlab::fem::testing::strip_mesh(4, 1, 8, 2);
  ShellMesh m;
  const int n = static_cast<int>(a.X.cols());
  m.X.resize(3, 2 * n);
  m.X.leftCols(n) = a.X;
  m.X.rightCols(n) = a.X;
  m.X.row(2).tail(n).setConstant(z0);
  m.tris = a.tris;
  for (const auto& t : a.tris) m.tris.push_back({t[0] + n, t[1] + n, t[2] + n});
  m.groups["A_all"] = a.groups.at("all");
  for (int v : a.groups.at("x0")) m.groups["B_x0"].push_back(v + n);
  for (int v : a.groups.at("x1")) m.groups["B_x1"].push_back(v + n);
  return m;
}

}  // namespace

TEST(FemSelfContact, FormGradientAndHessianMatchFiniteDifferences) {
  // 1 x 1 cells cut into right triangles: edges 1 and 1.41, the right angle 0.71 from its
  // hypotenuse; with r_c = 0.8 the sheet at rest holds nothing, and the heights are excluded
  const ShellModel model(tearlab::fem::testing::strip_mesh(4, 2, 4, 2), elastic_params(0.1), {}, {});
  const SelfContactParams par{0.8, 3.0, 0.0};
  const SelfContact sc(model, par);
  EXPECT_TRUE(sc.list(model.reference_positions(), par.range).empty());
  EXPECT_EQ(sc.energy(model.reference_positions()), 0.0);
  EXPECT_GT(sc.excluded_edge_terms(), 0u);  // the right-angle nodes against their hypotenuses
  EXPECT_EQ(sc.excluded_pairs(), 0);        // no two nodes closer than 0.8

  // crumple it: shrink in the plane and shake, so that pairs and node-edge terms come in range
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 0.12);
  Eigen::VectorXd x = model.reference_positions();
  for (int v = 0; v < model.nodes(); ++v) {
    x.segment<3>(3 * v) *= 0.55;
    x.segment<3>(3 * v) += Eigen::Vector3d(g(rng), g(rng), g(rng));
  }
  const SelfContactList list = sc.list(x, par.range);
  ASSERT_GT(list.pairs.size(), 5u);
  ASSERT_GT(list.edges.size(), 5u);
  const SelfContactForm form(list, par, Partition{});
  EXPECT_NEAR(form.value(x), sc.energy(x), 1e-14);
  Eigen::VectorXd grad = Eigen::VectorXd::Zero(x.size());
  form.add_gradient(x, grad);
  Eigen::VectorXd g2 = Eigen::VectorXd::Zero(x.size());
  sc.add_gradient(x, g2);
  EXPECT_LT((grad - g2).norm(), 1e-14);
  DenseSink sink(static_cast<int>(x.size()));
  form.add_hessian(x, sink);
  const double step = 1e-6;
  double gerr = 0, herr = 0, gscale = grad.cwiseAbs().maxCoeff(), hscale = sink.H.cwiseAbs().maxCoeff();
  for (int d = 0; d < x.size(); ++d) {
    Eigen::VectorXd xp = x, xm = x;
    xp[d] += step;
    xm[d] -= step;
    gerr = std::max(gerr, std::abs((form.value(xp) - form.value(xm)) / (2 * step) - grad[d]));
    Eigen::VectorXd gp = Eigen::VectorXd::Zero(x.size()), gm = Eigen::VectorXd::Zero(x.size());
    form.add_gradient(xp, gp);
    form.add_gradient(xm, gm);
    herr = std::max(herr, ((gp - gm) / (2 * step) - sink.H.col(d)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(gerr, 1e-7 * gscale);
  EXPECT_LT(herr, 1e-5 * hscale);
  // the PSD mode is positive semi-definite
  const SelfContactForm psd(list, par, Partition{}, true);
  DenseSink sp(static_cast<int>(x.size()));
  psd.add_hessian(x, sp);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(sp.H);
  EXPECT_GT(es.eigenvalues().minCoeff(), -1e-10 * hscale);
  // a list split over two ranks sums to the whole
  const SelfContactForm r0(list, par, Partition{0, 2}), r1(list, par, Partition{1, 2});
  EXPECT_NEAR(r0.value(x) + r1.value(x), form.value(x), 1e-14 * (1 + form.value(x)));
}

// A cantilever B (clamped at x = 0, 0.45 above a clamped strip A) pushed down at its tip by more
// than twice the gap. Without self-contact it passes through A; with it (range 0.3) it comes to
// rest on A: every node of B stays 0.3 above A's plane to within the penalty's give, A carries
// the load in its reactions, and the energy book closes.
// A slit of zero width (meshing/fem_mesh.hpp: its nodes duplicated, each at rest on its twin, an
// end of the other side's edges). Its two sides sliding along each other by a small fraction of
// r_c bring no term into range: a node near its twin's edge is near that edge's end, where the
// node-edge weight hands over to the pair of the twins, which is excluded. Before that exclusion
// the nodes of one side met the other side's edges there at d ~ 0, a stiff term for every step
// the cylinder opened the slit (the quick brittle cylinder's first 15 h of travel: 792 Newton
// iterations with it, 374 without).
TEST(FemSelfContact, ASlitsTwoSidesSlidingAlongEachOtherHoldNothing) {
  tearlab::meshing::SheetGeometry g;
  g.length = 20;
  g.width = 10;
  g.notch_length = 8;
  tearlab::meshing::FemMeshOptions opt;
  opt.size = 2.0;
  const tearlab::meshing::TriMesh t = tearlab::meshing::make_fem_mesh(g, opt);
  ShellMesh mesh;
  mesh.X = t.V;
  mesh.tris = t.F;
  const ShellModel model(mesh, elastic_params(1.0), {}, {});
  const SelfContactParams par{1.0, 10.0, 0.5};
  const SelfContact sc(model, par);
  const Eigen::VectorXd X = model.reference_positions();
  ASSERT_TRUE(sc.list(X, par.range).empty());
  // the side of the faces with centroid y > 0 (the slit's duplicates belong to it) slides by delta
  std::vector<char> upper(static_cast<std::size_t>(model.nodes()), 0);
  for (const auto& f : mesh.tris) {
    const double yc = (X[3 * f[0] + 1] + X[3 * f[1] + 1] + X[3 * f[2] + 1]) / 3;
    if (yc > 0)
      for (int v : f) upper[static_cast<std::size_t>(v)] = 1;
  }
  int slid_on_slit = 0;
  for (const double delta : {0.02, -0.05, 0.1}) {
    Eigen::VectorXd x = X;
    for (int v = 0; v < model.nodes(); ++v) {
      // ahead of the slit's tip the nodes of y = 0 belong to both sides: they stay
      if (!upper[static_cast<std::size_t>(v)] || (X[3 * v + 1] == 0 && X[3 * v] >= g.notch_length)) continue;
      x[3 * v] += delta;
      if (X[3 * v + 1] == 0) ++slid_on_slit;
    }
    const SelfContactList l = sc.list(x, par.range);
    EXPECT_TRUE(l.empty()) << "delta " << delta << ": " << l.pairs.size() << " pairs, " << l.edges.size()
                           << " node-edge terms in range";
    EXPECT_EQ(sc.energy(x), 0.0) << "delta " << delta;
  }
  EXPECT_GE(slid_on_slit, 3 * 3);  // three slides of the slit's duplicates (at least 3 of them)
}

TEST(FemSelfContact, CantileverComesToRestOnTheSheetBelowInsteadOfPassingThrough) {
  const double t = 0.1, z0 = 0.45, rc = 0.3;
  const double EI = 1.0 * 1.0 * t * t * t / 12 / (1 - 0.3 * 0.3);
  const double P = 3 * EI * (2.5 * z0) / 64;  // a tip deflection of 2.5 z0 in linear theory
  const std::vector<Support> sup{{"A_all", SupportKind::Pinned, {}, 0.0, {true, true, true}},
                                 {"B_x0", SupportKind::Clamped, {}, 0.0, {true, true, true}}};
  const std::vector<Load> load{{LoadKind::PointForce, "B_x1", Eigen::Vector3d(0, 0, -P), 0.0}};
  auto run = [&](ShellModel& model) {
    ShellSolverOptions o;
    o.newton.atol = 1e-12 * P;
    ShellSolver solver(model, o);
    for (int k = 1; k <= 20; ++k) {
      const StepReport r = solver.advance(k / 20.0, 0.05);
      EXPECT_TRUE(r.converged) << r.message;
      if (!r.converged) break;
    }
    return solver.state();
  };
  const int nA = 27;  // (8 + 1) x (2 + 1) nodes per strip
  {
    ShellModel model(two_strips(z0), elastic_params(t), sup, load);
    const ShellSolverState s = run(model);
    double zmin = 1e30;
    for (int v = nA; v < 2 * nA; ++v) zmin = std::min(zmin, s.x[3 * v + 2]);
    EXPECT_LT(zmin, 0.0) << "without self-contact the tip should pass below A";
  }
  ShellModel model(two_strips(z0), elastic_params(t), sup, load);
  ShellSolverOptions o;
  o.newton.atol = 1e-12 * P;
  o.self_contact = SelfContactParams{rc, 200 * P / rc, 0.1};
  ShellSolver solver(model, o);
  // 80 steps: the book's trapezoidal work of the dead load is first-order accurate across the
  // step where the contact engages (the force-deflection curve has a kink there); measured:
  // balance error 3.5e-2, 1.1e-3, 5.3e-4, 2.4e-4 of the work at 20, 40, 80, 160 steps, the final
  // state the same to all digits printed
  for (int k = 1; k <= 80; ++k) {
    const StepReport r = solver.advance(k / 80.0, 1.0 / 80);
    ASSERT_TRUE(r.converged) << r.message;
  }
  const Eigen::VectorXd& x = solver.x();
  double zmin = 1e30;
  for (int v = nA; v < 2 * nA; ++v) zmin = std::min(zmin, x[3 * v + 2]);
  // the tip's share of the load P/3 on one pair of stiffness 200 P/rc gives way by rc/600
  EXPECT_GT(zmin, rc * (1 - 0.02));
  EXPECT_LT(zmin, rc);  // in contact
  const Eigen::VectorXd R = solver.reactions();
  double Fa = 0;
  for (int v : model.mesh().groups.at("A_all")) Fa += R[3 * v + 2];
  // the reactions R are the internal forces at the supports: A pushed down by B
  EXPECT_GT(Fa, 0.2 * P);
  EXPECT_LT(Fa, P);
  const EnergyBook& b = solver.energy();
  EXPECT_GT(b.contact, 0.0);
  EXPECT_LT(std::abs(b.balance_error()), 1e-3 * b.external_work);
  EXPECT_LT(b.contact, 0.05 * b.elastic);  // a stiff penalty: it stores little
}
