#include "apps/commands.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <csignal>
#include <filesystem>
#include <utility>

#include "apps/sheet_setup.hpp"
#include "io/hash.hpp"
#include "io/json_summary.hpp"
#include "io/vtk_writer.hpp"
#include "fem/checkpoint.hpp"
#include "fem/petsc_newton.hpp"
#include "fem/scenario_run.hpp"
#include "fem/shell_run.hpp"
#include "lattice/checkpoint.hpp"
#include "lattice/solver.hpp"
#include "meshing/stats.hpp"

namespace tearlab::app {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Records a run that failed with `e` in its summary, so that the directory is not mistaken for a
// result: logs the error, sets wall_time_s, exit_status "failed" and error (unless the summary
// names one already), and writes `summary` when `write` (rank 0 of a multi-rank run).
void record_failure(io::RunLog& log, nlohmann::json& j, const std::exception& e,
                    std::chrono::steady_clock::time_point t0, const std::filesystem::path& summary, bool write = true) {
  log.error(e.what());
  j["wall_time_s"] = seconds_since(t0);
  j["exit_status"] = "failed";
  if (!j.contains("error")) j["error"] = e.what();
  if (write) io::write_json_summary(summary, j);
}

// The number of the SIGINT/SIGTERM received (0: none); polled by the lattice solver.
volatile std::sig_atomic_t g_stop_signal = 0;
void on_stop_signal(int sig) { g_stop_signal = sig; }

// Routes SIGINT and SIGTERM to on_stop_signal while it lives (and restores the previous
// handlers after). SA_RESETHAND: a second signal of the same kind takes the default action
// (terminates at once); SA_RESTART: interrupted system calls are restarted.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND | SA_RESTART;
    ::sigaction(SIGINT, &sa, &old_int_);
    ::sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignals() {
    ::sigaction(SIGINT, &old_int_, nullptr);
    ::sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

}  // namespace

namespace {

// What the FEM solver cannot run: bad input (exit code 2) naming the key.
void check_fem_scenario(const io::Scenario& s) {
  if (s.fem.quadrature == "simpson" && s.fem.layers % 2 == 0)
    throw io::SpecError(s.source_file, s.resolved.line("solver.fem.layers"), "solver.fem.layers",
                        fmt::format("Simpson's rule through the thickness needs an odd number of layers, got {}",
                                    s.fem.layers));
}

}  // namespace

// What the scenario's solver cannot run: bad input (exit code 2) naming the key.
void check_lattice_scenario(const io::Scenario& s) {
  if (s.solver_kind == "fem") {
    check_fem_scenario(s);
    return;
  }
  if (s.material.nu < 0.227 || s.material.nu > 0.415)
    throw io::SpecError(s.source_file, s.resolved.line("material.nu"), "material.nu",
                        fmt::format("the random beam lattice represents Poisson ratios in [0.227, 0.415] "
                                    "(measured), got {}",
                                    s.material.nu));
}

namespace {

// Runs (or, with `resume`, continues) the lattice solver in `dir` and writes dir/summary.json
// with exit_status "ok", "interrupted" (a stop signal; returns 128 + its number) or "failed"
// (rethrows). A checkpoint that cannot be resumed is bad input: io::SpecError naming the file,
// summary.json left as it was.
int run_lattice_in(const io::Scenario& s, const std::filesystem::path& dir, io::RunLog& log, const char* command,
                   bool resume, std::chrono::steady_clock::time_point t0) {
  nlohmann::json j;
  j["command"] = command;
  j["solver"] = "lattice";
  j["scenario"] = s.source_file;
  j["units"] = io::units_banner(s);
  j["threads"] = omp_get_max_threads();
  lattice::LatticeRunOptions o;
  o.checkpoint_file = dir / "checkpoint.bin";
  o.scenario_hash = lattice::checkpoint_hash(io::read_file_bytes(dir / "scenario.resolved.toml"));
  o.resume = resume;
  o.stop_flag = &g_stop_signal;
  try {
    meshing::Lattice lat = build_lattice(s, log);
    // Installed after meshing (gmsh may install handlers of its own); a signal before this
    // point ends the process before its first step, with nothing to save.
    const StopSignals stop;
    const lattice::LatticeRunResult r = lattice::run_lattice(s, std::move(lat), dir, log, o);
    const auto& b = r.budget;
    j["sites"] = r.sites;
    j["bonds"] = r.bonds;
    j["broken_bonds"] = r.broken;
    j["steps"] = r.steps;
    j["dt"] = r.dt;
    j["time"] = r.time;
    j["tool_travel"] = r.tool_travel;
    j["frames"] = r.frames;
    j["neighbour_rebuilds"] = r.neighbour_rebuilds;
    j["bond_updates_per_second"] = r.bond_updates_per_s;
    j["peak_resident_mb"] = r.peak_resident_bytes / 1e6;
    j["peak_resident_bytes_per_site"] = r.sites > 0 ? static_cast<double>(r.peak_resident_bytes) / r.sites : 0.0;
    j["checkpoints_written"] = r.checkpoints;
    if (r.resumed_from_step >= 0) j["resumed_from_step"] = r.resumed_from_step;
    j["energy"] = {{"tool_work", b.tool_work},       {"elastic", b.elastic.total()}, {"repulsion", b.repulsion},
                   {"contact", b.contact_stored},    {"kinetic", b.kinetic},         {"plastic", b.plastic},
                   {"fracture", b.fracture},         {"damping", b.damping},
                   {"friction", b.friction + b.contact_damping}, {"balance_error", b.balance_error()},
                   {"balance_error_relative", r.balance_error_relative}};
    j["energy_balance_ok"] = r.balance_error_relative <= 0.01;
    j["wall_time_s"] = seconds_since(t0);
    if (r.interrupted) {
      j["exit_status"] = "interrupted";
      j["stop_signal"] = r.stop_signal;
      j["checkpoint"] = o.checkpoint_file.string();
      io::write_json_summary(dir / "summary.json", j);
      return 128 + r.stop_signal;
    }
    j["exit_status"] = "ok";
    io::write_json_summary(dir / "summary.json", j);
    log.info(fmt::format("wrote {}", dir.string()));
    return 0;
  } catch (const lattice::CheckpointError& e) {
    log.error(e.what());
    throw io::SpecError(e.path().string(), 0, "", e.reason());
  } catch (const std::exception& e) {
    record_failure(log, j, e, t0, dir / "summary.json");
    throw;
  }
}

}  // namespace

int cmd_mesh(const io::Scenario& s, const RunDirOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  std::optional<meshing::TriMesh> shell_mesh;
  check_fem_mesh_jitter(s);
  if (s.shell.enabled) {  // a shell problem has no lattice; its node groups are checked first
    shell_mesh = make_scenario_fem_mesh(s);
    fem::check_shell_groups(s, *shell_mesh);
  }
  RunDir dir(s, opt, "mesh");
  auto& log = dir.log();
  nlohmann::json j;
  j["command"] = "mesh";
  j["scenario"] = s.source_file;
  j["units"] = io::units_banner(s);
  j["threads"] = omp_get_max_threads();
  try {
    if (!s.shell.enabled) {
      meshing::Lattice lat = build_lattice(s, log);
      const meshing::LatticeStats ls = meshing::lattice_stats(lat, s.sheet.thickness);
      log.info(meshing::format_stats(ls));
      io::Frame lf = lattice_reference_frame(s, lat);
      io::write_vtu(dir.file("lattice.vtu"), lf);
      io::PvdSeries series(dir.path(), "series");
      series.add(lf);
      j["lattice"] = {{"sites", ls.sites},
                      {"bonds", ls.bonds},
                      {"bond_length_mean", ls.bond_mean},
                      {"bond_length_min", ls.bond_min},
                      {"bond_length_max", ls.bond_max},
                      {"coordination_mean", ls.coordination_mean},
                      {"coordination_mean_interior", ls.coordination_mean_interior},
                      {"coordination_histogram", ls.coordination_histogram},
                      {"site_area_mean_interior", ls.site_area_mean_interior},
                      {"total_area", ls.total_area}};
    }

    const meshing::TriMesh mesh = shell_mesh ? *shell_mesh : build_fem_mesh(s, log);
    const meshing::MeshStats ms = meshing::mesh_stats(mesh);
    log.info(meshing::format_stats(ms));
    io::write_vtu(dir.file("fem_mesh.vtu"), fem_mesh_frame(s, mesh));

    j["fem_mesh"] = {{"nodes", ms.nodes},
                     {"elements", ms.elements},
                     {"quality_min", ms.quality_min},
                     {"quality_mean", ms.quality_mean},
                     {"angle_min_deg", ms.angle_min_deg}};
    j["wall_time_s"] = seconds_since(t0);
    j["exit_status"] = "ok";
    io::write_json_summary(dir.file("summary.json"), j);
    if (s.shell.enabled)
      log.info(fmt::format("wrote {} ({:.2f} s)", dir.file("fem_mesh.vtu").string(), seconds_since(t0)));
    else
      log.info(fmt::format("wrote {} and {} ({:.2f} s)", dir.file("series.pvd").string(),
                           dir.file("fem_mesh.vtu").string(), seconds_since(t0)));
    return 0;
  } catch (const std::exception& e) {
    record_failure(log, j, e, t0, dir.file("summary.json"));
    throw;
  }
}

namespace {

// Runs (or, with `resume`, continues) the FEM solver in `dir` and writes dir/summary.json (rank 0)
// with exit_status "ok", "interrupted" (a stop signal; returns 128 + its number) or "failed"
// (rethrows). A checkpoint that cannot be resumed is bad input (io::SpecError).
int run_fem_in(const io::Scenario& s, const std::filesystem::path& dir, io::RunLog& log, const char* command,
               bool resume, std::uint64_t scenario_hash, std::chrono::steady_clock::time_point t0) {
  nlohmann::json j;
  j["command"] = command;
  j["solver"] = "fem";
  j["scenario"] = s.source_file;
  j["units"] = io::units_banner(s);
  j["threads"] = omp_get_max_threads();
  fem::FemRunOptions o;
  o.checkpoint_file = dir / "checkpoint.bin";
  o.scenario_hash = scenario_hash;
  o.resume = resume;
  o.stop_flag = &g_stop_signal;
  int rank = launch_rank().rank;  // of this process (PETSc is finalised when the catch blocks run)
  try {
    const fem::PetscSession petsc(s.fem.petsc_options);
    j["ranks"] = fem::PetscSession::world_size();
    rank = fem::PetscSession::world_rank();
    const meshing::TriMesh mesh = build_fem_mesh(s, log);
    fem::FemRunResult r;
    try {
      const StopSignals stop;
      r = fem::run_fem(s, mesh, dir, log, o);
    } catch (const fem::FemCheckpointError& e) {
      log.error(e.what());
      throw io::SpecError(e.path().string(), 0, "", e.reason());
    } catch (const std::exception& e) {
      j["error"] = e.what();
      throw;
    }
    j["nodes"] = r.nodes;
    j["elements"] = r.faces;
    j["deleted_elements"] = r.deleted;
    j["steps"] = r.steps;
    j["newton_iterations"] = r.newton_iterations;
    j["cutbacks"] = r.cutbacks;
    j["relaxed_only_resolves"] = r.relaxed_only;
    j["assembly_s"] = r.assembly_s;
    j["linear_solve_s"] = r.solve_s;
    j["time"] = r.time;
    j["tool_travel"] = r.tool_travel;
    j["frames"] = r.frames;
    j["checkpoints_written"] = r.checkpoints;
    if (r.resumed_from_step >= 0) j["resumed_from_step"] = r.resumed_from_step;
    j["energy_guard_margin"] = r.energy_guard_margin;
    j["energy"] = {{"tool_work", r.tool_work},   {"external_work", r.external_work},
                   {"elastic", r.elastic},       {"plastic", r.plastic},
                   {"fracture", r.deleted_energy}, {"contact", r.contact},
                   {"friction", r.friction},     {"regularisation", r.regularisation},
                   {"damping", r.damping},       {"numerical_dissipation", r.numerical},
                   {"kinetic", r.kinetic},       {"balance_error", r.balance_error},
                   {"balance_error_relative", r.balance_error_relative}};
    j["energy_balance_ok"] = r.balance_error_relative <= 0.01;
    j["wall_time_s"] = seconds_since(t0);
    const bool root = rank == 0;
    if (r.interrupted) {
      j["exit_status"] = "interrupted";
      j["stop_signal"] = r.stop_signal;
      j["checkpoint"] = o.checkpoint_file.string();
      if (root) io::write_json_summary(dir / "summary.json", j);
      return 128 + r.stop_signal;
    }
    j["exit_status"] = "ok";
    if (root) io::write_json_summary(dir / "summary.json", j);
    log.info(fmt::format("wrote {}", dir.string()));
    return 0;
  } catch (const io::SpecError&) {
    throw;  // summary.json stays as it was
  } catch (const std::exception& e) {
    record_failure(log, j, e, t0, dir / "summary.json", rank == 0);
    throw;
  }
}

}  // namespace

namespace {

// Runs the shell problem of the scenario ([shell]) in `dir` and writes dir/summary.json (rank 0).
int run_shell_in(const io::Scenario& s, const meshing::TriMesh& mesh, const std::filesystem::path& dir,
                 io::RunLog& log, std::chrono::steady_clock::time_point t0) {
  nlohmann::json j;
  j["command"] = "run";
  j["solver"] = "fem";
  j["problem"] = "shell";
  j["scenario"] = s.source_file;
  j["units"] = io::units_banner(s);
  j["threads"] = omp_get_max_threads();
  int rank = launch_rank().rank;
  try {
    const fem::PetscSession petsc(s.fem.petsc_options);
    j["ranks"] = fem::PetscSession::world_size();
    rank = fem::PetscSession::world_rank();
    log.info(fmt::format("FEM mesh: {} nodes, {} triangles", mesh.num_nodes(), mesh.num_elements()));
    const fem::ShellRunResult r = fem::run_shell(s, mesh, dir, log);
    j["nodes"] = r.nodes;
    j["elements"] = r.faces;
    j["deleted_elements"] = r.deleted;
    j["steps"] = r.steps;
    j["load_factor"] = r.lambda;
    j["newton_iterations"] = r.newton_iterations;
    j["cutbacks"] = r.cutbacks;
    j["assembly_s"] = r.assembly_s;
    j["linear_solve_s"] = r.solve_s;
    j["frames"] = r.frames;
    j["last_step_residuals"] = r.last_residuals;
    nlohmann::json probes = nlohmann::json::array();
    for (std::size_t k = 0; k < r.probe_nodes.size(); ++k)
      probes.push_back({{"position", s.shell.probes[k]}, {"node", r.probe_nodes[k]}, {"displacement", r.probe_displacement[k]}});
    j["probes"] = probes;
    j["reaction"] = r.reaction;
    j["energy_guard_margin"] = r.energy_guard_margin;
    j["energy"] = {{"external_work", r.external_work}, {"elastic", r.elastic},
                   {"plastic", r.plastic},             {"fracture", r.deleted_energy},
                   {"regularisation", r.regularisation}, {"balance_error", r.balance_error},
                   {"balance_error_relative", r.balance_error_relative}};
    j["energy_balance_ok"] = r.balance_error_relative <= 0.01;
    j["wall_time_s"] = seconds_since(t0);
    j["exit_status"] = "ok";
    if (rank == 0) io::write_json_summary(dir / "summary.json", j);
    log.info(fmt::format("wrote {}", dir.string()));
    return 0;
  } catch (const std::exception& e) {
    record_failure(log, j, e, t0, dir / "summary.json", rank == 0);
    throw;
  }
}

}  // namespace

int cmd_run(const io::Scenario& s, const RunDirOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  if (s.shell.enabled) {
    check_lattice_scenario(s);
    check_fem_mesh_jitter(s);
    // the mesh first: the node groups that [shell] names are checked before the directory exists
    const meshing::TriMesh mesh = make_scenario_fem_mesh(s);
    fem::check_shell_groups(s, mesh);
    RunDir dir = RunDir::for_launch(s, opt, "run");
    return run_shell_in(s, mesh, dir.path(), dir.log(), t0);
  }
  if (s.solver_kind == "fem") {
    check_lattice_scenario(s);
    check_fem_mesh_jitter(s);
    // under mpirun every rank runs this; rank 0 makes the directory and writes the files. The hash
    // is that of the text RunDir writes as scenario.resolved.toml (the other ranks need not read it).
    RunDir dir = RunDir::for_launch(s, opt, "run");
    return run_fem_in(s, dir.path(), dir.log(), "run", false, io::fnv1a64(io::resolved_toml(s)), t0);
  }
  check_lattice_scenario(s);
  if (launch_rank().size > 1)
    throw io::SpecError(s.source_file, s.resolved.line("solver.kind"), "solver.kind",
                        fmt::format("the lattice solver runs in one process ({} MPI ranks were launched): use its "
                                    "OpenMP threads (--threads), or solver.kind = \"fem\" under mpirun",
                                    launch_rank().size));
  RunDir dir(s, opt, "run");
  return run_lattice_in(s, dir.path(), dir.log(), "run", false, t0);
}

int cmd_resume(const std::string& out_dir, int threads, bool quiet) {
  namespace fs = std::filesystem;
  const auto t0 = std::chrono::steady_clock::now();
  std::error_code ec;
  const fs::path dir = fs::absolute(out_dir).lexically_normal();
  if (!fs::is_directory(dir, ec)) throw io::SpecError(out_dir, 0, "", "no such run directory");
  const fs::path toml = dir / "scenario.resolved.toml", ckpt = dir / "checkpoint.bin",
                 summary = dir / "summary.json";
  if (!fs::exists(toml, ec))
    throw io::SpecError(toml.string(), 0, "", "missing: the directory holds no tearlab run to resume");
  if (fs::exists(summary, ec)) {
    std::string status;
    try {
      status = io::read_json_file(summary).value("exit_status", "");
    } catch (const std::exception&) {
      // an unreadable summary says nothing about completion; the checkpoint decides
    }
    if (status == "ok")
      throw io::SpecError(summary.string(), 0, "", "the run is complete (exit_status \"ok\"): nothing to resume");
  }
  if (!fs::exists(ckpt, ec))
    throw io::SpecError(ckpt.string(), 0, "",
                        "no checkpoint to resume from (the run stopped before it wrote its first one)");
  const io::Scenario s = io::load_scenario(toml.string());
  check_lattice_scenario(s);
  const bool fem_run = s.solver_kind == "fem";
  std::uint64_t hash = 0;  // of the checkpoint
  int writer_threads = 0;
  try {
    if (fem_run) {
      hash = fem::verify_fem_checkpoint(ckpt).scenario_hash;
    } else {
      const lattice::CheckpointInfo info = lattice::verify_checkpoint(ckpt);
      hash = info.scenario_hash;
      writer_threads = info.threads;
    }
  } catch (const fem::FemCheckpointError& e) {
    throw io::SpecError(ckpt.string(), 0, "", e.reason());
  } catch (const lattice::CheckpointError& e) {
    throw io::SpecError(ckpt.string(), 0, "", e.reason());
  }
  const std::uint64_t scenario_hash = io::fnv1a64(io::read_file_bytes(toml));
  if (hash != scenario_hash)
    throw io::SpecError(ckpt.string(), 0, "",
                        "written for another scenario than " + toml.string() + " (was that file edited?)");
  // the lattice continues bitwise with the thread count of the writer; the FEM with any
  if (threads > 0 || !fem_run) omp_set_num_threads(threads > 0 ? threads : std::max(1, writer_threads));
  const bool root = launch_rank().rank == 0;  // under mpirun (FEM): rank 0 writes, the others read
  if (root) io::remove_atomic_temp_files(dir, "checkpoint.bin");  // leftovers of a kill during a checkpoint
  io::RunLogOptions lo;
  lo.quiet = quiet || !root;
  lo.append = true;
  if (!root) lo.console = lo.error_console = nullptr;
  io::RunLog log(root ? dir / "log.txt" : std::filesystem::path("/dev/null"), lo);
  log.info(fmt::format("tearlab resume {}", dir.string()));
  log.info(io::units_banner(s));
  if (fem_run) return run_fem_in(s, dir, log, "resume", true, scenario_hash, t0);
  if (launch_rank().size > 1)
    throw io::SpecError(toml.string(), s.resolved.line("solver.kind"), "solver.kind",
                        "the lattice solver runs in one process: resume it without mpirun");
  return run_lattice_in(s, dir, log, "resume", true, t0);
}

}  // namespace tearlab::app
