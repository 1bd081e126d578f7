// tearlab — command-line front end.
//
//   tearlab run SCENARIO [--set k=v]... [--out DIR] [--threads N] [--quiet] [--overwrite]
//   tearlab resume OUTDIR [--threads N] [--quiet]   continue an interrupted run (checkpoint.bin)
//   tearlab analyse OUTDIR          validation metrics of a finished run
//   tearlab compare SCENARIO | DIR_A DIR_B   lattice vs FEM comparison (apps/compare.hpp)
//   tearlab validate [--quick]      the paper's experiments and a report (apps/validate.hpp)
//   tearlab render OUTDIR [...]     PNG pictures of a run's frames, without a display (apps/render.hpp)
//   tearlab toughness SCENARIO    Gamma of its material, a trouser tear with each solver (apps/toughness.hpp)
//   tearlab mesh SCENARIO [...]     write the lattice and the FEM mesh to VTK, print statistics
//   tearlab check SCENARIO [...]    validate a scenario and print it resolved
//   tearlab spec [--markdown]       every scenario key with type, default, unit, range, doc
//
// Exit codes: 0 success, 1 runtime failure, 2 bad input (scenario, options, files, an unusable
// checkpoint), 130 / 143 stopped by SIGINT / SIGTERM after writing a checkpoint (`resume` goes on).
// Bad input is reported as ONE line: "tearlab: error: FILE:LINE: key 'K': reason".

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <iostream>

#include "apps/analyse.hpp"
#include "apps/commands.hpp"
#include "apps/compare.hpp"
#include "apps/render.hpp"
#include "apps/toughness.hpp"
#include "apps/validate.hpp"
#include "io/scenario.hpp"

namespace {

struct Common {
  std::string scenario;
  std::vector<std::string> sets;
  tearlab::app::RunDirOptions dir;
  int threads = 0;
};

void add_common(CLI::App* c, Common& o) {
  c->add_option("scenario", o.scenario, "scenario file (TOML)")->required();
  c->add_option("--set", o.sets, "override a key: section.key=value (repeatable)");
  c->add_option("--out,-o", o.dir.out_override, "output directory (default: output.directory)");
  c->add_option("--threads,-t", o.threads, "OpenMP threads (default: all cores)")->check(CLI::Range(1, 1024));
  c->add_flag("--quiet,-q", o.dir.quiet, "no progress or log lines on stdout");
  c->add_flag("--overwrite", o.dir.overwrite, "replace an earlier run in the output directory");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tearlab: forced tearing of thin sheets (lattice and shell FEM solvers)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "tearlab 0.1.0");

  Common run_o, mesh_o, check_o;
  CLI::App* run = app.add_subcommand("run", "run a scenario with the solver it names (solver.kind)");
  add_common(run, run_o);
  CLI::App* mesh = app.add_subcommand("mesh", "write the random lattice and the FEM mesh of a scenario to VTK");
  add_common(mesh, mesh_o);
  CLI::App* check = app.add_subcommand("check", "validate a scenario and print it with every default filled in");
  check->add_option("scenario", check_o.scenario, "scenario file (TOML)")->required();
  check->add_option("--set", check_o.sets, "override a key: section.key=value (repeatable)");
  std::string resume_dir;
  int resume_threads = 0;
  bool resume_quiet = false;
  CLI::App* resume = app.add_subcommand("resume", "continue an interrupted run from OUTDIR/checkpoint.bin");
  resume->add_option("outdir", resume_dir, "output directory of the interrupted run")->required();
  resume->add_option("--threads,-t", resume_threads,
                     "OpenMP threads (default: those of the interrupted run, which continues it bitwise)")
      ->check(CLI::Range(1, 1024));
  resume->add_flag("--quiet,-q", resume_quiet, "no progress or log lines on stdout");
  bool markdown = false;
  std::string analyse_dir;
  bool analyse_quiet = false;
  CLI::App* analyse = app.add_subcommand("analyse", "validation metrics of a finished run (metrics.json, metrics.csv)");
  analyse->add_option("outdir", analyse_dir, "output directory of the run")->required();
  analyse->add_flag("--quiet,-q", analyse_quiet, "write the files only");
  CLI::App* spec = app.add_subcommand("spec", "print the reference of every scenario key");
  spec->add_flag("--markdown", markdown, "Markdown (docs/scenario.md) instead of a TOML template");
  tearlab::app::CompareOptions compare_o;
  CLI::App* compare = tearlab::app::add_compare_command(app, compare_o);
  tearlab::app::ValidateOptions validate_o;
  CLI::App* validate = tearlab::app::add_validate_command(app, validate_o);
  tearlab::app::RenderOptions render_o;
  CLI::App* render = tearlab::app::add_render_command(app, render_o);
  tearlab::app::ToughnessOptions toughness_o;
  CLI::App* toughness = tearlab::app::add_toughness_command(app, toughness_o);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  using tearlab::io::SpecError;
  try {
    if (spec->parsed()) {
      if (markdown) {
        std::cout << tearlab::io::scenario_markdown();
      } else {
        // An empty file is a complete scenario: the paper's brittle cylinder.
        const tearlab::io::Scenario defaults = tearlab::io::parse_scenario("", "defaults.toml");
        std::cout << tearlab::io::resolved_toml(defaults);
      }
      return 0;
    }
    if (check->parsed()) {
      const auto s = tearlab::io::load_scenario(check_o.scenario, check_o.sets);
      tearlab::app::check_lattice_scenario(s);
      std::cout << tearlab::io::resolved_toml(s);
      return 0;
    }
    if (resume->parsed()) return tearlab::app::cmd_resume(resume_dir, resume_threads, resume_quiet);
    if (analyse->parsed()) return tearlab::app::cmd_analyse(analyse_dir, analyse_quiet);
    if (compare->parsed()) return tearlab::app::cmd_compare(compare_o, argv[0]);
    if (validate->parsed()) return tearlab::app::cmd_validate(validate_o, argv[0]);
    if (render->parsed()) return tearlab::app::cmd_render(render_o, argv);
    if (toughness->parsed()) return tearlab::app::cmd_toughness(toughness_o);
    Common& o = run->parsed() ? run_o : mesh_o;
    if (o.threads > 0) omp_set_num_threads(o.threads);
    const auto s = tearlab::io::load_scenario(o.scenario, o.sets);
    if (mesh->parsed()) return tearlab::app::cmd_mesh(s, o.dir);
    return tearlab::app::cmd_run(s, o.dir);
  } catch (const SpecError& e) {
    std::fprintf(stderr, "tearlab: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tearlab: error: %s\n", e.what());
    return 1;
  }
}
