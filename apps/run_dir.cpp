#include "apps/run_dir.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <fstream>
#include <unistd.h>

#include "io/json_summary.hpp"

namespace tearlab::app {

namespace fs = std::filesystem;

namespace {
int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return fallback;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  return (*end == '\0' && x >= 0) ? static_cast<int>(x) : fallback;
}

fs::path resolve_path(const io::Scenario& s, const RunDirOptions& opt) {
  return fs::absolute(opt.out_override.empty() ? fs::path(s.output.directory) : fs::path(opt.out_override))
      .lexically_normal();
}
}  // namespace

LaunchRank launch_rank() {
  LaunchRank r;
  r.rank = env_int("OMPI_COMM_WORLD_RANK", env_int("PMI_RANK", env_int("PMIX_RANK", 0)));
  r.size = env_int("OMPI_COMM_WORLD_SIZE", env_int("PMI_SIZE", 1));
  if (r.size < 1) r.size = 1;
  return r;
}

RunDir RunDir::follower(const io::Scenario& s, const RunDirOptions& opt) {
  RunDir d;
  d.path_ = resolve_path(s, opt);
  io::RunLogOptions lo;
  lo.quiet = true;
  lo.console = nullptr;
  lo.error_console = nullptr;
  d.log_ = std::make_unique<io::RunLog>("/dev/null", lo);
  return d;
}

RunDir RunDir::for_launch(const io::Scenario& s, const RunDirOptions& opt, const std::string& command) {
  if (launch_rank().rank > 0) return follower(s, opt);
  return RunDir(s, opt, command);
}

RunDir::RunDir(const io::Scenario& s, const RunDirOptions& opt, const std::string& command) {
  const std::string key = "output.directory";
  const int line = opt.out_override.empty() ? s.resolved.line(key) : 0;
  const std::string where = opt.out_override.empty() ? s.source_file : std::string("--out");
  path_ = resolve_path(s, opt);
  std::error_code ec;
  if (fs::exists(path_, ec)) {
    if (!fs::is_directory(path_, ec))
      throw io::SpecError(where, line, key, fmt::format("'{}' exists and is not a directory", path_.string()));
    const bool earlier_run = fs::exists(path_ / "summary.json", ec) || fs::exists(path_ / "series.pvd", ec) ||
                             fs::exists(path_ / "log.txt", ec);
    if (earlier_run && !opt.overwrite)
      throw io::SpecError(where, line, key,
                          fmt::format("'{}' holds an earlier run; pass --overwrite to replace it or --out to "
                                      "choose another directory",
                                      path_.string()));
  }
  // Find the deepest existing ancestor and check that we may write there before creating anything.
  fs::path probe = path_;
  while (!probe.empty() && !fs::exists(probe, ec)) probe = probe.parent_path();
  if (probe.empty()) probe = fs::current_path();
  {
    const fs::path test = probe / fmt::format(".tearlab-write-test-{}", static_cast<long>(::getpid()));
    std::ofstream t(test);
    const bool ok = static_cast<bool>(t);
    t.close();
    fs::remove(test, ec);
    if (!ok)
      throw io::SpecError(where, line, key,
                          fmt::format("cannot create '{}': '{}' is not writable", path_.string(), probe.string()));
  }
  fs::create_directories(path_, ec);
  if (ec)
    throw io::SpecError(where, line, key, fmt::format("cannot create '{}': {}", path_.string(), ec.message()));
  if (opt.overwrite) {
    // An earlier run's outputs would mix with this one's: remove the files of the layout.
    for (const char* f : {"summary.json", "history.csv", "crack_path.csv", "series.pvd", "log.txt",
                          "checkpoint.bin", "lattice.vtu", "fem_mesh.vtu", "crack_path.png", "metrics.json", "metrics.csv"})
      fs::remove(path_ / f, ec);
    fs::remove_all(path_ / "frames", ec);
  }
  io::atomic_write_file(path_ / "scenario.resolved.toml", io::resolved_toml(s));
  log_ = std::make_unique<io::RunLog>(path_ / "log.txt", opt.quiet);
  log_->info(fmt::format("tearlab {} {}", command, s.source_file));
  log_->info(fmt::format("output directory {}", path_.string()));
  log_->info(io::units_banner(s));
}

}  // namespace tearlab::app
