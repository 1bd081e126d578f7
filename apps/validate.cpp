#include "apps/validate.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>

#include <fmt/format.h>

#include "apps/harness.hpp"
#include "io/json_summary.hpp"
#include "io/spec.hpp"
#include "validation/plan.hpp"
#include "validation/report.hpp"

namespace tearlab::app {

namespace fs = std::filesystem;
namespace v = tearlab::validation;

namespace {

v::SolverOutcome::Status outcome_status(SolverRun::Status s) {
  switch (s) {
    case SolverRun::Status::ok: return v::SolverOutcome::Status::ok;
    case SolverRun::Status::not_run: return v::SolverOutcome::Status::not_run;
    case SolverRun::Status::failed: return v::SolverOutcome::Status::failed;
  }
  return v::SolverOutcome::Status::failed;
}

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

/// Figures drawn by scripts/plot_validation.py (role, file name under figures/).
const std::vector<std::pair<std::string, std::string>> kFigures = {
    {"morphologies", "figures/morphologies.png"},           {"forces", "figures/forces.png"},
    {"phase_diagram", "figures/phase_diagram.png"},         {"concertina_lambda_w", "figures/concertina_lambda_w.png"},
    {"concertina_w_x", "figures/concertina_w_x.png"},       {"perforation", "figures/perforation.png"},
    {"seed_ensembles", "figures/seed_ensembles.png"}};

/// `s` padded with spaces to `width` characters (UTF-8 code points, not bytes).
std::string pad(const std::string& s, std::size_t width) {
  std::size_t n = 0;
  for (unsigned char c : s) n += (c & 0xC0) != 0x80;
  return n >= width ? s : s + std::string(width - n, ' ');
}

}  // namespace

CLI::App* add_validate_command(CLI::App& app, ValidateOptions& o) {
  CLI::App* c = app.add_subcommand("validate", "run the paper's experiments with each solver and write a report");
  c->add_flag("--quick", o.quick, "reduced sizes (minutes; the golden-reference cases)");
  c->add_option("--jobs,-j", o.jobs, "solver runs at a time (default 1)")->check(CLI::Range(1, 64));
  c->add_option("--threads,-t", o.threads, "OpenMP threads of each run (default 1)")->check(CLI::Range(1, 1024));
  c->add_option("--out,-o", o.out, "output directory (default: out/validate_quick or out/validate)");
  c->add_option("--solvers", o.solvers, "solvers to run (default: lattice fem)")->delimiter(',');
  c->add_option("--cases", o.cases,
                "only these case ids and their seed copies ('golden': the golden-reference cases; 'phase': the "
                "phase diagram's); see --list")
      ->delimiter(',');
  c->add_option("--seeds", o.seeds, "every cylinder case on sheet seeds 1..N (default 1)");
  c->add_option("--phase-D", o.phase_D, "the phase diagram's tool diameters D/h (default: the plan's)")->delimiter(',');
  c->add_option("--phase-ratio", o.phase_ratio,
                "the phase diagram's yield ratios (σ_y/E)/γ_s, inf: brittle (default: the plan's)")
      ->delimiter(',');
  c->add_option("--set", o.sets, "an extra override for every case: section.key=value (repeatable)");
  c->add_option("--case-timeout", o.case_timeout_s, "wall-clock limit of each run in seconds (default: none)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--reference-dir", o.reference_dir, "golden files (default: validation/reference of the source tree)");
  c->add_flag("--check-reference", o.check_reference, "compare the golden cases to their reference files");
  c->add_flag("--update-reference", o.update_reference, "rewrite the reference files of the golden cases");
  c->add_flag("--fresh", o.fresh, "rerun every case even where a finished run can be reused");
  c->add_flag("--no-plots", o.no_plots, "do not draw the figures");
  c->add_flag("--list", o.list, "print the cases of the plan and exit");
  c->add_flag("--quiet,-q", o.quiet, "print only the summary and errors");
  return c;
}

int cmd_validate(const ValidateOptions& o, const char* argv0) {
  const auto t0 = std::chrono::steady_clock::now();
  std::error_code ec;
  auto numbers = [](const std::vector<std::string>& texts, const char* option) {
    std::vector<double> v;
    for (const auto& t : texts) {
      std::size_t used = 0;
      double x = 0.0;
      try {
        x = std::stod(t, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != t.size()) throw io::SpecError(option, 0, "", fmt::format("'{}' is not a number", t));
      v.push_back(x);
    }
    return v;
  };
  v::PlanOptions po;
  po.seeds = o.seeds;
  po.phase_D = numbers(o.phase_D, "--phase-D");
  po.phase_ratio = numbers(o.phase_ratio, "--phase-ratio");
  if (o.seeds > 1)
    for (const auto& s : o.sets)
      if (s.rfind("sheet.seed=", 0) == 0)
        throw io::SpecError("--set", 0, "sheet.seed",
                            "--seeds sets each run's sheet.seed; give one of --seeds and --set sheet.seed");
  v::Plan plan = v::validation_plan(o.quick, po);
  for (const auto& s : o.solvers)
    if (s != "lattice" && s != "fem")
      throw io::SpecError("--solvers", 0, "", fmt::format("unknown solver '{}' (lattice, fem)", s));
  if (o.solvers.empty()) throw io::SpecError("--solvers", 0, "", "no solver given");
  if (!o.cases.empty()) {
    std::vector<v::CaseSpec> kept;
    for (const auto& id : o.cases) {
      bool any = false;
      for (const auto& c : plan.cases)
        if (v::case_matches(c, id) || (id == "golden" && c.golden) || (id == "phase" && c.phase_cell)) {
          any = true;
          if (std::none_of(kept.begin(), kept.end(), [&](const v::CaseSpec& k) { return k.id == c.id; }))
            kept.push_back(c);
        }
      if (!any) {
        std::vector<std::string> ids;
        for (const auto& c : plan.cases) ids.push_back(c.id);
        throw io::SpecError("--cases", 0, "",
                            fmt::format("no case '{}' in the {} plan (cases: golden, phase, {})", id,
                                        o.quick ? "quick" : "full", join(ids, ", ")));
      }
    }
    plan.cases = std::move(kept);
  }
  if (o.list) {
    for (const auto& c : plan.cases)
      std::printf("%s\n", fmt::format("{:<24} {}{}\n    {} --set {}", c.id, c.title, c.golden ? " [golden]" : "",
                                      c.scenario, join(c.sets, " --set "))
                              .c_str());
    return 0;
  }
  if (o.update_reference && std::none_of(plan.cases.begin(), plan.cases.end(), [](const v::CaseSpec& c) { return c.golden; }))
    std::fprintf(stderr, "tearlab: warning: validate: no golden case in this plan (golden files belong to --quick)\n");
  const fs::path src = source_dir();
  if (!fs::is_directory(src / "validation" / "cases", ec))
    throw io::SpecError((src / "validation" / "cases").string(), 0, "",
                        "not found: set TEARLAB_SOURCE_DIR to the tearlab source tree");
  const fs::path refdir = o.reference_dir.empty() ? src / "validation" / "reference" : fs::path(o.reference_dir);
  const fs::path out =
      fs::absolute(o.out.empty() ? fs::path("out") / (o.quick ? "validate_quick" : "validate") : fs::path(o.out))
          .lexically_normal();
  fs::create_directories(out / "logs", ec);
  if (ec) throw io::SpecError(out.string(), 0, "--out", "cannot create the directory: " + ec.message());

  const fs::path exe = self_executable(argv0);
  std::vector<SolverRun> runs;
  for (const auto& c : plan.cases)
    for (const auto& solver : o.solvers) {
      SolverRun r;
      r.name = c.id + "." + solver;
      r.scenario = (src / c.scenario).string();
      r.sets = c.sets;
      r.sets.insert(r.sets.end(), o.sets.begin(), o.sets.end());
      r.solver = solver;
      r.dir = out / "runs" / c.id / solver;
      r.log_dir = out / "logs";
      r.threads = o.threads;
      r.timeout_s = o.case_timeout_s;
      prepare(r, exe, o.fresh);
      runs.push_back(std::move(r));
    }
  if (!o.quiet)
    std::printf("validate (%s plan): %zu cases x %zu solvers in %s, %d at a time\n", o.quick ? "quick" : "full",
                plan.cases.size(), o.solvers.size(), out.c_str(), o.jobs);
  std::fflush(stdout);
  const int stop = execute(runs, exe, o.jobs, o.quiet);
  if (stop) {
    std::fprintf(stderr, "tearlab: validate stopped by signal %d; run it again to resume\n", stop);
    return 128 + stop;
  }

  // analyse, references
  std::vector<v::CaseOutcome> outcomes;
  bool lattice_failed = false, reference_failed = false;
  std::vector<std::string> reference_messages;
  std::size_t k = 0;
  for (const auto& c : plan.cases) {
    v::CaseOutcome co;
    co.spec = c;
    for (std::size_t s = 0; s < o.solvers.size(); ++s, ++k) {
      const SolverRun& r = runs[k];
      v::SolverOutcome so;
      so.solver = r.solver;
      so.status = outcome_status(r.status);
      so.reason = r.reason;
      so.reused = r.action == SolverRun::Action::reuse;
      so.wall_s = r.wall_s;
      if (so.status == v::SolverOutcome::Status::ok) {
        try {
          so.run = v::load_run(r.dir);
          v::write_metrics_json(r.dir / "metrics.json", so.run->metrics);
          v::write_metrics_csv(r.dir / "metrics.csv", so.run->metrics);
          if (std::isfinite(so.run->wall_time_s)) so.wall_s = so.run->wall_time_s;
        } catch (const std::exception& e) {
          so.status = v::SolverOutcome::Status::failed;
          so.reason = std::string("analysis: ") + e.what();
          so.run.reset();
        }
      }
      if (r.solver == "lattice" && so.status != v::SolverOutcome::Status::ok) lattice_failed = true;
      if (c.golden) {
        so.reference_file = refdir / (c.id + "." + r.solver + ".ref");
        if (o.update_reference && so.run) {
          fs::create_directories(refdir, ec);
          v::write_reference(so.reference_file,
                             v::make_reference(so.run->metrics, {{"case", c.id},
                                                                 {"solver", r.solver},
                                                                 {"plan", o.quick ? "quick" : "full"},
                                                                 {"scenario", c.scenario},
                                                                 {"sets", join(r.sets, " ")},
                                                                 {"threads", std::to_string(o.threads)}}));
          reference_messages.push_back("wrote " + so.reference_file.string());
        }
        if (fs::exists(so.reference_file, ec)) {
          so.has_reference = true;
          if (so.run) {
            so.reference = v::check_reference(v::read_reference(so.reference_file), so.run->metrics);
            if (!so.reference.ok) {
              reference_failed = true;
              for (const auto& l : so.reference.lines)
                if (!l.ok)
                  reference_messages.push_back(fmt::format("{} {}: {} = {} (expected {} {})", c.id, r.solver, l.key,
                                                           l.measured, l.expected, l.tolerance));
            }
          } else {
            reference_failed = reference_failed || r.solver == "lattice";
            reference_messages.push_back(fmt::format("{} {}: no run to check ({})", c.id, r.solver, so.reason));
          }
        } else if (o.check_reference && r.solver == "lattice") {
          reference_failed = true;
          reference_messages.push_back(fmt::format("{} {}: no reference file {}", c.id, r.solver,
                                                   so.reference_file.string()));
        }
      }
      co.solvers.push_back(std::move(so));
    }
    outcomes.push_back(std::move(co));
  }

  const v::ValidationReport report = v::build_report(plan, o.solvers, std::move(outcomes));
  io::write_json_summary(out / "report.json", v::report_json(report));
  io::atomic_write_file(out / "table.csv", v::table_csv(report));

  std::vector<std::pair<std::string, std::string>> figures;
  std::string plot_note;
  if (!o.no_plots) {
    for (const auto& f : kFigures) fs::remove(out / f.second, ec);  // no stale figure in the report
    const fs::path script = src / "scripts" / "plot_validation.py";
    std::vector<ChildJob> jobs(1);
    jobs[0].argv = {python_interpreter(), script.string(), out.string()};
    jobs[0].log = out / "logs" / "plot_validation.log";
    jobs[0].timeout_s = 600.0;
    run_children(jobs, 1);
    if (jobs[0].exit_code != 0) {
      plot_note = fmt::format("figures: {} failed ({}); see {}", script.filename().string(),
                              last_error_line(jobs[0].log), jobs[0].log.string());
      std::fprintf(stderr, "tearlab: warning: validate: %s\n", plot_note.c_str());
    }
    for (const auto& f : kFigures)
      if (fs::exists(out / f.second, ec)) figures.push_back(f);
    // the last frame of every run, drawn by `tearlab render` (one child each, --jobs at a time)
    std::vector<ChildJob> renders;
    std::vector<std::pair<std::string, std::string>> render_figures;
    for (const auto& r : runs) {
      const std::string case_id = r.name.substr(0, r.name.rfind('.'));  // name = CASE.SOLVER
      const std::string file = fmt::format("figures/render_{}_{}.png", case_id, r.solver);
      fs::remove(out / file, ec);
      if (!fs::exists(r.dir / "series.pvd", ec)) continue;
      ChildJob j;
      j.argv = {exe.string(), "render", r.dir.string(), "--frame", "last", "--size", "800x450", "--quiet", "-o",
                (out / file).string()};
      j.log = out / "logs" / (r.name + ".render.log");
      j.timeout_s = 300.0;
      renders.push_back(std::move(j));
      render_figures.push_back({v::render_role(case_id, r.solver), file});
    }
    run_children(renders, o.jobs);
    for (std::size_t i = 0; i < renders.size(); ++i) {
      if (renders[i].exit_code == 0 && fs::exists(out / render_figures[i].second, ec))
        figures.push_back(render_figures[i]);
      else
        std::fprintf(stderr, "tearlab: warning: validate: render of %s failed (%s); see %s\n",
                     render_figures[i].second.c_str(), last_error_line(renders[i].log).c_str(),
                     renders[i].log.c_str());
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double run_total = 0.0;
  for (const auto& r : runs) run_total += r.wall_s;
  char date[64];
  const std::time_t now = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M", std::localtime(&now));
  std::vector<std::string> header = {
      fmt::format("Command: `tearlab validate{} --jobs {} --threads {} --solvers {}{}{}{}{}{}`, {}.",
                  o.quick ? " --quick" : "", o.jobs, o.threads, join(o.solvers, ","),
                  o.cases.empty() ? "" : " --cases " + join(o.cases, ","),
                  o.seeds > 1 ? fmt::format(" --seeds {}", o.seeds) : std::string(),
                  o.phase_D.empty() ? "" : " --phase-D " + join(o.phase_D, ","),
                  o.phase_ratio.empty() ? "" : " --phase-ratio " + join(o.phase_ratio, ","),
                  o.sets.empty() ? "" : " --set " + join(o.sets, " --set "), date),
      fmt::format("{} cases × {} solvers; wall time of this validate {:.0f} s; sum of the run times {:.0f} s.",
                  plan.cases.size(), o.solvers.size(), wall, run_total)};
  if (!plot_note.empty()) header.push_back(plot_note);
  io::atomic_write_file(out / "report.md", v::report_markdown(report, figures, header));

  if (!o.quiet || reference_failed) {
    std::printf("\n%s %s\n", pad("quantity", 56).c_str(), join(o.solvers, " | ").c_str());
    for (const auto& row : report.table) {
      std::string cells;
      for (const auto& c : row.cells) cells += (cells.empty() ? "" : " | ") + c.verdict;
      std::printf("%s %s\n", pad(row.quantity, 56).c_str(), cells.c_str());
    }
  }
  for (const auto& m : reference_messages) std::printf("reference: %s\n", m.c_str());
  std::printf("wrote %s (%.0f s)\n", (out / "report.md").c_str(), wall);
  if (o.check_reference && reference_failed) {
    std::fprintf(stderr, "tearlab: error: validate: the golden references do not match (see above)\n");
    return 1;
  }
  if (lattice_failed) {
    std::fprintf(stderr, "tearlab: error: validate: a lattice run failed (see %s)\n", (out / "report.md").c_str());
    return 1;
  }
  return 0;
}

}  // namespace tearlab::app
