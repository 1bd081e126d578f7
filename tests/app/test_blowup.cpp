// `tearlab run` stopped by a blow-up guard (lattice/guards.hpp), as a user sees it: exit code 1,
// an error line on stderr naming the step, the quantity, its value and the site with its position;
// summary.json with exit_status "failed" and the message; the frame of the last state that
// passed the checks, complete and readable, beside the series. The faults come from the test
// hook TEARLAB_TEST_FAULT (lattice/solver.hpp): a genuinely unstable time step, and energy
// injected into a finite state.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "io/csv_writer.hpp"
#include "io/json_summary.hpp"
#include "io/vtk_writer.hpp"
#include "tests/app/cli_harness.hpp"

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

namespace fs = std::filesystem;

namespace {

using tearlab::test::slurp;
using Result = tearlab::test::CliResult;

// Runs `ENV tearlab ARGS` with stdout and stderr captured to files.
Result run_cli(const std::string& env, const std::string& args, const fs::path& scratch) {
  return tearlab::test::run_cli(args, scratch, env);
}

fs::path scratch_dir(const std::string& name) { return tearlab::test::scratch_dir("blowup", name); }

// A small sheet torn by a cylinder (tests/lattice/test_guards.cpp).
const char* kScenario = R"(
[sheet]
length = 40.0
width = 16.0
notch_length = 8.0
clamped = ["y0", "y1"]
seed = 3
[material]
yield_strain = 0.08
fracture_strain = 0.25
[tool]
diameter = 8.0
start = [-4.5, 0.0, 0.0]
speed = 0.1
travel = 30.0
[output]
frame_interval = 5.0
history_interval = 0.5
)";

struct BlowUpRun {
  Result r;
  nlohmann::json summary;
  fs::path out;
};

BlowUpRun blow_up(const std::string& name, const std::string& fault, const std::string& extra = "") {
  const fs::path scratch = scratch_dir(name);
  std::ofstream(scratch / "small.toml") << kScenario;
  BlowUpRun b;
  b.out = scratch / "out";
  b.r = run_cli("TEARLAB_TEST_FAULT=" + fault,
                "run " + (scratch / "small.toml").string() + " --quiet --threads 1 --out " + b.out.string() + " " + extra,
                scratch);
  if (fs::exists(b.out / "summary.json")) b.summary = tearlab::io::read_json_file(b.out / "summary.json");
  return b;
}

// Checks what every blow-up leaves; returns the last good frame named by the message.
fs::path check_failed_run(const BlowUpRun& b) {
  const Result& r = b.r;
  EXPECT_EQ(r.code, 1) << r.err;
  // the last line on stderr is the error (the log's warnings and errors come before it)
  if (r.err.empty() || r.err.back() != '\n') {
    ADD_FAILURE() << "no error line on stderr: " << r.err;
    return {};
  }
  const std::size_t from = r.err.rfind('\n', r.err.size() - 2);
  const std::string last = r.err.substr(from == std::string::npos ? 0 : from + 1);
  EXPECT_EQ(last.rfind("tearlab: error: blow-up at step ", 0), 0u) << r.err;
  EXPECT_NE(last.find("site "), std::string::npos) << last;
  EXPECT_NE(last.find("position ("), std::string::npos) << last;
  EXPECT_EQ(b.summary.value("exit_status", ""), "failed");
  const std::string error = b.summary.value("error", "");
  EXPECT_EQ(error.rfind("blow-up at step ", 0), 0u) << error;
  std::smatch m;
  const std::regex frame_re("written to (\\S+last_good_([0-9]{6})\\.vtu)");
  if (!std::regex_search(error, m, frame_re)) {
    ADD_FAILURE() << "summary.json does not say where the last good frame is: " << error;
    return {};
  }
  const fs::path frame = m[1].str();
  EXPECT_EQ(frame.parent_path(), b.out / "frames");
  EXPECT_TRUE(fs::exists(frame));
  EXPECT_NE(slurp(b.out / "log.txt").find(frame.string()), std::string::npos) << "the log does not name the frame";
  // complete XML, readable by VTK, one point per site
  const std::string xml = slurp(frame);
  EXPECT_NE(xml.find("</VTKFile>"), std::string::npos);
  vtkNew<vtkXMLUnstructuredGridReader> rd;
  rd->SetFileName(frame.c_str());
  rd->Update();
  EXPECT_EQ(rd->GetErrorCode(), 0u);
  EXPECT_GT(rd->GetOutput()->GetNumberOfPoints(), 500);
  EXPECT_GT(rd->GetOutput()->GetNumberOfCells(), 1000);
  EXPECT_NE(rd->GetOutput()->GetPointData()->GetArray("velocity"), nullptr);
  // the series lists only frames that passed (the last good frame is beside it, not in it)
  for (const auto& e : tearlab::io::read_pvd(b.out / "series.pvd"))
    EXPECT_EQ(e.file.find("last_good"), std::string::npos) << e.file;
  return frame;
}

}  // namespace

TEST(BlowUp, UnstableTimeStepStopsTheRunAndLeavesTheLastGoodFrame) {
  // 6 x the scenario's time step: 3 x the Gershgorin bound, beyond the measured stability limit
  const BlowUpRun b = blow_up("unstable", "dt_scale=6");
  check_failed_run(b);
  // the instability is caught by one of the guards, with its quantity named
  const std::string& err = b.r.err;
  EXPECT_TRUE(err.find("mechanical energy rose by") != std::string::npos ||
              err.find("is not finite") != std::string::npos || err.find("displacement") != std::string::npos)
      << err;
}

TEST(BlowUp, InjectedEnergyIsAnEnergyJump) {
  const BlowUpRun b = blow_up("energy", "energy@400");
  const fs::path frame = check_failed_run(b);
  const std::string& err = b.r.err;
  EXPECT_NE(err.find("mechanical energy rose by"), std::string::npos) << err;
  EXPECT_NE(err.find("largest kinetic energy"), std::string::npos) << err;
  // the last good state is the check before the fault, after the tool started working
  ASSERT_FALSE(frame.empty());
  const int good = std::stoi(frame.stem().string().substr(std::string("last_good_").size()));
  EXPECT_GT(good, 300);
  EXPECT_LT(good, 400);
  EXPECT_NE(err.find("since step " + std::to_string(good)), std::string::npos) << err;
}

TEST(BlowUp, MalformedFaultSettingIsRefused) {
  const BlowUpRun b = blow_up("malformed", "sometimes");
  EXPECT_EQ(b.r.code, 1) << b.r.err;
  EXPECT_NE(b.r.err.find("TEARLAB_TEST_FAULT"), std::string::npos) << b.r.err;
}

// The last good frame shows exactly the bonds broken by its time (crack_path.csv), not the later
// ones; returns the number of breaks between the last good state and the blow-up.
long check_crack_of_frame(const BlowUpRun& b, const fs::path& frame) {
  vtkNew<vtkXMLUnstructuredGridReader> rd;
  rd->SetFileName(frame.c_str());
  rd->Update();
  vtkDataArray* broken = rd->GetOutput()->GetCellData()->GetArray("broken");
  vtkDataArray* time = rd->GetOutput()->GetFieldData()->GetArray("TimeValue");
  if (broken == nullptr || time == nullptr) {
    ADD_FAILURE() << "no broken or TimeValue array in " << frame;
    return 0;
  }
  const double t_good = time->GetTuple1(0);
  long in_frame = 0;
  for (vtkIdType c = 0; c < broken->GetNumberOfTuples(); ++c) in_frame += broken->GetTuple1(c) != 0;
  const auto crack = tearlab::io::read_csv(b.out / "crack_path.csv");
  const Eigen::VectorXd t = crack.column("time");
  long until_good = 0;
  for (Eigen::Index k = 0; k < t.size(); ++k) until_good += t[k] <= t_good;
  EXPECT_GT(until_good, 50);
  EXPECT_EQ(in_frame, until_good);
  return static_cast<long>(t.size()) - until_good;
}

TEST(BlowUp, LastGoodFrameShowsTheCrackOfThatState) {
  // with plasticity the bonds are copied at each check; without, the last good state is the
  // current bonds with the breaks after it undone
  for (const char* yield : {"0.08", "inf"}) {
    SCOPED_TRACE(yield);
    const BlowUpRun b = blow_up(std::string("crack_") + yield, "energy@800",
                                std::string("--set material.yield_strain=") + yield);
    const fs::path frame = check_failed_run(b);
    ASSERT_FALSE(frame.empty());
    EXPECT_GT(check_crack_of_frame(b, frame), 0) << "no bond broke between the last good state and the blow-up";
  }
}
