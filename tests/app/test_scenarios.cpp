// The paper's experiments at reduced size, run end to end as a user runs them, with assertions
// on the outcome (validation metrics of tearlab analyse). Label: scenario (minutes each).
//
//   ctest -L scenario --output-on-failure
//
// brittle_cylinder_small (Fig. 2a at 1/4 scale): one crack, which changes side of the centre
// line at least twice, and an energy budget that closes within 1 % of the tool work. Run on one
// thread, so that the trajectory is the reproducible one of the figures in docs/results.md.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "io/json_summary.hpp"

namespace fs = std::filesystem;

namespace {
int sh(const std::string& cmd) {
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}
}  // namespace

TEST(PaperScenario, BrittleCylinderSmallTearsOneOscillatingCrack) {
  const fs::path out = fs::temp_directory_path() / ("tearlab_scenario_brittle_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string sc = std::string(TEARLAB_SOURCE_DIR) + "/scenarios/brittle_cylinder_small.toml";
  ASSERT_EQ(sh(std::string(TEARLAB_BIN) + " run " + sc + " --threads 1 --quiet --out " + out.string()), 0);
  ASSERT_EQ(sh(std::string(TEARLAB_BIN) + " analyse " + out.string() + " --quiet"), 0);
  const auto summary = tearlab::io::read_json_file(out / "summary.json");
  const auto m = tearlab::io::read_json_file(out / "metrics.json");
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
  fs::remove_all(out);
}
