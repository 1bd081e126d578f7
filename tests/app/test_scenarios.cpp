// The paper's experiments at reduced size, run end to end as a user runs them, with assertions
// on the outcome (validation metrics of tearlab analyse). Label: scenario (minutes each).
//
//   ctest -L scenario --output-on-failure
//
// brittle_cylinder_small (Fig. 2a at 1/4 scale): one crack, which changes side of the centre
// line at least twice, and an energy budget that closes within 1 % of the tool work. Run on one
// thread, so that the trajectory is the reproducible one of the figures in docs/results.md.
//
// ductile_cylinder_small (Fig. 2c at 1/4 scale), first 150 h of travel: two crack fronts with the
// tongue between them.
//
// perforation_cone_small (Fig. 4b) with four radial cuts started: four petals along them.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <system_error>

#include "cli_harness.hpp"
#include "io/json_summary.hpp"

namespace fs = std::filesystem;
using tearlab::test::run_cli;

namespace {
std::string scenario_path(const std::string& file) { return std::string(TEARLAB_SOURCE_DIR) + "/scenarios/" + file; }

// One paper scenario run on one thread (the reproducible trajectory of docs/results.md) and
// analysed as a user would: `tearlab run SCENARIO ARGS`, then `tearlab analyse` (through the CLI
// harness). The scratch directory is removed by the destructor; `error` holds the failing
// command's stderr.
struct AnalysedRun {
  fs::path out;
  nlohmann::json summary, metrics;
  bool ok = false;
  std::string error;

  AnalysedRun(const std::string& tag, const std::string& scenario, const std::string& args = "")
      : out(tearlab::test::scratch_dir("scenario", tag)) {
    const auto run = run_cli("run " + scenario_path(scenario) + args + " --threads 1 --quiet --out " +
                                 (out / "run").string(),
                             out);
    if (run.code != 0) {
      error = "tearlab run: exit " + std::to_string(run.code) + ": " + run.err;
      return;
    }
    const auto an = run_cli("analyse " + (out / "run").string() + " --quiet", out);
    if (an.code != 0) {
      error = "tearlab analyse: exit " + std::to_string(an.code) + ": " + an.err;
      return;
    }
    summary = tearlab::io::read_json_file(out / "run" / "summary.json");
    metrics = tearlab::io::read_json_file(out / "run" / "metrics.json");
    ok = true;
  }
  ~AnalysedRun() {
    fs::remove_all(out);
    std::error_code ec;
    fs::remove(out.parent_path(), ec);  // the suite's directory, if nothing else is left in it
  }
  AnalysedRun(const AnalysedRun&) = delete;
  AnalysedRun& operator=(const AnalysedRun&) = delete;
};
}  // namespace

TEST(PaperScenario, BrittleCylinderSmallTearsOneOscillatingCrack) {
  const AnalysedRun run("brittle", "brittle_cylinder_small.toml");
  ASSERT_TRUE(run.ok) << run.error;
  const auto& summary = run.summary;
  const auto& m = run.metrics;
  EXPECT_EQ(summary["exit_status"], "ok");
  EXPECT_LT(static_cast<double>(summary["energy"]["balance_error_relative"]), 0.01);
  EXPECT_EQ(static_cast<int>(m["cracks"]["count"]), 1) << m["cracks"].dump();
  EXPECT_GE(static_cast<int>(m["oscillation"]["side_changes"]), 2) << m["oscillation"].dump();
  EXPECT_EQ(m["morphology"]["label"], "oscillatory") << m["morphology"].dump();
  // the crack runs with the tool through most of its travel (250 h, the tool front ends at 249 h)
  EXPECT_GT(static_cast<double>(m["cracks"]["total_length"]), 150.0);
  std::printf("brittle_cylinder_small: %s; lambda/D = %.2f, A/D = %.3f, Gamma/(E h) = %.3f\n",
              m["morphology"]["reason"].get<std::string>().c_str(),
              static_cast<double>(m["oscillation"]["wavelength_over_D"]),
              static_cast<double>(m["oscillation"]["amplitude_over_D"]),
              static_cast<double>(m["toughness"]["Gamma"]));
}

// ductile_cylinder_small (Fig. 2c at 1/4 scale, sigma_y/E = gamma_s/40) over its first 150 h of
// travel: two crack fronts, parallel, with the tongue between them (folded ahead of the tool, in
// a concertina when the force is periodic); dissipation mostly plastic. One thread, as above.
TEST(PaperScenario, DuctileCylinderSmallTearsTwoCracksAndATongue) {
  const AnalysedRun run("ductile", "ductile_cylinder_small.toml", " --set tool.travel=150");
  ASSERT_TRUE(run.ok) << run.error;
  const auto& summary = run.summary;
  const auto& m = run.metrics;
  EXPECT_EQ(summary["exit_status"], "ok");
  // measured 1.1 % on this run (the brittle run: 0.4 %)
  EXPECT_LT(static_cast<double>(summary["energy"]["balance_error_relative"]), 0.02);
  EXPECT_EQ(static_cast<int>(m["cracks"]["count"]), 2) << m["cracks"]["count"];
  EXPECT_GE(static_cast<double>(m["tongue"]["two_front_fraction"]), 0.6) << m["morphology"].dump();
  const std::string label = m["morphology"]["label"];
  EXPECT_TRUE(label == "concertina" || label == "two_crack_tongue") << m["morphology"].dump();
  // the tongue is of the tool's size (the cracks run along its flanks), not a strip of the crushed sheet
  const double w = m["tongue"]["mean_width"], D = 25.0;
  EXPECT_GT(w, 0.5 * D);
  EXPECT_LT(w, 1.5 * D);
  EXPECT_GT(static_cast<double>(m["toughness"]["plastic_fraction"]), 0.9);
  std::printf("ductile_cylinder_small (150 h): %s; tongue width %.1f h, fold wavelength %.1f h, c_lambda = %.2f, "
              "Gamma/(E h) = %.3f\n",
              m["morphology"]["reason"].get<std::string>().c_str(), w,
              static_cast<double>(m["concertina"]["fold_wavelength"]),
              static_cast<double>(m["concertina"]["c_lambda"]), static_cast<double>(m["toughness"]["Gamma"]));
}

// perforation_cone_small (Fig. 4b, sigma_y/E = gamma_s/20) with four radial cuts of 5 h started
// from the cone's axis (sheet.cuts): four petals, one along each cut, that run well beyond the
// cuts. Without cuts the lattice tears three (the count is set at nucleation under the apex); with
// four started it tears the paper's four, at the least force of the counts tried (docs/results.md).
TEST(PaperScenario, DuctileConeWithFourStartedCracksTearsFourPetals) {
  const std::string cuts = "'sheet.cuts=[\"50, 0, 55, 0\", \"50, 0, 50, 5\", \"50, 0, 45, 0\", \"50, 0, 50, -5\"]'";
  const AnalysedRun run("cone", "perforation_cone_small.toml", " --set " + cuts);
  ASSERT_TRUE(run.ok) << run.error;
  const auto& summary = run.summary;
  const auto& m = run.metrics;
  EXPECT_EQ(summary["exit_status"], "ok");
  EXPECT_LT(static_cast<double>(summary["energy"]["balance_error_relative"]), 0.01);
  const auto& p = m["petals"];
  ASSERT_EQ(static_cast<int>(p["count"]), 4) << p.dump();
  for (std::size_t k = 0; k < 4; ++k) {
    // each petal along one cut (0, 90, 180, 270 degrees), its tip far beyond the cut's 5 h
    const double a = p["angles_deg"][k], off = std::remainder(a, 90.0);
    EXPECT_LT(std::abs(off), 15.0) << "petal at " << a << " degrees";
    EXPECT_GT(static_cast<double>(p["tip_radius"][k]), 15.0) << p.dump();
  }
  std::printf("perforation_cone_small with four cuts: petals at %s degrees, tips at %s h\n", p["angles_deg"].dump().c_str(),
              p["tip_radius"].dump().c_str());
}

// The FEM solver on the same experiment at a tiny size (60h x 24h sheet, D = 8h, 24h of travel,
// ~1300 triangles): runs to the end through `tearlab run --set solver.kind=fem`, deletes elements
// ahead of the tool, and writes the lattice's output formats (crack_path.csv, history.csv,
// series.pvd, summary.json with its energy book).
TEST(FemScenario, TinyBrittleCylinderRunsToTheEndAndTears) {
  const fs::path scratch = tearlab::test::scratch_dir("scenario", "fem");
  const fs::path out = scratch / "run";
  const std::string sc = scenario_path("brittle_cylinder_small.toml");
  const std::string sets =
      " --set solver.kind=fem --set sheet.length=60 --set sheet.width=24 --set sheet.notch_length=10"
      " --set tool.diameter=8 --set tool.start=[-4.5,0,0] --set tool.travel=24 --set solver.fem.mesh_size=3"
      " --set solver.fem.band_size=1.5 --set output.frame_interval=5";
  const auto r = run_cli("run " + sc + sets + " --threads 1 --quiet --out " + out.string(), scratch);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto summary = tearlab::io::read_json_file(out / "summary.json");
  EXPECT_EQ(summary["exit_status"], "ok");
  EXPECT_EQ(summary["solver"], "fem");
  EXPECT_NEAR(static_cast<double>(summary["tool_travel"]), 24.0, 1e-9);
  EXPECT_GE(static_cast<int>(summary["deleted_elements"]), 10);
  // The energy book of the default dynamic run (backward Euler, the release of each deletion
  // carried by the next steps) closes to the solver tolerance: the integrator's numerical
  // dissipation is booked from its exact energy identity (fem/shell_solver.hpp), so what is left
  // is bookkeeping (measured 1.2e-8 E h^3 of 10 E h^3). A wrong account (the mass that deleted faces
  // take away, the end-point work of the tool) shows at the size of the released energy.
  EXPECT_LT(static_cast<double>(summary["energy"]["balance_error_relative"]), 1e-6);
  EXPECT_GT(static_cast<double>(summary["energy"]["tool_work"]), 0.0);
  EXPECT_GT(static_cast<double>(summary["energy"]["fracture"]), 0.0);
  EXPECT_GT(static_cast<double>(summary["energy"]["numerical_dissipation"]), 0.0);
  auto count_rows = [](const fs::path& p) {
    std::ifstream in(p);
    std::string line;
    int n = 0;
    while (std::getline(in, line))
      if (!line.empty() && line[0] != '#') ++n;
    return n - 1;  // header
  };
  EXPECT_GE(count_rows(out / "crack_path.csv"), 10);
  EXPECT_GE(count_rows(out / "history.csv"), 20);
  EXPECT_TRUE(fs::exists(out / "series.pvd"));
  const auto& en = summary["energy"];
  std::printf("fem tiny cylinder: %d elements deleted, %d Newton iterations; tool work %.4g = fracture %.4g + friction "
              "%.4g + damping %.4g + numerical %.4g + elastic %.4g + kinetic %.4g; balance error %.3g %%\n",
              static_cast<int>(summary["deleted_elements"]), static_cast<int>(summary["newton_iterations"]),
              static_cast<double>(en["tool_work"]), static_cast<double>(en["fracture"]),
              static_cast<double>(en["friction"]), static_cast<double>(en["damping"]),
              static_cast<double>(en["numerical_dissipation"]), static_cast<double>(en["elastic"]),
              static_cast<double>(en["kinetic"]), 100 * static_cast<double>(en["balance_error_relative"]));
  fs::remove_all(scratch.parent_path());
}
