// `tearlab compare` and `tearlab validate` as a user runs them: two finished directories compared,
// a scenario run by both solvers (the FEM may refuse or fail: the command says so, keeps the
// lattice run and reuses it on the next call), a run stopped at its time limit and resumed, bad
// options with exit code 2.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "io/json_summary.hpp"
#include "tests/app/cli_harness.hpp"

namespace fs = std::filesystem;

namespace {

using tearlab::test::run_cli;
using tearlab::test::slurp;
using Result = tearlab::test::CliResult;

class CompareCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("tearlab_test_compare_" + std::string(info->name()) + "_" +
                                        std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path dir_;
};

// A tiny lattice run: 30 h x 16 h sheet, D = 4 h, 6 h of travel (about a second on one thread).
const std::string kTiny = std::string(TEARLAB_SOURCE_DIR) +
                          "/validation/cases/cylinder.toml --set sheet.length=30 --set sheet.width=16 "
                          "--set sheet.notch_length=8 --set tool.diameter=4 --set tool.start=[-3.0,0.0,0.0] "
                          "--set tool.travel=6";

TEST_F(CompareCli, TwoRunDirectoriesOfOneSolver) {
  for (const char* seed : {"1", "2"}) {
    const Result r = run_cli("run " + kTiny + " --set sheet.seed=" + seed + " --threads 1 --quiet --out " +
                                 (dir_ / (std::string("seed") + seed)).string(),
                             dir_ / "cli");
    ASSERT_EQ(r.code, 0) << r.err;
  }
  const fs::path out = dir_ / "cmp";
  const Result r = run_cli("compare " + (dir_ / "seed1").string() + " " + (dir_ / "seed2").string() + " --out " +
                               out.string() + " --no-plots",
                           dir_ / "cli");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("crack-path distance: mean"), std::string::npos) << r.out;
  const auto j = tearlab::io::read_json_file(out / "comparison.json");
  EXPECT_EQ(j["a"]["label"], "lattice (seed1)");
  EXPECT_EQ(j["b"]["label"], "lattice (seed2)");
  EXPECT_TRUE(j["a"]["energy"].contains("tool_work")) << j["a"]["energy"].dump();
  EXPECT_TRUE(fs::exists(out / "comparison.csv"));
  EXPECT_NE(slurp(out / "comparison.md").find("| morphology |"), std::string::npos);
  // the inputs are only read
  EXPECT_FALSE(fs::exists(dir_ / "seed1" / "metrics.json"));
}

TEST_F(CompareCli, ScenarioWithBothSolvers) {
  // each solver run is limited to 15 s (the tiny lattice run takes a second or two)
  const fs::path out = dir_ / "both";
  const std::string cmd = "compare " + kTiny + " --out " + out.string() + " --no-plots --timeout 15";
  const Result r = run_cli(cmd, dir_ / "cli");
  EXPECT_TRUE(fs::exists(out / "lattice" / "summary.json"));
  EXPECT_EQ(tearlab::io::read_json_file(out / "lattice" / "summary.json")["exit_status"], "ok");
  const std::string md = slurp(out / "comparison.md");
  if (r.code == 0) {
    const auto j = tearlab::io::read_json_file(out / "comparison.json");
    EXPECT_EQ(j["a"]["solver"], "lattice");
    EXPECT_EQ(j["b"]["solver"], "fem");
  } else {
    // the FEM refused (2) or failed (1): said on stderr and in comparison.md, the lattice run kept
    EXPECT_TRUE(r.code == 1 || r.code == 2) << r.code << r.err;
    EXPECT_NE(r.err.find("tearlab: error: compare: the fem run"), std::string::npos) << r.err;
    EXPECT_NE(md.find(r.code == 2 ? "- fem: not run: " : "- fem: failed: "), std::string::npos) << md;
    EXPECT_NE(md.find("- lattice: ok"), std::string::npos) << md;
    EXPECT_FALSE(fs::exists(out / "comparison.json"));
  }
  // a second call reuses the finished lattice run
  const Result again = run_cli(cmd, dir_ / "cli");
  EXPECT_EQ(again.code, r.code);
  EXPECT_NE(again.out.find("lattice: reusing the finished run"), std::string::npos) << again.out;
  // another override is another run
  const Result other = run_cli("compare " + kTiny + " --set tool.friction=0.1 --out " + out.string() +
                                   " --no-plots --timeout 15",
                               dir_ / "cli");
  EXPECT_EQ(other.out.find("lattice: reusing"), std::string::npos) << other.out;
}

TEST_F(CompareCli, BadInputIsExitCodeTwo) {
  Result r = run_cli("compare " + (dir_ / "missing").string() + " " + dir_.string(), dir_ / "cli");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("not a directory"), std::string::npos) << r.err;
  r = run_cli("compare " + dir_.string(), dir_ / "cli");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("give one scenario file"), std::string::npos) << r.err;
  r = run_cli("compare " + (dir_ / "none.toml").string(), dir_ / "cli");
  EXPECT_EQ(r.code, 2) << r.err;
  r = run_cli("validate --quick --cases no_such_case --out " + (dir_ / "v").string(), dir_ / "cli");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no case 'no_such_case' in the quick plan"), std::string::npos) << r.err;
  r = run_cli("validate --quick --solvers lattice,abaqus", dir_ / "cli");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unknown solver 'abaqus'"), std::string::npos) << r.err;
  r = run_cli("validate --quick --list", dir_ / "cli");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("cylinder_D12_rinf"), std::string::npos);
  EXPECT_NE(r.out.find("[golden]"), std::string::npos);
  // the phase diagram's options: a grid and seeds as the user gives them, each bad value named
  r = run_cli("validate --quick --list --cases phase --seeds 3 --phase-D 6,12 --phase-ratio inf,0.5", dir_ / "cli");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("cylinder_D6_r0.5_seed3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--set sheet.seed=3"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("blade_w15"), std::string::npos) << r.out;  // 'phase': the grid only
  EXPECT_EQ(r.out.find("cylinder_D12_r0.025"), std::string::npos) << r.out;
  r = run_cli("validate --quick --list --phase-D 30", dir_ / "cli");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--phase-D"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("D = 30 h"), std::string::npos) << r.err;
  r = run_cli("validate --quick --list --phase-ratio 0.5,half", dir_ / "cli");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--phase-ratio"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'half' is not a number"), std::string::npos) << r.err;
  r = run_cli("validate --quick --list --seeds 11", dir_ / "cli");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--seeds"), std::string::npos) << r.err;
  r = run_cli("validate --quick --list --seeds 2 --set sheet.seed=4", dir_ / "cli");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("sheet.seed"), std::string::npos) << r.err;
}

TEST_F(CompareCli, ValidateStopsAtTheTimeLimitAndResumes) {
  // the brittle cone case (seconds) with a 2 s limit: SIGTERM, the lattice checkpoints and stops
  const std::string v = "validate --quick --cases cone_rinf --solvers lattice --no-plots --out " + (dir_ / "v").string();
  const Result first = run_cli(v + " --case-timeout 2", dir_ / "cli");
  EXPECT_EQ(first.code, 1) << first.out << first.err;  // a lattice run failed
  EXPECT_NE(first.out.find("stopped at the time limit of 2 s"), std::string::npos) << first.out;
  const fs::path run = dir_ / "v" / "runs" / "cone_rinf" / "lattice";
  const bool interrupted =
      fs::exists(run / "summary.json") &&
      tearlab::io::read_json_file(run / "summary.json").value("exit_status", "") == "interrupted";
  // the next call continues (or, stopped before the first step, reruns) it to the end
  const Result second = run_cli(v, dir_ / "cli");
  EXPECT_EQ(second.code, 0) << second.out << second.err;
  EXPECT_EQ(tearlab::io::read_json_file(run / "summary.json")["exit_status"], "ok");
  const std::string log = slurp(run / "log.txt");  // the run log says how each part started
  if (interrupted) {
    EXPECT_NE(log.find("tearlab resume"), std::string::npos) << log;
  }
  EXPECT_TRUE(fs::exists(dir_ / "v" / "report.md"));
  EXPECT_TRUE(fs::exists(run / "metrics.json"));
  // a third call reuses the finished run
  const Result third = run_cli(v, dir_ / "cli");
  EXPECT_EQ(third.code, 0);
  EXPECT_NE(third.out.find("cone_rinf.lattice: reusing the finished run"), std::string::npos) << third.out;
  // with the figures: report.md shows the run's last frame drawn by `tearlab render`
  const std::string with_plots = "validate --quick --cases cone_rinf --solvers lattice --out " + (dir_ / "v").string();
  const Result fourth = run_cli(with_plots, dir_ / "cli");
  EXPECT_EQ(fourth.code, 0) << fourth.out << fourth.err;
  const fs::path picture = dir_ / "v" / "figures" / "render_cone_rinf_lattice.png";
  ASSERT_TRUE(fs::exists(picture)) << fourth.err;
  EXPECT_GT(fs::file_size(picture), 5000u);
  EXPECT_NE(slurp(dir_ / "v" / "report.md").find("](figures/render_cone_rinf_lattice.png)"), std::string::npos);
}

}  // namespace
