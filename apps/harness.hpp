#pragma once
// The process harness of `tearlab compare` and `tearlab validate`: runs `tearlab run` (and
// `tearlab resume`, the plotting scripts) as child processes, several at a time, and decides for
// each solver run whether an earlier one can be reused.
//
// Layout under a harness directory H:
//   H/logs/<name>.log   stdout and stderr of the child
//   H/logs/<name>.cmd   the run's identity: scenario path and a hash of its content, overrides,
//                       solver, threads (one per line)
//   <run dir>           the output directory of `tearlab run` (README.md "Outputs")
// Reuse (without --fresh): a run whose <name>.cmd equals the new identity is
//   * reused as it is when its summary.json says exit_status "ok";
//   * continued with `tearlab resume` when it says "interrupted" and checkpoint.bin exists
//     (a resume refused as bad input falls back to a fresh run);
//   * run again with --overwrite otherwise.
// Outcome of a child: exit 0 with history.csv and a summary.json exit_status "ok" (or none): ok; exit 2 (bad input, e.g. a solver that this
// build refuses): not run, with the child's one-line error as the reason; anything else
// (another exit code, a signal, the time limit): failed, with the reason.
// Signals: SIGINT/SIGTERM to the harness start no new child, pass SIGTERM on once to each running
// child (children run in their own process group, so a terminal's Ctrl-C reaches only the
// harness; the lattice then writes a checkpoint and stops with exit 143) and make the command
// return 128 + signal after they have stopped. A child over its time limit gets SIGTERM, and
// SIGKILL 30 s later. Signals go to the child's process group, so that what the child started
// (the Xvfb of `tearlab render` under xvfb-run) stops with it.

#include <csignal>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace tearlab::app {

/// The running executable (/proc/self/exe), or `argv0` where that cannot be read.
std::filesystem::path self_executable(const char* argv0);

/// The source tree holding validation/cases, validation/reference and scripts: the environment
/// variable TEARLAB_SOURCE_DIR when set, else the tree this binary was configured from.
std::filesystem::path source_dir();

/// The Python interpreter of the plots: $TEARLAB_PYTHON, else /usr/bin/python3.
std::string python_interpreter();

struct ChildJob {
  std::vector<std::string> argv;  ///< argv[0] is the program path
  std::filesystem::path log;      ///< stdout + stderr (truncated)
  double timeout_s = 0.0;         ///< 0: no limit
  // results
  bool started = false;
  int exit_code = -1;             ///< -1 when killed by a signal or not started
  int signal = 0;                 ///< the signal that ended it
  bool timed_out = false;
  double wall_s = 0.0;
};

/// Run `jobs` with at most `parallel` at a time; `on_done(job, finished, total)` after each.
/// Returns 0, or the signal number (SIGINT, SIGTERM) when a stop signal ended the batch early
/// (jobs not started keep started = false).
int run_children(std::vector<ChildJob>& jobs, int parallel,
                 const std::function<void(const ChildJob&, std::size_t, std::size_t)>& on_done = {});

/// The last "tearlab: error: " line of a log (prefix removed), else its last non-empty line.
std::string last_error_line(const std::filesystem::path& log);

/// One solver run of a scenario, as the harness prepares it.
struct SolverRun {
  std::string name;                ///< log name, e.g. "cylinder_D12_rinf.lattice"
  std::string scenario;            ///< scenario file
  std::vector<std::string> sets;   ///< overrides (solver.kind is added)
  std::string solver;              ///< lattice | fem
  std::filesystem::path dir;       ///< run directory
  std::filesystem::path log_dir;   ///< H/logs
  int threads = 1;
  double timeout_s = 0.0;
  bool quiet_child = true;
  // decided by prepare() / finish()
  enum class Action { reuse, resume, run } action = Action::run;
  ChildJob job;
  enum class Status { ok, not_run, failed } status = Status::not_run;
  std::string reason;
  double wall_s = 0.0;
};

/// Decide reuse / resume / run (rules above; `fresh` forces a run) and fill `run.job`.
void prepare(SolverRun& run, const std::filesystem::path& exe, bool fresh);

/// Set status and reason from the finished job (or the reused directory). Returns true when a
/// failed resume should be retried as a fresh run (prepare(run, exe, true) and run it again).
bool finish(SolverRun& run);

/// Run `runs` (prepared) with at most `parallel` children, including one retry round for failed
/// resumes; prints one progress line per run unless quiet. Returns 0 or the stop signal.
int execute(std::vector<SolverRun>& runs, const std::filesystem::path& exe, int parallel, bool quiet);

/// "command arg ..." with shell-unsafe arguments single-quoted (for logs and reports).
std::string command_line(const std::vector<std::string>& argv);

}  // namespace tearlab::app
