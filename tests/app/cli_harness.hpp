#pragma once
// The tearlab command line run as a user runs it, for the tests of the front end: the command's
// exit code, stdout and stderr (through files in a scratch directory), and a scratch directory
// per test. TEARLAB_BIN (the binary under test) is a compile definition of each test target.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace tearlab::test {

struct CliResult {
  int code = -1;  ///< the exit code; -1 when a signal ended the command
  std::string out, err;
};

/// The whole content of a file ("" when it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs `ENV tearlab ARGS` through the shell (ENV e.g. "env -u DISPLAY", or empty), stdout and
/// stderr captured to scratch/stdout.txt and scratch/stderr.txt.
inline CliResult run_cli(const std::string& args, const std::filesystem::path& scratch, const std::string& env = "") {
  std::filesystem::create_directories(scratch);
  const std::filesystem::path o = scratch / "stdout.txt", e = scratch / "stderr.txt";
  const std::string cmd = (env.empty() ? "" : env + " ") + std::string(TEARLAB_BIN) + " " + args + " > " + o.string() +
                          " 2> " + e.string();
  const int st = std::system(cmd.c_str());
  CliResult r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = slurp(o);
  r.err = slurp(e);
  return r;
}

/// An empty directory TMP/tearlab_test_SUITE_PID/NAME (removed first if it exists).
inline std::filesystem::path scratch_dir(const std::string& suite, const std::string& name) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / ("tearlab_test_" + suite + "_" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace tearlab::test
