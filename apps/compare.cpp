#include "apps/compare.hpp"

#include <cstdio>
#include <filesystem>

#include <fmt/format.h>

#include "apps/harness.hpp"
#include "io/json_summary.hpp"
#include "io/scenario.hpp"
#include "validation/comparison.hpp"

namespace tearlab::app {

namespace fs = std::filesystem;

namespace {

/// Draws the figures of `out` with scripts/plot_compare.py; false (and a warning) when it fails.
bool plot_comparison(const fs::path& out, bool quiet) {
  const fs::path script = source_dir() / "scripts" / "plot_compare.py";
  std::vector<ChildJob> jobs(1);
  jobs[0].argv = {python_interpreter(), script.string(), out.string()};
  jobs[0].log = out / "logs" / "plot_compare.log";
  jobs[0].timeout_s = 300.0;
  run_children(jobs, 1);
  if (jobs[0].exit_code != 0) {
    std::fprintf(stderr, "tearlab: warning: compare: no figures (%s failed: %s; log %s)\n", script.c_str(),
                 last_error_line(jobs[0].log).c_str(), jobs[0].log.c_str());
    return false;
  }
  if (!quiet) std::printf("wrote the figures crack_paths.png, force_displacement.png, energies.png in %s\n", out.c_str());
  return true;
}

std::string status_word(SolverRun::Status s) {
  return s == SolverRun::Status::ok ? "ok" : (s == SolverRun::Status::not_run ? "not run" : "failed");
}

}  // namespace

CLI::App* add_compare_command(CLI::App& app, CompareOptions& o) {
  CLI::App* c = app.add_subcommand(
      "compare", "run a scenario with both solvers (or read two run directories) and compare the results");
  c->add_option("inputs", o.inputs, "SCENARIO, or two output directories DIR_A DIR_B")->required()->expected(1, 2);
  c->add_option("--set", o.sets, "override a key of SCENARIO for both runs: section.key=value (repeatable)");
  c->add_option("--out,-o", o.out, "output directory (default: out/compare/<name>)");
  c->add_option("--threads,-t", o.threads, "OpenMP threads of each solver run (default 1)")->check(CLI::Range(1, 1024));
  c->add_option("--jobs,-j", o.jobs, "solver runs at a time (default 1)")->check(CLI::Range(1, 64));
  c->add_option("--timeout", o.timeout_s, "wall-clock limit of each solver run in seconds (default: none)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--spacing", o.spacing, "sampling of the crack traces for the distances, in h (default 0.1)")
      ->check(CLI::PositiveNumber);
  c->add_flag("--fresh", o.fresh, "rerun both solvers even where a finished run can be reused");
  c->add_flag("--no-plots", o.no_plots, "do not draw the figures");
  c->add_flag("--quiet,-q", o.quiet, "print only errors and warnings");
  return c;
}

int cmd_compare(const CompareOptions& o, const char* argv0) {
  std::error_code ec;
  fs::path out;
  validation::RunRecord a, b;
  if (o.inputs.size() == 2) {
    for (const auto& d : o.inputs)
      if (!fs::is_directory(d, ec))
        throw io::SpecError(d, 0, "", "not a directory (compare DIR_A DIR_B takes two finished run directories)");
    if (!o.sets.empty()) throw io::SpecError("--set", 0, "", "--set applies to compare SCENARIO, not to two directories");
    const fs::path da = fs::absolute(o.inputs[0]).lexically_normal(), db = fs::absolute(o.inputs[1]).lexically_normal();
    out = o.out.empty() ? fs::path("out") / "compare" /
                              (da.filename().string() + "_vs_" + db.filename().string())
                        : fs::path(o.out);
    a = validation::load_run(da);
    b = validation::load_run(db);
  } else {
    const std::string scenario = o.inputs[0];
    if (fs::is_directory(scenario, ec))
      throw io::SpecError(scenario, 0, "", "a directory: give one scenario file, or two run directories");
    const io::Scenario s = io::load_scenario(scenario, o.sets);  // bad input: exit code 2 before any run
    out = o.out.empty() ? fs::path("out") / "compare" / s.name : fs::path(o.out);
    out = fs::absolute(out).lexically_normal();
    const fs::path exe = self_executable(argv0);
    std::vector<SolverRun> runs;
    for (const char* solver : {"lattice", "fem"}) {
      SolverRun r;
      r.name = solver;
      r.scenario = scenario;
      r.sets = o.sets;
      r.solver = solver;
      r.dir = out / solver;
      r.log_dir = out / "logs";
      r.threads = o.threads;
      r.timeout_s = o.timeout_s;
      prepare(r, exe, o.fresh);
      runs.push_back(std::move(r));
    }
    if (!o.quiet) std::printf("compare %s: lattice and fem runs in %s\n", scenario.c_str(), out.c_str());
    const int stop = execute(runs, exe, o.jobs, o.quiet);
    if (stop) return 128 + stop;
    bool refused = false, failed = false;
    std::string md = fmt::format("# Comparison: {}\n\n", s.name);
    for (const auto& r : runs) {
      md += fmt::format("- {}: {}{} (`{}`, log `{}`)\n", r.solver, status_word(r.status),
                        r.reason.empty() ? "" : ": " + r.reason, r.dir.string(), r.job.log.string());
      refused |= r.status == SolverRun::Status::not_run;
      failed |= r.status == SolverRun::Status::failed;
    }
    if (refused || failed) {
      fs::create_directories(out, ec);
      md += "\nNo comparison: both runs must finish.\n";
      io::atomic_write_file(out / "comparison.md", md);
      for (const auto& r : runs)
        if (r.status != SolverRun::Status::ok)
          std::fprintf(stderr, "tearlab: error: compare: the %s run of %s %s: %s (see %s)\n", r.solver.c_str(),
                       scenario.c_str(), r.status == SolverRun::Status::not_run ? "was refused" : "failed",
                       r.reason.c_str(), (out / "comparison.md").c_str());
      return failed ? 1 : 2;
    }
    a = validation::load_run(runs[0].dir);
    b = validation::load_run(runs[1].dir);
    for (const auto* r : {&a, &b}) {
      validation::write_metrics_json(r->dir / "metrics.json", r->metrics);
      validation::write_metrics_csv(r->dir / "metrics.csv", r->metrics);
    }
  }
  const validation::Comparison c = validation::compare_runs(a, b, o.spacing);
  fs::create_directories(out, ec);
  if (ec) throw io::SpecError(out.string(), 0, "--out", "cannot create the directory: " + ec.message());
  validation::write_comparison(out, c);
  if (!o.quiet) {
    std::printf("%s", fmt::format("A {}: {}, {} crack(s); B {}: {}, {} crack(s)\n", c.a.label,
                                  validation::to_string(c.a.morphology), c.a.crack_count, c.b.label,
                                  validation::to_string(c.b.morphology), c.b.crack_count)
                          .c_str());
    std::printf("%s", fmt::format("crack-path distance: mean {:.3g} h, Hausdorff {:.3g} h; peak force ratio {:.3g}, "
                                  "mean force ratio {:.3g}, dissipated energy ratio {:.3g} (B/A)\n",
                                  c.path.mean, c.path.hausdorff, c.peak_force_ratio, c.mean_force_ratio,
                                  c.dissipated_ratio)
                          .c_str());
    std::printf("wrote comparison.json, comparison.csv, comparison.md in %s\n", out.c_str());
  }
  if (!o.no_plots) plot_comparison(out, o.quiet);
  return 0;
}

}  // namespace tearlab::app
