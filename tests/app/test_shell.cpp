// The shell problem of a scenario ([shell], fem/shell_run.hpp) through `tearlab run`, as a user
// runs it: supports, loads and probes from the scenario file, on a curved gmsh .geo surface and on
// the rectangle.
//   * scenarios/shell_scordelis_lo.toml: the Scordelis–Lo roof (MacNeal & Harder, Finite Elem.
//     Anal. Des. 1, 3 (1985)), quarter model on gmsh's mesh of the curved panel (element size 1 m,
//     559 nodes), self weight x 1e-4: the probe's vertical displacement against 0.3024 m x 1e-4.
//     Measured u / u_ref = 0.9859 with the shared-gradient curvature (the mid-edge average:
//     0.9328, 0.9725, 0.9873 at element sizes 2, 1, 0.5 m, from below, as the obstacle-course tests
//     of tests/fem on mapped meshes);
//   * scenarios/shell_cantilever_rollup.toml: a strip clamped at x = 0 whose end x = L is rotated
//     by 360 degrees (shell.rotation_groups) rolls up into a closed circle of radius L / 2 pi: the
//     tip returns to the root (u = (-L, 0, 0)) and the mid-length point reaches the top of the
//     circle (u = (-L/2, 0, L / pi)). Measured at element size 0.25 h: tip (-11.9915, -0.014,
//     0.0006), mid (-5.9951, -0.0068, 3.8155) for (-12, 0, 0) and (-6, 0, 3.8197); the work of the
//     prescribed rotation is booked (balance error 2.9e-10 of 1.44e-4).
//   * scenarios/shell_cantilever_moment.toml: the same strip under the end moment M = 2 pi EI/L
//     (shell.edge_moment, Sze, Liu & Lo 2004 problem (ii)) on the regular grid of
//     scenarios/meshes/strip_regular.geo: every step's tip against the pure-bending arc. Measured:
//     largest distance 0.0050 L (at lambda = 1: tip (-11.959, -0.191, 0.044) for (-12, 0, 0)),
//     balance error 5.0e-4 of the work (the committed normal re-projected at each step: the moment
//     is not exactly conservative where the edge leaves its line, docs/fem.md).
//   * scenarios/shell_cantilever_shear.toml: Sze, Liu & Lo (2004) problem (i), the cantilever under
//     an end shear force on gmsh's Frontal-Delaunay mesh of the rectangle (element size 0.125),
//     with the shell problems' shared-gradient curvature: W and -U against Sze's table at all 20
//     levels. Measured: W +0.04 .. +0.11 %, -U +0.14 .. +0.42 % from 0.15 P on (+1.8 % at 0.05 P,
//     where the table's 0.026 is itself rounded by 1.9 %).
//   * scenarios/shell_slit_annular_plate.toml: Sze, Liu & Lo (2004) problem (iii), the slit annular
//     plate lifted by a line force at one edge of the slit, on gmsh's mesh of
//     scenarios/meshes/slit_annular_plate.geo (element size 0.5, the slit's edges and the probe
//     points physical groups), with the shared-gradient curvature: W_A and W_B against Sze's table
//     at its 11 levels. Measured: W_A -0.74 .. +0.17 %, W_B -0.58 .. +0.05 %.
//   * scenarios/shell_pinched_hemisphere.toml: Sze, Liu & Lo (2004) problem (iv), the hemisphere
//     with an 18 degree hole under four alternating forces, quarter model written with the node
//     groups of the .geo's physical points and one [[shell.load]] entry per load point: both load
//     points against Sze's table at all 20 levels. Measured with the shared-gradient curvature
//     on the shipped mesh (element size 0.35): within 0.76 % (at element size 0.5: A +0.5 .. +1.1 %,
//     B -0.7 .. +0.9 %; the quadratic patch there: A -0.4 .. +1.3 %, B -1.6 .. +0.5 %; the mid-edge
//     average: A -4.5 .. -0.8 %, B -5.6 .. -2.1 %).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "io/csv_writer.hpp"
#include "io/json_summary.hpp"

namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("tearlab_test_shell_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d.parent_path());
  return d;
}

int run(const std::string& args, const fs::path& err) {
  const std::string cmd = std::string(TEARLAB_BIN) + " " + args + " --quiet 2> " + err.string();
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Largest distance of the tip from the pure-bending arc of a strip of length L under an end moment
// growing to 2 pi EI / L, over the steps of history.csv (tip u = L (sin(phi)/phi - 1),
// w = L (1 - cos(phi))/phi at phi = 2 pi lambda), relative to L.
double worst_arc_distance(const Eigen::VectorXd& lam, const Eigen::VectorXd& ux, const Eigen::VectorXd& uz, double L) {
  double worst = 0;
  for (Eigen::Index k = 1; k < lam.size(); ++k) {
    const double phi = 2 * M_PI * lam[k];
    const double u = L * (std::sin(phi) / phi - 1), w = L * (1 - std::cos(phi)) / phi;
    worst = std::max(worst, std::hypot(ux[k] - u, uz[k] - w) / L);
  }
  return worst;
}

}  // namespace

TEST(ShellScenario, ScordelisLoRoofOnACurvedGeoSurfaceMatchesMacNealHarder) {
  const fs::path out = scratch("roof");
  const std::string sc = std::string(TEARLAB_SOURCE_DIR) + "/scenarios/shell_scordelis_lo.toml";
  ASSERT_EQ(run("run " + sc + " --out " + out.string(), out.string() + ".err"), 0) << slurp(out.string() + ".err");
  const auto j = tearlab::io::read_json_file(out / "summary.json");
  EXPECT_EQ(j["exit_status"], "ok");
  EXPECT_EQ(j["problem"], "shell");
  const double uz = j["probes"][0]["displacement"][2];
  const double ratio = uz / (-0.3024e-4);
  std::printf("Scordelis-Lo roof (scenario, gmsh .geo, %d nodes): u_z = %.5g m, u / u_ref = %.4f\n",
              static_cast<int>(j["nodes"]), uz, ratio);
  // measured 0.9859 with the shell problems' shared-gradient curvature (0.9725 with the mid-edge
  // average; deterministic mesh); converges from below
  EXPECT_NEAR(ratio, 0.9859, 0.01);
  EXPECT_LT(static_cast<double>(j["energy"]["balance_error_relative"]), 1e-4);  // measured 5.8e-6
  // the free edge moves inwards as well (the roof spreads at the crown and closes at the edge)
  EXPECT_LT(static_cast<double>(j["probes"][0]["displacement"][1]), 0.0);
  // history.csv carries the probe per step and the total support reaction: it carries the weight
  const tearlab::io::CsvTable h = tearlab::io::read_csv(out / "history.csv");
  ASSERT_GE(h.data.rows(), 2);
  const Eigen::VectorXd cz = h.column("probe1_uz"), rz = h.column("reaction_z");
  EXPECT_NEAR(cz[cz.size() - 1], uz, 1e-15);
  const double weight = 1e-4 * 90.0 * 25.0 * 25.0 * 40.0 * M_PI / 180.0;  // the quarter's self weight
  EXPECT_NEAR(rz[rz.size() - 1], weight, 1e-3 * weight);
  EXPECT_TRUE(fs::exists(out / "series.pvd"));
  fs::remove_all(out.parent_path());
}

TEST(ShellScenario, CantileverRolledUpByAnEndRotationClosesIntoACircle) {
  const fs::path out = scratch("rollup");
  const std::string sc = std::string(TEARLAB_SOURCE_DIR) + "/scenarios/shell_cantilever_rollup.toml";
  ASSERT_EQ(run("run " + sc + " --set solver.fem.mesh_size=0.25 --set solver.fem.band_size=0.25 --out " +
                    out.string(),
                out.string() + ".err"),
            0)
      << slurp(out.string() + ".err");
  const auto j = tearlab::io::read_json_file(out / "summary.json");
  const double L = 12.0;
  const auto& tip = j["probes"][0]["displacement"];
  const auto& mid = j["probes"][1]["displacement"];
  std::printf("roll-up: tip (%.5g, %.3g, %.3g), mid (%.5g, %.3g, %.5g); balance error %.3g of %.3g\n",
              static_cast<double>(tip[0]), static_cast<double>(tip[1]), static_cast<double>(tip[2]),
              static_cast<double>(mid[0]), static_cast<double>(mid[1]), static_cast<double>(mid[2]),
              static_cast<double>(j["energy"]["balance_error"]), static_cast<double>(j["energy"]["external_work"]));
  EXPECT_NEAR(static_cast<double>(tip[0]), -L, 0.002 * L);
  EXPECT_NEAR(static_cast<double>(tip[2]), 0.0, 0.002 * L);
  EXPECT_NEAR(static_cast<double>(mid[0]), -L / 2, 0.002 * L);
  EXPECT_NEAR(static_cast<double>(mid[2]), L / M_PI, 0.002 * L);
  // the rotating clamp's work is in the book: it balances the elastic energy (measured 2.0e-6 of
  // it: the trapezoidal rule over 20 steps of a nonlinear response)
  EXPECT_LT(static_cast<double>(j["energy"]["balance_error_relative"]), 1e-4);
  EXPECT_GT(static_cast<double>(j["energy"]["external_work"]), 0.0);
  fs::remove_all(out.parent_path());
}

TEST(ShellScenario, CantileverUnderAnEndMomentFollowsThePureBendingArcToAClosedCircle) {
  const fs::path out = scratch("moment");
  const std::string sc = std::string(TEARLAB_SOURCE_DIR) + "/scenarios/shell_cantilever_moment.toml";
  ASSERT_EQ(run("run " + sc + " --out " + out.string(), out.string() + ".err"), 0) << slurp(out.string() + ".err");
  const auto j = tearlab::io::read_json_file(out / "summary.json");
  EXPECT_EQ(j["exit_status"], "ok");
  const double L = 12.0;
  const tearlab::io::CsvTable h = tearlab::io::read_csv(out / "history.csv");
  const Eigen::VectorXd lam = h.column("load_factor"), ux = h.column("probe1_ux"), uz = h.column("probe1_uz");
  ASSERT_EQ(lam.size(), 21);  // lambda = 0 and the 20 steps
  const double worst = worst_arc_distance(lam, ux, uz, L);
  const auto& tip = j["probes"][0]["displacement"];
  const auto& mid = j["probes"][1]["displacement"];
  std::printf("end moment: largest tip distance from the arc %.4f L; tip (%.5g, %.3g, %.3g), mid (%.5g, %.3g, %.5g); "
              "balance error %.3g of %.3g\n",
              worst, static_cast<double>(tip[0]), static_cast<double>(tip[1]), static_cast<double>(tip[2]),
              static_cast<double>(mid[0]), static_cast<double>(mid[1]), static_cast<double>(mid[2]),
              static_cast<double>(j["energy"]["balance_error"]), static_cast<double>(j["energy"]["external_work"]));
  EXPECT_LT(worst, 0.0075);  // measured 0.0050
  EXPECT_NEAR(static_cast<double>(tip[0]), -L, 0.006 * L);
  EXPECT_NEAR(static_cast<double>(tip[2]), 0.0, 0.006 * L);
  EXPECT_NEAR(static_cast<double>(mid[0]), -L / 2, 0.006 * L);
  EXPECT_NEAR(static_cast<double>(mid[2]), L / M_PI, 0.006 * L);
  // the moment's work is in the book and equals the bending energy 1/2 EI (2 pi)^2 / L
  const double EI = 1.0 * 1.0 * 1e-3 / 12, U_ref = 0.5 * EI * 4 * M_PI * M_PI / L;
  EXPECT_LT(static_cast<double>(j["energy"]["balance_error_relative"]), 1e-3);  // measured 5.0e-4
  EXPECT_NEAR(static_cast<double>(j["energy"]["external_work"]), U_ref, 0.01 * U_ref);
  fs::remove_all(out.parent_path());
}

// An edge moment on a node group without boundary edges (known only once the mesh exists, so not in
// the parser's corpus): exit code 2, one line naming the file and the key, no output directory.
TEST(ShellScenario, EdgeMomentOnAGroupWithoutBoundaryEdgesIsBadInput) {
  const fs::path out = scratch("moment_bad");
  const fs::path sc = out.parent_path() / "moment_bad.toml";
  std::ofstream(sc) << "[sheet]\nlength = 40.0\nwidth = 10.0\nnotch_length = 0.0\n"
                       "[shell]\nenabled = true\nclamped = [\"x0\"]\nedge_moment = 1e-4\n"
                       "edge_moment_groups = [\"notch\"]\n"
                       "[solver]\nkind = \"fem\"\n[solver.fem]\nmesh_size = 2.0\nband_size = 2.0\n";
  const fs::path err = out.string() + ".err";
  EXPECT_EQ(run("run " + sc.string() + " --out " + out.string(), err), 2);
  const std::string msg = slurp(err);
  EXPECT_NE(msg.find(sc.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("key 'shell.edge_moment_groups'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("no boundary edge"), std::string::npos) << msg;
  EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 1) << msg;
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(out.parent_path());
}

TEST(ShellScenario, PinchedHemisphereQuarterModelFromPhysicalPointsFollowsSze) {
  const fs::path out = scratch("hemisphere");
  const std::string sc = std::string(TEARLAB_SOURCE_DIR) + "/scenarios/shell_pinched_hemisphere.toml";
  ASSERT_EQ(run("run " + sc + " --out " + out.string(), out.string() + ".err"), 0) << slurp(out.string() + ".err");
  // Sze, Liu & Lo (2004), table of problem (iv): outward displacement of A, inward of B, at
  // P / P_max = 0.05, 0.10, .., 1.00
  const double A[20] = {0.855, 1.499, 1.969, 2.321, 2.596, 2.819, 3.002, 3.158, 3.291, 3.406,
                        3.508, 3.598, 3.678, 3.750, 3.816, 3.875, 3.929, 3.979, 4.025, 4.067};
  const double B[20] = {0.955, 1.840, 2.604, 3.261, 3.833, 4.339, 4.790, 5.196, 5.565, 5.902,
                        6.212, 6.497, 6.761, 7.006, 7.234, 7.448, 7.647, 7.835, 8.011, 8.178};
  const tearlab::io::CsvTable h = tearlab::io::read_csv(out / "history.csv");
  const Eigen::VectorXd lam = h.column("load_factor"), ua = h.column("probe1_ux"), ub = h.column("probe2_uy");
  ASSERT_EQ(lam.size(), 21);
  double worst_a = 0, worst_b = 0;
  for (int k = 0; k < 20; ++k) {
    EXPECT_NEAR(lam[k + 1], 0.05 * (k + 1), 1e-12);
    worst_a = std::max(worst_a, std::abs(ua[k + 1] / A[k] - 1));
    worst_b = std::max(worst_b, std::abs(-ub[k + 1] / B[k] - 1));
  }
  std::printf("pinched hemisphere: largest error against Sze at A %.2f %%, at B %.2f %%; at P_max A %.4f, B %.4f\n",
              100 * worst_a, 100 * worst_b, ua[20], -ub[20]);
  EXPECT_LT(worst_a, 0.01);  // measured 0.76 % (largest of A and B)
  EXPECT_LT(worst_b, 0.01);
  // the two forces are opposite and equal: the supports carry no net force along z
  const auto j = tearlab::io::read_json_file(out / "summary.json");
  EXPECT_EQ(j["exit_status"], "ok");
  EXPECT_LT(static_cast<double>(j["energy"]["balance_error_relative"]), 5e-3);  // measured 1.7e-3
  fs::remove_all(out.parent_path());
}

TEST(ShellScenario, CantileverUnderAnEndShearFollowsSzeOnAFrontalDelaunayMesh) {
  const fs::path out = scratch("cantilever");
  const std::string sc = std::string(TEARLAB_SOURCE_DIR) + "/scenarios/shell_cantilever_shear.toml";
  ASSERT_EQ(run("run " + sc + " --out " + out.string(), out.string() + ".err"), 0) << slurp(out.string() + ".err");
  // Sze, Liu & Lo (2004), table of problem (i): W and -U at P / P_max = 0.05, 0.10, .., 1.00
  const double W[20] = {0.663, 1.309, 1.922, 2.493, 3.015, 3.488, 3.912, 4.292, 4.631, 4.933,
                        5.202, 5.444, 5.660, 5.855, 6.031, 6.190, 6.335, 6.467, 6.588, 6.698};
  const double U[20] = {0.026, 0.103, 0.224, 0.381, 0.563, 0.763, 0.971, 1.184, 1.396, 1.604,
                        1.807, 2.002, 2.190, 2.370, 2.541, 2.705, 2.861, 3.010, 3.151, 3.286};
  const tearlab::io::CsvTable h = tearlab::io::read_csv(out / "history.csv");
  const Eigen::VectorXd lam = h.column("load_factor"), ux = h.column("probe1_ux"), uz = h.column("probe1_uz");
  ASSERT_EQ(lam.size(), 21);
  double worst_w = 0, worst_u = 0;
  for (int k = 0; k < 20; ++k) {
    worst_w = std::max(worst_w, std::abs(uz[k + 1] / W[k] - 1));
    // the table's 0.026 at 0.05 P carries a rounding of 1.9 %: compared within that rounding
    const double rounding = 0.0005 / U[k];
    worst_u = std::max(worst_u, std::max(0.0, std::abs(-ux[k + 1] / U[k] - 1) - rounding));
  }
  std::printf("cantilever: largest error against Sze: W %.2f %%, -U %.2f %% (beyond the table's rounding); "
              "at P_max W %.4f, -U %.4f\n",
              100 * worst_w, 100 * worst_u, uz[20], -ux[20]);
  EXPECT_LT(worst_w, 0.01);  // measured 0.11 %
  EXPECT_LT(worst_u, 0.01);  // measured 0.20 % (0.42 % with the potential's line search)
  fs::remove_all(out.parent_path());
}

TEST(ShellScenario, SlitAnnularPlateFollowsSzeWithinOnePercent) {
  const fs::path out = scratch("slit");
  const std::string sc = std::string(TEARLAB_SOURCE_DIR) + "/scenarios/shell_slit_annular_plate.toml";
  ASSERT_EQ(run("run " + sc + " --out " + out.string(), out.string() + ".err"), 0) << slurp(out.string() + ".err");
  // Sze, Liu & Lo (2004), table of problem (iii): W_A (r = 6) and W_B (r = 10) of the loaded edge
  const double L[11] = {0.025, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
  const double A[11] = {1.305, 4.277, 6.725, 8.340, 9.529, 10.468, 11.257, 11.970, 12.642, 13.282, 13.891};
  const double B[11] = {1.789, 5.876, 9.160, 11.213, 12.661, 13.768, 14.674, 15.469, 16.202, 16.886, 17.528};
  const tearlab::io::CsvTable h = tearlab::io::read_csv(out / "history.csv");
  const Eigen::VectorXd lam = h.column("load_factor"), wa = h.column("probe1_uz"), wb = h.column("probe2_uz");
  double worst_a = 0, worst_b = 0;
  int found = 0;
  for (int k = 0; k < 11; ++k)
    for (Eigen::Index r = 0; r < lam.size(); ++r)
      if (std::abs(lam[r] - L[k]) < 1e-9) {
        ++found;
        worst_a = std::max(worst_a, std::abs(wa[r] / A[k] - 1));
        worst_b = std::max(worst_b, std::abs(wb[r] / B[k] - 1));
      }
  ASSERT_EQ(found, 11) << "every tabulated level is a load step";
  std::printf("slit annular plate: largest error against Sze: W_A %.2f %%, W_B %.2f %%; at q_max %.4f, %.4f\n",
              100 * worst_a, 100 * worst_b, wa[lam.size() - 1], wb[lam.size() - 1]);
  EXPECT_LT(worst_a, 0.01);  // measured 0.74 %
  EXPECT_LT(worst_b, 0.01);  // measured 0.58 %
  fs::remove_all(out.parent_path());
}

// The roll-up by an end moment on gmsh's Frontal-Delaunay mesh of the plain rectangle (no
// sheet.mesh_file) with the shared-gradient curvature at element size 0.125: every step's tip
// against the pure-bending arc. Measured: largest distance 0.34 % of L (the mid-edge average and
// the quadratic patch stop before lambda = 1 on these meshes, docs/fem.md).
TEST(ShellScenario, CantileverUnderAnEndMomentOnAFrontalDelaunayMeshWithTheSharedGradient) {
  const fs::path out = scratch("moment_frontal");
  const std::string sc = std::string(TEARLAB_SOURCE_DIR) + "/scenarios/shell_cantilever_moment.toml";
  ASSERT_EQ(run("run " + sc + " --set 'sheet.mesh_file=\"\"' --set solver.fem.bending=shared_gradient --set "
                "solver.fem.mesh_size=0.125 --set solver.fem.band_size=0.125 --out " + out.string(),
                out.string() + ".err"),
            0)
      << slurp(out.string() + ".err");
  const double L = 12.0;
  const tearlab::io::CsvTable h = tearlab::io::read_csv(out / "history.csv");
  const Eigen::VectorXd lam = h.column("load_factor"), ux = h.column("probe1_ux"), uz = h.column("probe1_uz");
  ASSERT_EQ(lam.size(), 21);
  const double worst = worst_arc_distance(lam, ux, uz, L);
  std::printf("end moment, Frontal-Delaunay, shared gradient: largest tip distance from the arc %.4f L\n", worst);
  EXPECT_LT(worst, 0.01);  // measured 0.0034
  fs::remove_all(out.parent_path());
}
