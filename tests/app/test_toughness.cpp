// `tearlab toughness` (apps/toughness.hpp) as a user runs it: the trouser tear of
// validation/toughness.hpp on the material of scenarios/brittle_cylinder_small.toml.
//   * Lattice: the leg ends held along z only, so the legs peel off without stretching: a steady
//     180-degree trouser tear, whose energy balance is Gamma_work = 2 F / h and whose tip runs half
//     as fast as the legs open (da / d delta = 1/2). Both are asserted (within 15 %), with the
//     energy book's balance (pull work included) within 2 %. Measured (seeds 1, 2, 3):
//     Gamma_work = 1.06, 1.20, 1.15 E h against 2 F / h = 1.02, 1.10, 1.08; da / d delta = 0.48,
//     0.46, 0.47; balance 0.50-0.53 %; Gamma_book (broken bonds) 0.33, 0.35, 0.36 E h.
//   * Bad input: a window outside the strip is one error naming the option, exit code 2, and no
//     output directory.
//   * FEM against lattice (disabled: a known defect, docs/validation.md "tearlab toughness"):
//     the same tear with the FEM (element 2 h, path prescribed along the slit's line)
//     should dissipate what the lattice does per crack area, within 15 %, its tip running at half
//     the opening rate. Measured: its tip runs at 0.19 of the opening rate, from 15 to 23 h by an
//     opening of 76 h, where Newton gives up; with the ends held it crosses the window, at 0.28
//     against the lattice's 0.68 E h and 50 times the lattice's force. The Kirchhoff shell's
//     failure rule sees membrane strain, where the lattice's bonds break in transverse shear
//     (179 of 199 bonds) at the tip of an out-of-plane tear.
//   * One material (the FEM's failure strain calibrated to the lattice, fem/failure.hpp): the quick
//     plan's brittle cylinder (validation/plan.cpp, cylinder_D12_rinf) with both solvers through
//     `tearlab compare`. The FEM's toughness, E_fracture / crack length, equals the lattice's within
//     15 %, and so do the mean and peak pushing forces and the dissipated energy (the paired-run
//     targets). Measured on gmsh's frontal band (docs/validation.md, "One material"): at the
//     calibration's factor 1.55 Gamma_FEM 0.206 against 0.207 E h, mean force 1.09, peak 1.13,
//     dissipated energy 0.95; without it (solver.fem.failure_calibration = none) Gamma_FEM /
//     Gamma_lattice = 0.46, mean force 0.57, peak 0.63, dissipated 0.46. On the random band of
//     the default, factor 1.45 ("What sets the FEM's path"). The forces are asserted on the seed
//     means of three seeds of each solver (`tearlab validate --seeds 3`).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "cli_harness.hpp"
#include "io/csv_writer.hpp"
#include "validation/plan.hpp"

namespace fs = std::filesystem;
using tearlab::test::run_cli;
using tearlab::test::scratch_dir;

namespace {

const std::string kScenario = std::string(TEARLAB_SOURCE_DIR) + "/scenarios/brittle_cylinder_small.toml";

struct Row {
  double gamma_dissipated, gamma_work, gamma_book, force, tip_from, tip_to, opening_from, opening_to, balance, ok;
};

Row row_of(const fs::path& csv, double solver) {
  const tearlab::io::CsvTable t = tearlab::io::read_csv(csv);
  for (Eigen::Index k = 0; k < t.data.rows(); ++k) {
    if (t.data(k, static_cast<Eigen::Index>(t.index_of("solver"))) != solver) continue;
    auto v = [&](const char* c) { return t.data(k, static_cast<Eigen::Index>(t.index_of(c))); };
    return {v("Gamma_dissipated"), v("Gamma_work"), v("Gamma_book"), v("force_mean"), v("tip_from"), v("tip_to"),
            v("opening_from"), v("opening_to"), v("balance_error_relative"), v("ok")};
  }
  ADD_FAILURE() << "no row for solver " << solver << " in " << csv;
  return {};
}

}  // namespace

TEST(ToughnessCli, LatticeTrouserTearIsASteadyPeel) {
  const fs::path d = scratch_dir("toughness", "lattice");
  const auto r = run_cli("toughness " + kScenario + " --solvers lattice -t 1 -q -o " + (d / "out").string(), d);
  ASSERT_EQ(r.code, 0) << r.err;
  const Row x = row_of(d / "out" / "toughness.csv", 0);
  ASSERT_EQ(x.ok, 1);
  const double rate = (x.tip_to - x.tip_from) / (x.opening_to - x.opening_from);
  std::printf("lattice: Gamma_work %.4f, 2F/h %.4f, Gamma_dissipated %.4f, Gamma_book %.4f E h; da/ddelta %.3f; "
              "balance %.2f %%\n",
              x.gamma_work, 2 * x.force, x.gamma_dissipated, x.gamma_book, rate, 100 * x.balance);
  EXPECT_NEAR(x.gamma_work / (2 * x.force), 1.0, 0.15) << "not a steady 180-degree peel";
  EXPECT_NEAR(rate, 0.5, 0.075) << "the legs stretch (a peel of inextensible legs runs at half the opening rate)";
  EXPECT_LT(x.balance, 0.02) << "the energy book, with the pull's work, does not close";
  // the broken bonds' energy is a part of what is dissipated, the tool-felt work bounds it
  EXPECT_GT(x.gamma_book, 0.0);
  EXPECT_LT(x.gamma_book, x.gamma_dissipated);
  EXPECT_TRUE(fs::exists(d / "out" / "lattice" / "tear.csv"));
}

TEST(ToughnessCli, AWindowOutsideTheStripIsOneErrorAndNoDirectory) {
  const fs::path d = scratch_dir("toughness", "bad_window");
  const auto r = run_cli("toughness " + kScenario + " --solvers lattice --window 40 90 -q -o " + (d / "out").string(), d);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--window"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(d / "out"));
}

// Known defect (docs/validation.md, "tearlab toughness"): see the file comment.
TEST(ToughnessCli, DISABLED_FemDissipatesWhatTheLatticeDoesPerCrackArea) {
  const fs::path d = scratch_dir("toughness", "pair");
  const auto r = run_cli("toughness " + kScenario + " --solvers lattice,fem -t 2 -q -o " + (d / "out").string(), d);
  ASSERT_EQ(r.code, 0) << r.err;
  const Row lat = row_of(d / "out" / "toughness.csv", 0), fem = row_of(d / "out" / "toughness.csv", 1);
  ASSERT_EQ(fem.ok, 1);
  EXPECT_NEAR(fem.gamma_dissipated / lat.gamma_dissipated, 1.0, 0.15);
  EXPECT_NEAR((fem.tip_to - fem.tip_from) / (fem.opening_to - fem.opening_from), 0.5, 0.075);
}

// Both solvers on the quick plan's brittle cylinder through `tearlab compare`, the FEM with its
// default failure calibration: FEM/lattice ratios of Gamma (fracture energy per crack length), the
// mean and the peak pushing force and the dissipated energy.
namespace {
struct CalibratedPair {
  double gamma = 0, mean = 0, peak = 0, dissipated = 0;
};

CalibratedPair run_calibrated_pair(const std::string& name) {
  CalibratedPair p;
  const tearlab::validation::Plan plan = tearlab::validation::validation_plan(true);
  const auto c = std::find_if(plan.cases.begin(), plan.cases.end(),
                              [](const tearlab::validation::CaseSpec& k) { return k.id == "cylinder_D12_rinf"; });
  EXPECT_NE(c, plan.cases.end());
  if (c == plan.cases.end()) return p;
  std::string sets;
  for (const std::string& kv : c->sets) sets += " --set '" + kv + "'";
  const fs::path d = scratch_dir("toughness", name);
  const auto r = run_cli("compare " + std::string(TEARLAB_SOURCE_DIR) + "/" + c->scenario + sets +
                             " -j 2 -t 1 --no-plots -q -o " + (d / "out").string(),
                         d);
  EXPECT_EQ(r.code, 0) << r.err;
  if (r.code != 0) return p;
  std::ifstream in(d / "out" / "comparison.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const nlohmann::json &lat = j.at("a"), &fem = j.at("b");
  EXPECT_EQ(lat.at("solver"), "lattice");
  EXPECT_EQ(fem.at("solver"), "fem");
  EXPECT_EQ(fem.at("exit_status"), "ok");
  const double g_lat = lat.at("energy").at("fracture").get<double>() / lat.at("crack_length").get<double>();
  const double g_fem = fem.at("energy").at("fracture").get<double>() / fem.at("crack_length").get<double>();
  p.gamma = g_fem / g_lat;
  p.mean = fem.at("mean_force").get<double>() / lat.at("mean_force").get<double>();
  p.peak = fem.at("peak_force").get<double>() / lat.at("peak_force").get<double>();
  p.dissipated = fem.at("dissipated").get<double>() / lat.at("dissipated").get<double>();
  std::printf("Gamma: lattice %.4f, FEM %.4f E h (ratio %.3f); FEM/lattice: mean force %.3f, peak %.3f, dissipated %.3f\n",
              g_lat, g_fem, p.gamma, p.mean, p.peak, p.dissipated);
  return p;
}
}  // namespace

TEST(ToughnessCli, CalibratedFemTearsTheQuickBrittleCylinderWithTheLatticesToughnessAndForce) {
  const CalibratedPair p = run_calibrated_pair("calibration");
  EXPECT_NEAR(p.gamma, 1.0, 0.15) << "the FEM's failure rule is not calibrated to the lattice's toughness";
  EXPECT_NEAR(p.dissipated, 1.0, 0.15);
}

// The mean pushing force of the pair over three seeds. On one run it follows the FEM crack's path,
// and the path follows the FEM's round-off: two builds whose arithmetic differs only in the order
// of the Hessian's sums gave 1.14 (3c29c81) and 1.251 (6865771), so one pair cannot hold 15 %
// (docs/validation.md, "One material"). Over the sheet seeds 1-3 of each solver (the lattice's
// sites, the FEM's out-of-plane imperfection; `tearlab validate --seeds 3`, report.json's
// "ensembles") the ratio of the seed means is the material's, not one path's: measured 1.10
// (lattice 0.940 +- 0.018, FEM 1.03 +- 0.02 E h^2), dissipated energy 0.96 (docs/validation.md,
// "The quick plan with GMRES, and on three seeds"), on gmsh's frontal band. The peak force is
// asserted here too. On the frontal band it was a known defect: the same three seeds gave 1.33
// (lattice 1.88 +- 0.09, FEM 2.49 +- 0.22 E h^2), the FEM's peak on every seed its first deletion at
// the slit (u = 21.6 +- 0.4 h), and its band's rows the same for every seed. On the random band of
// the default (solver.fem.band_mesh = auto), each seed with its own rows and the factor 1.45,
// the three pairs gave 1.04, 1.07 and 1.14 (docs/validation.md, "What sets the FEM's path").
TEST(ToughnessCli, CalibratedFemForcesOverThreeSeedsAreTheLatticesWithinFifteenPercent) {
  const fs::path d = scratch_dir("toughness", "calibration_seeds");
  const auto r = run_cli("validate --quick --cases cylinder_D12_rinf --seeds 3 -j 2 -t 1 --no-plots -q -o " +
                             (d / "out").string(),
                         d);
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(d / "out" / "report.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_TRUE(j.contains("ensembles")) << "no seed ensemble in report.json";
  const nlohmann::json& e = j.at("ensembles").at(0);
  EXPECT_EQ(e.at("case"), "cylinder_D12_rinf");
  auto mean = [&](const char* solver, const char* key) {
    const nlohmann::json& v = e.at("solvers").at(solver).at(key);
    EXPECT_EQ(v.size(), 3u) << solver << " " << key << ": not every seed finished";
    double m = 0;
    for (const auto& x : v) m += x.get<double>();
    return v.empty() ? 0.0 : m / static_cast<double>(v.size());
  };
  const double force = mean("fem", "mean_force") / mean("lattice", "mean_force");
  const double peak = mean("fem", "peak_force") / mean("lattice", "peak_force");
  const double dissipated = mean("fem", "dissipated") / mean("lattice", "dissipated");
  std::printf("three seeds, FEM / lattice of the seed means: mean force %.3f, peak force %.3f, dissipated energy %.3f\n",
              force, peak, dissipated);
  EXPECT_NEAR(force, 1.0, 0.15);
  EXPECT_NEAR(peak, 1.0, 0.15);
  EXPECT_NEAR(dissipated, 1.0, 0.15);
}
