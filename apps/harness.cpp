#include "apps/harness.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "io/csv_writer.hpp"
#include "io/json_summary.hpp"

#ifndef TEARLAB_SOURCE_DIR
#define TEARLAB_SOURCE_DIR "."
#endif

namespace tearlab::app {

namespace fs = std::filesystem;

namespace {

volatile std::sig_atomic_t g_harness_stop = 0;
void on_harness_stop(int sig) { g_harness_stop = sig; }

class HarnessSignals {
 public:
  HarnessSignals() {
    g_harness_stop = 0;
    struct sigaction sa {};
    sa.sa_handler = on_harness_stop;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    ::sigaction(SIGINT, &sa, &old_int_);
    ::sigaction(SIGTERM, &sa, &old_term_);
  }
  ~HarnessSignals() {
    ::sigaction(SIGINT, &old_int_, nullptr);
    ::sigaction(SIGTERM, &old_term_, nullptr);
  }
  HarnessSignals(const HarnessSignals&) = delete;
  HarnessSignals& operator=(const HarnessSignals&) = delete;

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

using Clock = std::chrono::steady_clock;

pid_t spawn(const ChildJob& job) {
  std::vector<char*> argv;
  for (const auto& a : job.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const std::string log = job.log.string();
  const pid_t pid = ::fork();
  if (pid > 0) ::setpgid(pid, pid);  // also here: a signal to the group may come before the child's own call
  if (pid != 0) return pid;
  // child: own process group, stdout + stderr to the log, no stdin
  ::setpgid(0, 0);
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::close(fd);
  }
  const int null_fd = ::open("/dev/null", O_RDONLY);
  if (null_fd >= 0) {
    ::dup2(null_fd, 0);
    ::close(null_fd);
  }
  ::execv(argv[0], argv.data());
  const char msg[] = "tearlab: error: cannot execute the child program\n";
  const ssize_t ignored = ::write(2, msg, sizeof(msg) - 1);
  (void)ignored;
  ::_exit(127);
}

// FNV-1a, 64 bit: a change of the base scenario file changes the identity of its runs.
std::uint64_t fnv1a(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string read_text(const fs::path& p);

std::string identity(const SolverRun& r) {
  std::string s = "scenario " + fs::absolute(r.scenario).lexically_normal().string() + "\n";
  s += fmt::format("scenario_fnv1a {:016x}\n", fnv1a(read_text(r.scenario)));
  for (const auto& x : r.sets) s += "set " + x + "\n";
  s += "solver " + r.solver + "\nthreads " + std::to_string(r.threads) + "\n";
  return s;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string summary_status(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir / "summary.json", ec)) return "";
  try {
    return io::read_json_file(dir / "summary.json").value("exit_status", "");
  } catch (const std::exception&) {
    return "";
  }
}

double summary_wall(const fs::path& dir) {
  try {
    const auto j = io::read_json_file(dir / "summary.json");
    if (j.contains("wall_time_s") && j["wall_time_s"].is_number()) return j["wall_time_s"];
  } catch (const std::exception&) {
  }
  return 0.0;
}

// ", at tool travel U h" from the last row of DIR/history.csv ("" when there is none).
std::string travel_reached(const fs::path& dir) {
  try {
    std::error_code ec;
    if (!fs::exists(dir / "history.csv", ec)) return "";
    const io::CsvTable t = io::read_csv(dir / "history.csv");
    if (t.data.rows() == 0) return "";
    return fmt::format(", at tool travel {:.3g} h", t.column("tool_displacement")(t.data.rows() - 1));
  } catch (const std::exception&) {
    return "";
  }
}

}  // namespace

fs::path self_executable(const char* argv0) {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && !p.empty()) return p;
  return fs::absolute(argv0);
}

fs::path source_dir() {
  if (const char* e = std::getenv("TEARLAB_SOURCE_DIR"); e && *e) return fs::path(e);
  return fs::path(TEARLAB_SOURCE_DIR);
}

std::string python_interpreter() {
  if (const char* e = std::getenv("TEARLAB_PYTHON"); e && *e) return e;
  return "/usr/bin/python3";
}

std::string command_line(const std::vector<std::string>& argv) {
  std::string s;
  for (const auto& a : argv) {
    const bool plain = !a.empty() && a.find_first_of(" \t\n'\"\\$`*?[]{}();<>|&!#~") == std::string::npos;
    std::string q = a;
    if (!plain) {
      q = "'";
      for (char c : a) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
      q += "'";
    }
    s += (s.empty() ? "" : " ") + q;
  }
  return s;
}

int run_children(std::vector<ChildJob>& jobs, int parallel,
                 const std::function<void(const ChildJob&, std::size_t, std::size_t)>& on_done) {
  const HarnessSignals signals;
  struct Running {
    std::size_t index;
    Clock::time_point start;
    bool term_sent = false;
    Clock::time_point term_at;
  };
  std::map<pid_t, Running> running;
  std::size_t next = 0, finished = 0;
  parallel = std::max(1, parallel);
  bool forwarded = false;
  while (next < jobs.size() || !running.empty()) {
    while (!g_harness_stop && next < jobs.size() && static_cast<int>(running.size()) < parallel) {
      ChildJob& j = jobs[next];
      std::error_code ec;
      fs::create_directories(j.log.parent_path(), ec);
      const pid_t pid = spawn(j);
      j.started = true;
      if (pid < 0) {
        j.exit_code = 127;
        ++finished;
        if (on_done) on_done(j, finished, jobs.size());
      } else {
        running[pid] = Running{next, Clock::now(), false, Clock::now()};
      }
      ++next;
    }
    if (g_harness_stop && !forwarded) {
      for (auto& [pid, r] : running) {
        ::kill(-pid, SIGTERM);  // its process group: a child's own children (xvfb-run's) too
        r.term_sent = true;
        r.term_at = Clock::now();
      }
      forwarded = true;
    }
    if (running.empty()) break;
    int st = 0;
    const pid_t pid = ::waitpid(-1, &st, WNOHANG);
    if (pid > 0) {
      auto it = running.find(pid);
      if (it == running.end()) continue;
      ChildJob& j = jobs[it->second.index];
      j.wall_s = std::chrono::duration<double>(Clock::now() - it->second.start).count();
      if (WIFEXITED(st)) {
        j.exit_code = WEXITSTATUS(st);
      } else if (WIFSIGNALED(st)) {
        j.signal = WTERMSIG(st);
      }
      running.erase(it);
      ++finished;
      if (on_done) on_done(j, finished, jobs.size());
      continue;
    }
    const auto now = Clock::now();
    for (auto& [cpid, r] : running) {
      ChildJob& j = jobs[r.index];
      const double t = std::chrono::duration<double>(now - r.start).count();
      if (!r.term_sent && j.timeout_s > 0.0 && t > j.timeout_s) {
        j.timed_out = true;
        ::kill(-cpid, SIGTERM);
        r.term_sent = true;
        r.term_at = now;
      } else if (r.term_sent && std::chrono::duration<double>(now - r.term_at).count() > 30.0) {
        ::kill(-cpid, SIGKILL);
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return g_harness_stop;
}

std::string last_error_line(const fs::path& log) {
  std::istringstream in(read_text(log));
  std::string line, last, err;
  const std::string prefix = "tearlab: error: ";
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    last = line;
    if (line.rfind(prefix, 0) == 0) err = line.substr(prefix.size());
  }
  return err.empty() ? last : err;
}

void prepare(SolverRun& r, const fs::path& exe, bool fresh) {
  std::error_code ec;
  fs::create_directories(r.log_dir, ec);
  const fs::path cmd = r.log_dir / (r.name + ".cmd");
  const std::string id = identity(r);
  const bool same = !fresh && fs::exists(cmd, ec) && read_text(cmd) == id;
  const std::string status = same ? summary_status(r.dir) : "";
  r.job = ChildJob{};
  r.job.log = r.log_dir / (r.name + ".log");
  r.job.timeout_s = r.timeout_s;
  if (same && status == "ok") {
    r.action = SolverRun::Action::reuse;
    return;
  }
  if (same && status == "interrupted" && fs::exists(r.dir / "checkpoint.bin", ec)) {
    r.action = SolverRun::Action::resume;
    r.job.argv = {exe.string(), "resume", r.dir.string(), "--threads", std::to_string(r.threads)};
    if (r.quiet_child) r.job.argv.push_back("--quiet");
    return;
  }
  r.action = SolverRun::Action::run;
  r.job.argv = {exe.string(), "run", r.scenario};
  for (const auto& s : r.sets) {
    r.job.argv.push_back("--set");
    r.job.argv.push_back(s);
  }
  r.job.argv.insert(r.job.argv.end(), {"--set", "solver.kind=" + r.solver, "--out", r.dir.string(),
                                       "--threads", std::to_string(r.threads), "--overwrite"});
  if (r.quiet_child) r.job.argv.push_back("--quiet");
  io::atomic_write_file(cmd, id);
}

bool finish(SolverRun& r) {
  if (r.action == SolverRun::Action::reuse) {
    r.status = SolverRun::Status::ok;
    r.reason = "reused a finished run";
    r.wall_s = summary_wall(r.dir);
    return false;
  }
  const ChildJob& j = r.job;
  r.wall_s = j.wall_s;
  if (!j.started) {
    r.status = SolverRun::Status::failed;
    r.reason = "not started (the harness was stopped)";
    return false;
  }
  // exit 0 and a summary that does not say otherwise (a solver may leave exit_status out)
  const std::string st = summary_status(r.dir);
  std::error_code ec;
  if (j.exit_code == 0 && fs::exists(r.dir / "history.csv", ec) && (st == "ok" || st.empty())) {
    r.status = SolverRun::Status::ok;
    r.reason.clear();
    return false;
  }
  std::string err = last_error_line(j.log);
  // "/abs/path/validation/cases/x.toml: key ..." -> "x.toml: key ..."
  if (!r.scenario.empty() && err.rfind(r.scenario, 0) == 0)
    err = fs::path(r.scenario).filename().string() + err.substr(r.scenario.size());
  if (j.exit_code == 2 && r.action == SolverRun::Action::resume) return true;
  if (j.exit_code == 2) {
    r.status = SolverRun::Status::not_run;
    r.reason = err.empty() ? "refused (exit code 2)" : err;
    return false;
  }
  r.status = SolverRun::Status::failed;
  if (j.timed_out)
    r.reason = fmt::format("stopped at the time limit of {:g} s{}", j.timeout_s, travel_reached(r.dir));
  else if (j.signal != 0)
    r.reason = fmt::format("killed by signal {}", j.signal);
  else if (j.exit_code == 0)
    r.reason = !fs::exists(r.dir / "history.csv", ec) ? std::string("exit code 0 but no history.csv")
                                                      : "exit code 0 but summary.json says exit_status \"" + st + "\"";
  else
    r.reason = fmt::format("exit code {}{}", j.exit_code, err.empty() ? "" : ": " + err);
  return false;
}

int execute(std::vector<SolverRun>& runs, const fs::path& exe, int parallel, bool quiet) {
  int stop = 0;
  for (int round = 0; round < 2; ++round) {
    std::vector<ChildJob> jobs;
    std::vector<std::size_t> index;
    for (std::size_t i = 0; i < runs.size(); ++i)
      if (runs[i].action != SolverRun::Action::reuse && (round == 0 || runs[i].action == SolverRun::Action::run) &&
          runs[i].job.exit_code == -1 && !runs[i].job.started) {
        jobs.push_back(runs[i].job);
        index.push_back(i);
      }
    if (round == 0 && !quiet)
      for (const auto& r : runs)
        if (r.action == SolverRun::Action::reuse) std::printf("  %s: reusing the finished run in %s\n", r.name.c_str(), r.dir.c_str());
    if (jobs.empty()) break;
    stop = run_children(jobs, parallel, [&](const ChildJob& j, std::size_t done, std::size_t total) {
      if (quiet) return;
      const std::size_t k = static_cast<std::size_t>(&j - jobs.data());
      SolverRun tmp = runs[index[k]];
      tmp.job = j;
      if (finish(tmp)) {
        std::printf("  [%zu/%zu] %s: the resume was refused (%s); running it afresh\n", done, total, tmp.name.c_str(),
                    last_error_line(j.log).c_str());
        return;
      }
      const char* st = tmp.status == SolverRun::Status::ok ? "ok" : (tmp.status == SolverRun::Status::not_run ? "not run" : "failed");
      std::printf("  [%zu/%zu] %s: %s (%.1f s)%s%s\n", done, total, tmp.name.c_str(), st, j.wall_s,
                  tmp.reason.empty() ? "" : ": ", tmp.reason.c_str());
      std::fflush(stdout);
    });
    bool retry = false;
    for (std::size_t k = 0; k < jobs.size(); ++k) {
      SolverRun& r = runs[index[k]];
      r.job = jobs[k];
      if (finish(r)) {
        prepare(r, exe, true);
        retry = true;
      }
    }
    if (stop || !retry) break;
  }
  for (auto& r : runs)
    if (r.action == SolverRun::Action::reuse) finish(r);
  return stop;
}

}  // namespace tearlab::app
