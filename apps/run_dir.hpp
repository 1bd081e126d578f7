#pragma once
// The output directory of one tearlab command (both solvers share the layout):
//
//   OUT/scenario.resolved.toml   every key with its value
//   OUT/log.txt                  the run log
//   OUT/series.pvd, OUT/frames/  VTK frames for ParaView
//   OUT/history.csv              one row per output step
//   OUT/crack_path.csv           one row per broken bond / deleted element
//   OUT/summary.json             wall time, steps, counts, energy balance, exit status
//
// The directory is created only after the scenario has been validated completely, so bad
// input never leaves a half-made directory behind.

#include <filesystem>
#include <memory>
#include <string>

#include "io/run_log.hpp"
#include "io/scenario.hpp"

namespace tearlab::app {

struct RunDirOptions {
  std::string out_override;  // --out
  bool overwrite = false;    // --overwrite: reuse a directory that holds an earlier run
  bool quiet = false;
};

class RunDir {
 public:
  /// Resolves the directory (--out, else output.directory), refuses one that holds an earlier
  /// run unless `overwrite`, checks that it can be created and written, creates it, writes
  /// scenario.resolved.toml and opens log.txt. Throws io::SpecError (bad input: exit code 2)
  /// naming output.directory when the directory cannot be used.
  RunDir(const io::Scenario& s, const RunDirOptions& opt, const std::string& command);

  const std::filesystem::path& path() const { return path_; }
  io::RunLog& log() { return *log_; }
  std::filesystem::path file(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
  std::unique_ptr<io::RunLog> log_;
};

}  // namespace tearlab::app
