// Checkpoint/restart and blow-up guards of the FEM solver at the library level:
//   * a strip pulled in tension past yield (J2, 5 layers) and past failure (element deletion),
//     with implicit Newmark dynamics, checkpointed after its first deletions and restored into a
//     freshly built model and solver (once before its failure, once after), continues to the
//     same state as the uninterrupted run within solver tolerance in positions, velocities,
//     plastic states, deleted faces and the energy book;
//   * truncated, corrupted, foreign and mismatching checkpoints are refused with a reason, and
//     the model is left intact;
//   * the guards pass a correct run (margin < 1) and name the quantity and the place of an energy
//     jump, a non-finite position and a runaway displacement.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "fem/checkpoint.hpp"
#include "fem/failure.hpp"
#include "fem/guards.hpp"
#include "io/json_summary.hpp"
#include "strip_mesh.hpp"

using namespace tearlab::fem;
namespace fs = std::filesystem;

namespace {

constexpr double kL = 10, kB = 2, kH = 0.2, kGammaS = 0.05;

struct Strip {
  ShellModel model;
  ShellSolver solver;
  std::vector<double> gamma;
  explicit Strip(int nx = 20, bool dynamic = true)
      : model(tearlab::fem::testing::strip_mesh(kL, kB, nx, 4, -0.5 * kB), params(),
              {{"x0", SupportKind::Pinned, {}, 0.0, {true, true, true}},
               {"x1", SupportKind::Displacement, Eigen::Vector3d(0.1 * kL, 0, 0), 0.0, {true, false, true}}},
              {}),
        solver(model, options(dynamic)),
        gamma(failure_strains(model, kGammaS, false)) {}
  static ShellParams params() {
    ShellParams p;
    p.material = J2Material{1.0, 0.3, 0.02};  // yields at 2 % strain, fails at 5 %
    p.thickness = kH;
    return p;
  }
  static ShellSolverOptions options(bool dynamic) {
    ShellSolverOptions o;
    o.newton.atol = 1e-12;
    o.regularisation = 1e-8;
    o.dynamic = dynamic;
    o.time_scale = 50.0;
    return o;
  }
  /// Load step k of the test's loading (u = 0.07 L k / 80), then the deletion passes.
  int step(int k) {
    const StepReport r = solver.advance(k / 80.0 * 0.7, 0.7 / 80);
    EXPECT_TRUE(r.converged) << r.message;
    const DeletionReport d = delete_failed_faces(solver, model, gamma, 200, 4, nullptr);
    EXPECT_TRUE(d.converged) << d.message;
    return d.deleted;
  }
};

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("tearlab_test_fem_restart_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

double max_diff(const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return (a - b).cwiseAbs().maxCoeff(); }

}  // namespace

TEST(FemRestart, CheckpointedPlasticTearingStripContinuesWithinSolverTolerance) {
  // the uninterrupted run, checkpointed after every step
  Strip a;
  int k = 0, deleted = 0, k_fail = -1;
  double eqp_before = 0;
  std::vector<int> deleted_at;  // faces deleted after step j
  const fs::path dir = scratch("");
  while (k < 80 && (k_fail < 0 || k < k_fail + 6)) {
    deleted += a.step(++k);
    deleted_at.push_back(deleted);
    if (deleted > 0 && k_fail < 0) k_fail = k;
    if (k_fail < 0)
      for (int f = 0; f < a.model.faces(); ++f)
        for (const PointState& p : a.model.state(f)) eqp_before = std::max(eqp_before, p.eq_plastic);
    FemLoopState loop;
    loop.steps = k;
    loop.deleted = deleted;
    write_fem_checkpoint(dir / ("step" + std::to_string(k) + ".ckpt"), 42, a.model, a.solver, loop, 1);
  }
  ASSERT_GT(k_fail, 1) << "the strip never failed";
  ASSERT_GT(eqp_before, 0.0) << "no plastic flow before the failure";
  const int k_end = k;
  // continuations from just before the failure (deletions after the restart) and just after it
  // (deleted faces, frozen orphans and a detached fragment in the checkpoint)
  for (const int k_ckpt : {k_fail - 1, k_fail + 1}) {
    Strip b;
    FemLoopState lb;
    const FemCheckpointInfo info = load_fem_checkpoint(dir / ("step" + std::to_string(k_ckpt) + ".ckpt"), 42,
                                                       b.model, b.solver, lb);
    EXPECT_EQ(info.steps, k_ckpt);
    EXPECT_EQ(lb.deleted, deleted_at[static_cast<std::size_t>(k_ckpt - 1)]);
    EXPECT_EQ(b.model.faces() - b.model.alive_faces(), lb.deleted);
    for (int j = k_ckpt + 1; j <= k_end; ++j) b.step(j);
    const double dx = max_diff(a.solver.x(), b.solver.x()), dv = max_diff(a.solver.state().v, b.solver.state().v);
    std::printf("restart from step %d (failure at step %d, %ld faces deleted then, max eq. plastic strain before "
                "failure %.3g), continued to step %d: %d / %d faces alive, |x_a - x_b| = %.3g, |v_a - v_b| = %.3g, "
                "elastic %.17g / %.17g\n",
                k_ckpt, k_fail, static_cast<long>(lb.deleted), eqp_before, k_end, a.model.alive_faces(),
                b.model.alive_faces(), dx, dv, a.solver.energy().elastic, b.solver.energy().elastic);
    // the same sequence of solves; the factorisations of the fresh and the continued solver may
    // round differently (measured: ~1e-21 on positions ~10), far below the Newton tolerance
    EXPECT_LT(dx, 1e-12 * kL);
    EXPECT_LT(dv, 1e-12 * kL);
    for (int f = 0; f < a.model.faces(); ++f) {
      ASSERT_EQ(a.model.alive(f), b.model.alive(f)) << "face " << f;
      for (std::size_t i = 0; i < a.model.state(f).size(); ++i) {
        EXPECT_NEAR(a.model.state(f)[i].eq_plastic, b.model.state(f)[i].eq_plastic, 1e-12);
        EXPECT_LT((a.model.state(f)[i].eps_p - b.model.state(f)[i].eps_p).norm(), 1e-12);
      }
    }
    const EnergyBook &ea = a.solver.energy(), &eb = b.solver.energy();
    const double scale = std::abs(ea.external_work);
    EXPECT_NEAR(ea.elastic, eb.elastic, 1e-10 * scale);
    EXPECT_NEAR(ea.plastic, eb.plastic, 1e-10 * scale);
    EXPECT_NEAR(ea.deleted, eb.deleted, 1e-10 * scale);
    EXPECT_NEAR(ea.kinetic, eb.kinetic, 1e-10 * scale);
    EXPECT_NEAR(ea.external_work, eb.external_work, 1e-10 * scale);
  }
  fs::remove_all(dir);
}

TEST(FemRestart, UnusableCheckpointsAreRefusedAndChangeNothing) {
  Strip a(20, false);
  for (int k = 1; k <= 3; ++k) a.step(k);
  const fs::path ck = scratch("good.ckpt");
  write_fem_checkpoint(ck, 7, a.model, a.solver, FemLoopState{}, 1);
  const std::string bytes = tearlab::io::read_file_bytes(ck);
  auto write = [&](const std::string& name, const std::string& b) {
    const fs::path p = scratch(name);
    std::ofstream(p, std::ios::binary) << b;
    return p;
  };
  auto refused = [&](const fs::path& p, std::uint64_t hash, int nx, const std::string& expect) {
    Strip b(nx, false);
    FemLoopState l;
    try {
      load_fem_checkpoint(p, hash, b.model, b.solver, l);
      ADD_FAILURE() << p << " was accepted";
    } catch (const FemCheckpointError& e) {
      EXPECT_NE(e.reason().find(expect), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << "the message names the file";
    }
    EXPECT_EQ(b.model.alive_faces(), b.model.faces());
    EXPECT_EQ(b.solver.lambda(), 0.0);
  };
  refused(scratch("missing.ckpt"), 7, 20, "missing");
  refused(write("truncated.ckpt", bytes.substr(0, bytes.size() / 2)), 7, 20, "truncated");
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  refused(write("flipped.ckpt", flipped), 7, 20, "checksum");
  refused(write("foreign.ckpt", "TEARLAB-LATCKPT" + std::string(200, '\0')), 7, 20, "not an FEM checkpoint");
  refused(ck, 8, 20, "another scenario");
  refused(ck, 7, 24, "mesh of");
  EXPECT_NO_THROW(verify_fem_checkpoint(ck));
  fs::remove_all(ck.parent_path());
}

TEST(FemGuard, PassesACorrectRunAndNamesEnergyJumpNonFiniteAndRunaway) {
  Strip a(20, false);
  FemGuardLimits lim;
  lim.displacement_bound = 10 * (kL + kB);
  lim.energy_floor = 1e-8 * kH * kH * kH * a.model.nodes();
  FemGuard guard(lim);
  ASSERT_FALSE(guard.check(a.model, a.solver).has_value());
  for (int k = 1; k <= 30; ++k) {
    a.step(k);
    const auto bad = guard.check(a.model, a.solver);
    ASSERT_FALSE(bad.has_value()) << "step " << k << ": " << bad->message;
  }
  EXPECT_LT(guard.energy_margin(), 1.0);
  std::printf("guard margin over 30 steps of the strip: %.3g\n", guard.energy_margin());
  const ShellSolverState good = a.solver.state();

  // energy from nowhere: the injected fault (a node pulled out of plane by the sheet size)
  apply_fem_fault(parse_fem_fault("energy@1"), a.model, a.solver, kL + kB);
  auto bad = guard.check(a.model, a.solver);
  ASSERT_TRUE(bad.has_value());
  EXPECT_EQ(bad->quantity, "energy jump");
  EXPECT_GT(bad->value, bad->limit);
  EXPECT_GE(bad->face, 0);
  EXPECT_NE(bad->message.find("face " + std::to_string(bad->face)), std::string::npos) << bad->message;

  a.solver.restore(good);
  apply_fem_fault(parse_fem_fault("nan@1"), a.model, a.solver, kL + kB);
  bad = guard.check(a.model, a.solver);
  ASSERT_TRUE(bad.has_value());
  EXPECT_EQ(bad->quantity, "non-finite position");
  EXPECT_GE(bad->node, 0);
  EXPECT_NE(bad->message.find("node " + std::to_string(bad->node)), std::string::npos) << bad->message;

  // a rigid translation far away: no energy changes, the displacement check fires
  ShellSolverState far = good;
  for (int v = 0; v < a.model.nodes(); ++v) far.x[3 * v + 1] += 20 * lim.displacement_bound;
  a.solver.restore(far);
  bad = guard.check(a.model, a.solver);
  ASSERT_TRUE(bad.has_value());
  EXPECT_EQ(bad->quantity, "runaway displacement") << bad->message;
  EXPECT_GT(bad->value, lim.displacement_bound);

  EXPECT_THROW(parse_fem_fault("dt_scale=2"), std::invalid_argument);
  EXPECT_THROW(parse_fem_fault("energy@x"), std::invalid_argument);
  EXPECT_THROW(parse_fem_fault("melt@3"), std::invalid_argument);
}

// flattest_fold / flat_fold_note (fem/guards.hpp): a strip of 2 x 1 cells, flat, then with its
// last column of nodes folded back over the middle column's nodes (a 180-degree fold along
// x = L/2), then folded by 90 degrees only.
TEST(FemGuard, NamesAFoldClosedFlatAndNotAnOpenOne) {
  const double L = 2, b = 1;
  const ShellModel m(tearlab::fem::testing::strip_mesh(L, b, 2, 1), Strip::params(), {}, {});
  Eigen::VectorXd x(m.dofs());
  for (int v = 0; v < m.nodes(); ++v) x.segment<3>(3 * v) = m.mesh().X.col(v);
  EXPECT_GT(flattest_fold(m, x).dot, 0.999);
  EXPECT_EQ(flat_fold_note(m, x, "h"), "");
  Eigen::VectorXd folded = x, right_angle = x;
  for (int v = 0; v < m.nodes(); ++v)
    if (m.mesh().X(0, v) > 1.5 * L / 2) {
      folded(3 * v) = 0.0;            // x = L -> 0: folded back onto the first cell
      folded(3 * v + 2) = 1e-9;       // just above it
      right_angle(3 * v) = L / 2;     // straight up
      right_angle(3 * v + 2) = L / 2;
    }
  const FlatFold ff = flattest_fold(m, folded);
  EXPECT_LT(ff.dot, -0.999);
  EXPECT_NEAR(ff.where.x(), L / 2, 1e-6);  // on the fold line
  const std::string note = flat_fold_note(m, folded, "h");
  EXPECT_NE(note.find("folded flat"), std::string::npos) << note;
  EXPECT_NE(note.find("faces " + std::to_string(ff.face_a) + " and " + std::to_string(ff.face_b)), std::string::npos)
      << note;
  EXPECT_NEAR(flattest_fold(m, right_angle).dot, 0.0, 1e-9);
  EXPECT_EQ(flat_fold_note(m, right_angle, "h"), "");
}
