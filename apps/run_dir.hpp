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

/// Rank and size of this process in an MPI launch (mpirun / mpiexec), read from the launcher's
/// environment (Open MPI: OMPI_COMM_WORLD_RANK / _SIZE; MPICH, Intel MPI: PMI_RANK / PMI_SIZE;
/// PMIx: PMIX_RANK), so that it is known before MPI is initialised: only rank 0 makes the output
/// directory and writes files. {0, 1} outside a launch.
struct LaunchRank {
  int rank = 0, size = 1;
};
LaunchRank launch_rank();

class RunDir {
 public:
  /// Resolves the directory (--out, else output.directory), refuses one that holds an earlier
  /// run unless `overwrite`, checks that it can be created and written, creates it, writes
  /// scenario.resolved.toml and opens log.txt. Throws io::SpecError (bad input: exit code 2)
  /// naming output.directory when the directory cannot be used.
  RunDir(const io::Scenario& s, const RunDirOptions& opt, const std::string& command);
  /// On ranks > 0 of an MPI launch (launch_rank()): the directory's path only, nothing created or
  /// checked, and a log that goes nowhere (rank 0 logs for all).
  static RunDir follower(const io::Scenario& s, const RunDirOptions& opt);
  /// RunDir(s, opt, command) on rank 0, follower() elsewhere.
  static RunDir for_launch(const io::Scenario& s, const RunDirOptions& opt, const std::string& command);

  const std::filesystem::path& path() const { return path_; }
  io::RunLog& log() { return *log_; }
  std::filesystem::path file(const std::string& name) const { return path_ / name; }

 private:
  RunDir() = default;
  std::filesystem::path path_;
  std::unique_ptr<io::RunLog> log_;
};

}  // namespace tearlab::app
