#include "apps/run_dir.hpp"

#include <fmt/format.h>

#include <fstream>
#include <unistd.h>

#include "io/json_summary.hpp"

namespace tearlab::app {

namespace fs = std::filesystem;

RunDir::RunDir(const io::Scenario& s, const RunDirOptions& opt, const std::string& command) {
  const std::string key = "output.directory";
  const int line = opt.out_override.empty() ? s.resolved.line(key) : 0;
  const std::string where = opt.out_override.empty() ? s.source_file : std::string("--out");
  path_ = fs::absolute(opt.out_override.empty() ? fs::path(s.output.directory) : fs::path(opt.out_override))
              .lexically_normal();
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
