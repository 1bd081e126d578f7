// `tearlab run` stopped by SIGINT, its continuations killed with SIGKILL (outputs past the
// checkpoint) and stopped by SIGTERM, continued by `tearlab resume`, leaves exactly the files an
// uninterrupted run leaves; unusable checkpoints and finished runs are refused with one line and
// exit code 2.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "io/json_summary.hpp"
#include "io/vtk_writer.hpp"

#include <vtkNew.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

extern char** environ;

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path scratch_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("tearlab_test_resume_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Starts `tearlab ARGS...` with stdout and stderr going to files in `scratch`.
pid_t spawn_cli(const std::vector<std::string>& args, const fs::path& scratch) {
  std::vector<std::string> all = {TEARLAB_BIN};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string out = (scratch / "stdout.txt").string(), err = (scratch / "stderr.txt").string();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, TEARLAB_BIN, &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

// Exit code of a finished child; 256 + the signal when a signal killed it (so that an exit code
// of 143 written by tearlab is told apart from a death by SIGTERM).
int exit_code(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : 256 + WTERMSIG(status); }

int wait_exit(pid_t pid) {
  int st = 0;
  if (::waitpid(pid, &st, 0) != pid) return -1;
  return exit_code(st);
}

struct Result {
  int code = -1;
  std::string err;
};

Result run_cli(const std::vector<std::string>& args, const fs::path& scratch) {
  const pid_t pid = spawn_cli(args, scratch);
  Result r;
  if (pid < 0) return r;
  r.code = wait_exit(pid);
  r.err = slurp(scratch / "stderr.txt");
  return r;
}

// Starts `args`, waits until `ready()` holds, then sends `sig`; returns the exit code, or -1 when
// the child finished (or 60 s passed) before it was ready.
template <class Ready>
int interrupt_when(const std::vector<std::string>& args, const fs::path& scratch, Ready ready, int sig) {
  const pid_t pid = spawn_cli(args, scratch);
  if (pid < 0) return -1;
  const auto t0 = std::chrono::steady_clock::now();
  while (!ready()) {
    int st = 0;
    if (::waitpid(pid, &st, WNOHANG) == pid) return -1;  // finished first
    if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(60)) {
      ::kill(pid, SIGKILL);
      wait_exit(pid);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ::kill(pid, sig);
  return wait_exit(pid);
}

// The small tearing scenario of tests/lattice/test_checkpoint.cpp, 2068 steps, a checkpoint
// every 2 h of tool travel.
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
travel = 40.0
[substrate]
enabled = true
height = -0.6
[output]
frame_interval = 5.0
history_interval = 0.5
checkpoint_interval = 2.0
)";

std::vector<std::string> frame_files(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(dir / "frames")) v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

}  // namespace

TEST(Resume, InterruptedAndResumedRunEqualsTheUninterruptedOne) {
  const fs::path scratch = scratch_dir("run");
  const fs::path sc = scratch / "small.toml";
  std::ofstream(sc) << kScenario;
  const fs::path ref = scratch / "ref", cut = scratch / "cut";

  Result r = run_cli({"run", sc.string(), "--out", ref.string(), "--threads", "1", "--quiet"}, scratch);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(ref / "checkpoint.bin")) << "a finished run keeps no checkpoint";
  const auto ref_summary = tearlab::io::read_json_file(ref / "summary.json");
  ASSERT_GT(ref_summary["broken_bonds"].get<long>(), 50);
  EXPECT_GT(ref_summary["checkpoints_written"].get<long>(), 10);

  // 1. SIGINT right after the first checkpoint: a checkpoint at the next step boundary, exit 130
  int code = interrupt_when({"run", sc.string(), "--out", cut.string(), "--threads", "1", "--quiet"}, scratch,
                            [&] { return fs::exists(cut / "checkpoint.bin"); }, SIGINT);
  ASSERT_EQ(code, 130) << "(-1: the run finished before it could be interrupted) " << slurp(scratch / "stderr.txt");
  ASSERT_TRUE(fs::exists(cut / "checkpoint.bin"));
  auto j = tearlab::io::read_json_file(cut / "summary.json");
  EXPECT_EQ(j["exit_status"], "interrupted");
  EXPECT_EQ(j["stop_signal"], 2);
  const long steps_at_cut = j["steps"].get<long>();
  EXPECT_LT(steps_at_cut, ref_summary["steps"].get<long>());

  // a corrupt checkpoint (a copy of the directory, checkpoint cut in half) is refused: exit 2,
  // one line naming the file; the directory is left alone
  const fs::path bad = scratch / "bad";
  fs::copy(cut, bad, fs::copy_options::recursive);
  const std::string ck = slurp(bad / "checkpoint.bin");
  std::ofstream(bad / "checkpoint.bin", std::ios::binary | std::ios::trunc).write(ck.data(), static_cast<std::streamsize>(ck.size() / 2));
  const std::string bad_history = slurp(bad / "history.csv");
  r = run_cli({"resume", bad.string(), "--quiet"}, scratch);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("tearlab: error: " + (bad / "checkpoint.bin").string() + ": ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(bad / "history.csv"), bad_history);
  // a checkpoint of another scenario (the resolved scenario edited) is refused
  std::ofstream(bad / "scenario.resolved.toml", std::ios::app) << "\n";
  fs::copy_file(cut / "checkpoint.bin", bad / "checkpoint.bin", fs::copy_options::overwrite_existing);
  r = run_cli({"resume", bad.string(), "--quiet"}, scratch);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("another scenario"), std::string::npos) << r.err;

  // 2. resume, and kill -9 the continuation a few history rows after its first own checkpoint:
  // the outputs then run past the checkpoint, the next resume must cut them back
  // periodic checkpoints written by resume number `k` (1, 2, ...) so far
  auto resumed_checkpoints = [&](std::size_t k) {
    const std::string log = slurp(cut / "log.txt");
    if (count_of(log, "INFO  tearlab resume") != k) return std::size_t{0};
    return count_of(log.substr(log.rfind("INFO  tearlab resume")), "checkpoint (periodic)");
  };
  std::size_t rows_at_checkpoint = 0;
  code = interrupt_when({"resume", cut.string(), "--quiet"}, scratch,
                        [&] {
                          const std::size_t rows = count_of(slurp(cut / "history.csv"), "\n");
                          if (resumed_checkpoints(1) == 0) return false;
                          if (rows_at_checkpoint == 0) rows_at_checkpoint = rows;
                          return rows >= rows_at_checkpoint + 2;
                        },
                        SIGKILL);
  ASSERT_EQ(code, 256 + SIGKILL) << slurp(scratch / "stderr.txt");
  EXPECT_EQ(tearlab::io::read_json_file(cut / "summary.json")["exit_status"], "interrupted");  // of step 1
  {
    // history.csv now runs past the time of the last checkpoint
    const std::string log = slurp(cut / "log.txt");
    const std::size_t at = log.rfind("checkpoint (periodic) at step");
    ASSERT_NE(at, std::string::npos);
    const double t_ckpt = std::strtod(log.c_str() + log.find("t = ", at) + 4, nullptr);
    const std::string hist = slurp(cut / "history.csv");
    const std::size_t last = hist.rfind('\n', hist.size() - 2);
    const double t_last = std::strtod(hist.c_str() + last + 1, nullptr);
    EXPECT_GT(t_last, t_ckpt + 1) << "the kill should leave history rows after the checkpoint";
  }

  // 3. resume, and stop the continuation with SIGTERM after its first own checkpoint: exit 143
  code = interrupt_when({"resume", cut.string(), "--quiet"}, scratch, [&] { return resumed_checkpoints(2) > 0; },
                        SIGTERM);
  ASSERT_EQ(code, 143) << slurp(scratch / "stderr.txt");
  j = tearlab::io::read_json_file(cut / "summary.json");
  EXPECT_EQ(j["exit_status"], "interrupted");
  EXPECT_EQ(j["stop_signal"], 15);
  EXPECT_GT(j["steps"].get<long>(), steps_at_cut);

  // 4. resume to the end (the thread count comes from the checkpoint)
  r = run_cli({"resume", cut.string(), "--quiet"}, scratch);
  ASSERT_EQ(r.code, 0) << r.err;
  j = tearlab::io::read_json_file(cut / "summary.json");
  EXPECT_EQ(j["exit_status"], "ok");
  EXPECT_EQ(j["threads"], 1);
  for (const char* k : {"steps", "broken_bonds", "frames", "neighbour_rebuilds", "time"}) EXPECT_EQ(j[k], ref_summary[k]) << k;
  EXPECT_EQ(j["energy"], ref_summary["energy"]);
  EXPECT_FALSE(fs::exists(cut / "checkpoint.bin"));

  // the files are those of the uninterrupted run, byte for byte
  for (const char* f : {"history.csv", "crack_path.csv", "series.pvd"}) EXPECT_EQ(slurp(cut / f), slurp(ref / f)) << f;
  const auto frames = frame_files(ref);
  ASSERT_EQ(frame_files(cut), frames);
  for (const std::string& f : frames) EXPECT_EQ(slurp(cut / "frames" / f), slurp(ref / "frames" / f)) << f;
  const std::string log = slurp(cut / "log.txt");
  EXPECT_EQ(count_of(log, "INFO  tearlab resume"), 3u);
  EXPECT_EQ(count_of(log, "resumed from"), 3u);
  EXPECT_EQ(count_of(log, "INFO  tearlab run"), 1u) << "the log is appended to, not replaced";
  EXPECT_EQ(count_of(log, "continue with: tearlab resume"), 2u);

  // a finished run has nothing to resume; neither has a directory without a run
  r = run_cli({"resume", cut.string(), "--quiet"}, scratch);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("nothing to resume"), std::string::npos) << r.err;
  r = run_cli({"resume", (scratch / "nowhere").string()}, scratch);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

namespace {

// The FEM solver on a tiny tearing experiment (60h x 24h sheet, D = 8h, ~1300 triangles; the
// FemScenario test's sheet with 14h of travel, deleting elements from ~9h on), a checkpoint every
// 2h of travel.
std::vector<std::string> fem_tiny_args(const fs::path& out) {
  return {"run", std::string(TEARLAB_SOURCE_DIR) + "/scenarios/brittle_cylinder_small.toml", "--set",
          "solver.kind=fem", "--set", "sheet.length=60", "--set", "sheet.width=24", "--set",
          "sheet.notch_length=10", "--set", "tool.diameter=8", "--set", "tool.start=[-4.5,0,0]", "--set",
          "tool.travel=14", "--set", "solver.fem.mesh_size=3", "--set", "solver.fem.band_size=1.5", "--set",
          "output.frame_interval=5", "--set", "output.checkpoint_interval=2", "--threads", "1", "--quiet", "--out",
          out.string()};
}

}  // namespace

// `tearlab run` of the FEM solver stopped by SIGINT after its second checkpoint, continued by
// `tearlab resume`, that continuation killed with SIGKILL after its next checkpoint and continued
// again: history.csv, crack_path.csv, series.pvd and every frame equal those of the uninterrupted
// run (the same solves from the restored state; measured: identical files).
TEST(Resume, InterruptedFemRunResumesToTheUninterruptedResult) {
  const fs::path scratch = scratch_dir("fem");
  const fs::path ref = scratch / "ref", cut = scratch / "cut";
  const Result r0 = run_cli(fem_tiny_args(ref), scratch);
  ASSERT_EQ(r0.code, 0) << r0.err;
  EXPECT_FALSE(fs::exists(ref / "checkpoint.bin")) << "a finished run removes its checkpoint";
  const auto s0 = tearlab::io::read_json_file(ref / "summary.json");
  ASSERT_GT(static_cast<int>(s0["deleted_elements"]), 0);
  EXPECT_LT(static_cast<double>(s0["energy_guard_margin"]), 1.0);

  // stop once the log shows the first periodic checkpoint (2h of travel)
  const int code = interrupt_when(
      fem_tiny_args(cut), scratch,
      [&] { return slurp(cut / "log.txt").find("checkpoint (periodic) at load step") != std::string::npos; }, SIGINT);
  ASSERT_EQ(code, 130) << slurp(scratch / "stderr.txt");
  const auto si = tearlab::io::read_json_file(cut / "summary.json");
  EXPECT_EQ(si["exit_status"], "interrupted");
  ASSERT_TRUE(fs::exists(cut / "checkpoint.bin"));
  const double stopped_at = si["tool_travel"];
  EXPECT_LT(stopped_at, 14.0);

  // the continuation killed with SIGKILL once it has written its next checkpoint (its outputs run
  // past that checkpoint; the kill may land inside a frame, a row or a checkpoint write): the
  // directory stays usable and the last complete checkpoint resumes
  const std::string before_kill = slurp(cut / "log.txt");
  const int killed = interrupt_when(
      {"resume", cut.string(), "--quiet"}, scratch,
      [&] {
        const std::string log = slurp(cut / "log.txt");
        return log.size() > before_kill.size() &&
               log.find("checkpoint (periodic)", before_kill.size()) != std::string::npos;
      },
      SIGKILL);
  ASSERT_EQ(killed, 256 + SIGKILL) << slurp(scratch / "stderr.txt");
  ASSERT_TRUE(fs::exists(cut / "checkpoint.bin"));

  const Result r1 = run_cli({"resume", cut.string(), "--quiet"}, scratch);
  ASSERT_EQ(r1.code, 0) << r1.err;
  const auto s1 = tearlab::io::read_json_file(cut / "summary.json");
  EXPECT_EQ(s1["exit_status"], "ok");
  EXPECT_EQ(s1["command"], "resume");
  EXPECT_GE(static_cast<int>(s1["resumed_from_step"]), 6);  // the checkpoint of the killed continuation
  EXPECT_EQ(s1["deleted_elements"], s0["deleted_elements"]);
  EXPECT_EQ(s1["steps"], s0["steps"]);
  EXPECT_NEAR(static_cast<double>(s1["energy"]["tool_work"]), static_cast<double>(s0["energy"]["tool_work"]),
              1e-9 * std::abs(static_cast<double>(s0["energy"]["tool_work"])));
  for (const char* f : {"history.csv", "crack_path.csv", "series.pvd"})
    EXPECT_EQ(slurp(ref / f), slurp(cut / f)) << f << " differs from the uninterrupted run's";
  ASSERT_EQ(frame_files(ref), frame_files(cut));
  for (const std::string& f : frame_files(ref))
    EXPECT_EQ(slurp(ref / "frames" / f), slurp(cut / "frames" / f)) << f;
  std::printf("fem resume: stopped at travel %.3g, resumed from load step %d; %d elements deleted, outputs identical\n",
              stopped_at, static_cast<int>(s1["resumed_from_step"]), static_cast<int>(s1["deleted_elements"]));

  // a finished run and a corrupted checkpoint are refused with one line and exit code 2
  const Result again = run_cli({"resume", cut.string(), "--quiet"}, scratch);
  EXPECT_EQ(again.code, 2);
  EXPECT_NE(again.err.find("nothing to resume"), std::string::npos) << again.err;
  fs::remove_all(scratch);
}

// The guards of the FEM solver through the command line (TEARLAB_TEST_FAULT, fem/guards.hpp):
// energy put into the sheet after load step 4 and a NaN position stop the run with exit code 1,
// one message naming the step and the quantity (in the log and from the command), summary.json "failed", and the frame of load step
// 3's state in frames/last_good_000003.vtu.
TEST(BlowUp, FemRunStopsOnAnEnergyJumpAndANonFinitePosition) {
  const fs::path scratch = scratch_dir("fem_guard");
  for (const std::string fault : {"energy@4", "nan@4"}) {
    const fs::path out = scratch / fault.substr(0, fault.find('@'));
    std::vector<std::string> args = fem_tiny_args(out);
    for (std::size_t i = 0; i + 1 < args.size(); ++i)
      if (args[i + 1] == "tool.travel=14") args[i + 1] = "tool.travel=6";
    ::setenv("TEARLAB_TEST_FAULT", fault.c_str(), 1);
    const Result r = run_cli(args, scratch);
    ::unsetenv("TEARLAB_TEST_FAULT");
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_EQ(count_of(r.err, "blow-up at load step"), 2u) << "the log's error line and the command's: " << r.err;
    EXPECT_NE(r.err.find("blow-up at load step 4"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(fault[0] == 'e' ? "energy jump" : "non-finite position"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("last_good_000003.vtu"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::exists(out / "frames" / "last_good_000003.vtu"));
    const auto s = tearlab::io::read_json_file(out / "summary.json");
    EXPECT_EQ(s["exit_status"], "failed");
    // the last good frame is a complete VTK file of the sheet at that state
    vtkNew<vtkXMLUnstructuredGridReader> rd;
    rd->SetFileName((out / "frames" / "last_good_000003.vtu").c_str());
    rd->Update();
    vtkUnstructuredGrid* g = rd->GetOutput();
    ASSERT_NE(g, nullptr);
    EXPECT_GT(g->GetNumberOfPoints(), 100);
    EXPECT_GT(g->GetNumberOfCells(), 100);
    double p[3];
    bool finite = true;
    for (vtkIdType i = 0; i < g->GetNumberOfPoints(); ++i) {
      g->GetPoint(i, p);
      finite = finite && std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
    }
    EXPECT_TRUE(finite);
  }
  fs::remove_all(scratch);
}
