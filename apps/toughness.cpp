#include "apps/toughness.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>

#include "apps/commands.hpp"
#include "apps/run_dir.hpp"
#include "apps/sheet_setup.hpp"
#include "fem/petsc_newton.hpp"
#include "fem/shell_run.hpp"
#include "io/csv_writer.hpp"
#include "io/scenario.hpp"
#include "lattice/dynamics.hpp"
#include "lattice/solver.hpp"

namespace fs = std::filesystem;

namespace tearlab::app {

namespace {

struct SolverTear {
  std::string solver;
  std::vector<validation::TearSample> samples;
  validation::ToughnessFit fit;
  double wall_s = 0;
  double balance_error_relative = 0;  ///< of the solver's own book, with the pull's work
  int tensile = 0, shear = 0;         ///< broken bonds / deleted triangles by mode
  std::string note;                   ///< why the run ended early, if it did
};

// The scenario of the specimen: the strip with its slit, the material and numerics of `s`, no
// tool, no substrate. Lengths of the specimen are in units of the thickness h.
io::Scenario trouser_scenario(const io::Scenario& s, const validation::TrouserTear& t) {
  io::Scenario r = s;
  const double h = s.sheet.thickness;
  r.sheet.length = t.length * h;
  r.sheet.width = t.width * h;
  r.sheet.notch_length = t.slit * h;
  r.sheet.notch_width = 0;
  r.sheet.notch_y = 0;
  r.sheet.mesh_file.clear();
  r.sheet.clamped = {"x1"};
  r.substrate.enabled = false;
  return r;
}

void write_samples(const fs::path& file, const io::Scenario& s, const std::vector<validation::TearSample>& v,
                   const std::string& what) {
  const std::string ul = s.si_units ? "m" : "h", ue = s.si_units ? "J" : "E h^3", uf = s.si_units ? "N" : "E h^2";
  io::CsvWriter w(file,
                  {{"opening", ul}, {"tip", ul}, {"work", ue}, {"fracture", ue}, {"plastic", ue}, {"dissipated", ue}, {"force", uf}},
                  {io::units_banner(s), "trouser tear (validation/toughness.hpp), " + what});
  for (const validation::TearSample& x : v) w.write_row({x.opening, x.tip, x.work, x.fracture, x.plastic, x.dissipated, x.force});
}

// The lattice: leg-end sites moved along z by +-tool.speed each, the pull's work summed from the
// bonds' force on them (trapezoidal in time).
SolverTear lattice_tear(const io::Scenario& s0, const ToughnessOptions& o, const fs::path& dir, io::RunLog& log) {
  SolverTear r;
  r.solver = "lattice";
  const auto t0 = std::chrono::steady_clock::now();
  const io::Scenario s = trouser_scenario(s0, o.tear);
  const double h = s.sheet.thickness;
  const meshing::Lattice lat = build_lattice(s, log);
  lattice::Model m = lattice::model_from_scenario(s, lat);
  std::vector<int> up, down;
  for (int k = 0; k < m.n; ++k) {
    const std::uint8_t f = m.edge_flags[static_cast<std::size_t>(k)];
    if ((f & (meshing::edge::Y0 | meshing::edge::Y1)) && m.X_ref(0, k) > (o.tear.slit + o.tear.clamp_margin) * h)
      m.fixed[static_cast<std::size_t>(k)] = 1;
    if (f & meshing::edge::X0) {
      // held along the pull only when the ends slide: the other components integrate freely
      // (as LAMMPS' fix move with NULL components)
      m.fixed[static_cast<std::size_t>(k)] = o.tear.ends_slide ? 0 : 1;
      (m.X_ref(1, k) > 0 ? up : down).push_back(k);
    }
  }
  lattice::DynamicsParams p = lattice::dynamics_from_scenario(s, m);
  p.tool.reset();
  p.substrate.reset();
  lattice::Dynamics d(m, p);
  const double v = s.tool.speed, dt = p.dt;
  const std::int64_t steps = static_cast<std::int64_t>(std::ceil(o.tear.opening * h / (2 * v * dt)));
  const std::int64_t every = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(0.1 * h / (2 * v * dt))));
  log.info(fmt::format("lattice trouser tear: {} sites ({} + {} pulled), {} bonds, dt {:.4g}, {} steps, legs at "
                       "{:.4g} each",
                       m.n, up.size(), down.size(), m.bonds.size(), dt, steps, v));
  const int ax = 2;  // the pull is along z
  // pulling force along the opening: the pull holds each end site against the bonds' force F
  auto pull = [&]() {
    double f = 0;
    for (int k : up) f -= d.forces()(ax, k);
    for (int k : down) f += d.forces()(ax, k);
    return f;
  };
  double tip = o.tear.slit * h, work = 0, f_prev = pull();
  const double dz = v * dt;
  auto sample = [&](std::int64_t step) {
    const lattice::EnergyBudget b = d.budget();
    r.samples.push_back({2 * dz * static_cast<double>(step), tip, work, b.fracture, b.plastic, b.dissipated(), f_prev / 2});
    r.balance_error_relative = work > 0 ? std::abs(b.balance_error() + work) / work : 0;
  };
  sample(0);
  for (std::int64_t st = 1; st <= steps; ++st) {
    for (int k : up) d.model().X(ax, k) += dz;
    for (int k : down) d.model().X(ax, k) -= dz;
    d.step();
    if (o.tear.ends_slide) {  // back onto the prescribed path, at rest along it
      const double z = dz * static_cast<double>(st);
      for (int k : up) {
        d.model().X(ax, k) = m.X_ref(ax, k) + z;
        d.model().V(ax, k) = 0;
      }
      for (int k : down) {
        d.model().X(ax, k) = m.X_ref(ax, k) - z;
        d.model().V(ax, k) = 0;
      }
    }
    const double f = pull();
    work += 0.5 * (f + f_prev) * dz;
    f_prev = f;
    for (const lattice::BreakEvent& e : d.take_breaks()) {
      ++(e.mode == 1 ? r.tensile : r.shear);
      const lattice::BondRecord& b = m.bonds[static_cast<std::size_t>(e.bond)];
      tip = std::max(tip, 0.5 * (m.X_ref(0, b.i) + m.X_ref(0, b.j)));
    }
    if (st % every == 0 || st == steps) {
      sample(st);
      log.progress(static_cast<std::uint64_t>(st), static_cast<std::uint64_t>(steps),
                   fmt::format("opening {:.1f} tip {:.1f}", 2 * dz * static_cast<double>(st), tip));
    }
  }
  log.end_progress();
  write_samples(dir / "tear.csv", s, r.samples, "lattice");
  log.info(fmt::format("lattice: {} bonds broke in tension, {} in shear", r.tensile, r.shear));
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

// The FEM: the same strip as a quasi-static shell problem, meshed uniformly at the crack band's
// size; the leg ends are displacement supports (+-opening/2 along z at load factor 1), the far
// end and the lateral edges clamped.
SolverTear fem_tear(const io::Scenario& s0, const ToughnessOptions& o, const fs::path& dir, io::RunLog& log) {
  SolverTear r;
  r.solver = "fem";
  const auto t0 = std::chrono::steady_clock::now();
  io::Scenario s = trouser_scenario(s0, o.tear);
  const double h = s.sheet.thickness;
  const double le = s.fem.band_size > 0 ? s.fem.band_size : s.fem.mesh_size;
  // the element of the tearing runs (solver.fem.bending = auto picks another for shell problems)
  if (s.fem.bending == "auto") s.fem.bending = "midedge_average";
  s.solver_kind = "fem";
  s.shell = io::ShellProblemParams{};
  s.shell.enabled = true;
  const double step = o.fem_step > 0 ? o.fem_step * h : 0.25 * le;
  s.shell.steps = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(o.tear.opening * h / step)));
  s.fem.mesh_size = le;  // uniform: no band finer than the rest
  s.fem.band_size = le;
  meshing::TriMesh mesh = make_scenario_fem_mesh(s);
  // groups: each leg's end (the side of a mouth node is that of its triangles: the slit's nodes
  // are duplicated), the lateral edges of the uncut part
  std::vector<int> side(static_cast<std::size_t>(mesh.num_nodes()), 0);
  for (const auto& t : mesh.F) {
    const double yc = (mesh.V(1, t[0]) + mesh.V(1, t[1]) + mesh.V(1, t[2])) / 3;
    for (int v : t) side[static_cast<std::size_t>(v)] = yc > 0 ? 1 : -1;
  }
  const int ax = 2;  // the pull is along z
  auto& g = mesh.node_groups;
  for (int v : g.at("x0")) g[side[static_cast<std::size_t>(v)] > 0 ? "leg_up" : "leg_down"].push_back(v);
  for (const char* e : {"y0", "y1"})
    for (int v : g.at(e))
      if (mesh.V(0, v) > (o.tear.slit + o.tear.clamp_margin) * h) g["sides"].push_back(v);
  for (auto& [name, nodes] : g) std::sort(nodes.begin(), nodes.end());
  auto entry = [&](const std::string& kind, const std::string& group, std::vector<double> value) {
    io::ShellEntry e;
    if (kind == "displacement" && o.tear.ends_slide) e.components = {std::string(1, static_cast<char>('x' + ax))};
    e.name = "toughness." + group;
    e.kind = kind;
    e.group = group;
    e.value = std::move(value);
    return e;
  };
  const double D = o.tear.opening * h;
  std::vector<double> up(3, 0.0), down(3, 0.0);
  up[static_cast<std::size_t>(ax)] = D / 2;
  down[static_cast<std::size_t>(ax)] = -D / 2;
  s.shell.supports = {entry("displacement", "leg_up", up), entry("displacement", "leg_down", down),
                      entry("clamped", "x1", {}), entry("clamped", "sides", {})};
  log.info(fmt::format("fem trouser tear: {} nodes, {} triangles (element size {:.3g}), {} load steps of {:.3g} of "
                       "opening, bending {}",
                       mesh.num_nodes(), mesh.num_elements(), le, s.shell.steps, D / s.shell.steps, s.fem.bending));
  // the path is prescribed: only the triangles of the band |y| < path_halfwidth along the slit's
  // line, ahead of the slit, may fail (the FEM's own choice of path is the paired runs' question, not the material's)
  fem::ShellRunOptions ro;
  if (o.tear.path_halfwidth > 0) {
    ro.breakable.resize(static_cast<std::size_t>(mesh.num_elements()));
    for (std::size_t f = 0; f < mesh.F.size(); ++f) {
      const auto& t = mesh.F[f];
      const double xc = (mesh.V(0, t[0]) + mesh.V(0, t[1]) + mesh.V(0, t[2])) / 3;
      const double yc = (mesh.V(1, t[0]) + mesh.V(1, t[1]) + mesh.V(1, t[2])) / 3;
      ro.breakable[f] = std::abs(yc) < o.tear.path_halfwidth * le && xc > o.tear.slit * h ? 1 : 0;
    }
  }
  fs::create_directories(dir);
  try {
    const fem::PetscSession petsc(s.fem.petsc_options);
    fem::run_shell(s, mesh, dir, log, ro);
  } catch (const io::SpecError&) {
    throw;
  } catch (const std::exception& e) {
    r.note = e.what();
    log.warn(fmt::format("fem trouser tear ended early: {}", e.what()));
  }
  const io::CsvTable hist = io::read_csv(dir / "history.csv");
  std::vector<std::pair<double, double>> deleted;  // (load factor, x)
  if (fs::exists(dir / "crack_path.csv")) {
    const io::CsvTable c = io::read_csv(dir / "crack_path.csv");
    for (Eigen::Index k = 0; k < c.data.rows(); ++k)
      deleted.emplace_back(c.data(k, static_cast<Eigen::Index>(c.index_of("time"))),
                           c.data(k, static_cast<Eigen::Index>(c.index_of("x"))));
  }
  const Eigen::VectorXd lam = hist.column("load_factor"), W = hist.column("W_external"),
                        Ed = hist.column("E_deleted"), Wp = hist.column("W_plastic"), Wr = hist.column("W_regularisation"), err = hist.column("balance_error");
  double tip = o.tear.slit * h;
  std::size_t next = 0;
  std::sort(deleted.begin(), deleted.end());
  for (Eigen::Index k = 0; k < lam.size(); ++k) {
    while (next < deleted.size() && deleted[next].first <= lam[k] * (1 + 1e-12)) tip = std::max(tip, deleted[next++].second);
    const double f = k > 0 && lam[k] > lam[k - 1] ? (W[k] - W[k - 1]) / (D * (lam[k] - lam[k - 1])) : 0.0;
    r.samples.push_back({D * lam[k], tip, W[k], Ed[k], Wp[k], Ed[k] + Wp[k] + Wr[k], f});
  }
  if (lam.size() > 0 && W[lam.size() - 1] > 0) r.balance_error_relative = std::abs(err[lam.size() - 1]) / W[lam.size() - 1];
  write_samples(dir / "tear.csv", s, r.samples, "fem");
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace

CLI::App* add_toughness_command(CLI::App& app, ToughnessOptions& o) {
  CLI::App* c = app.add_subcommand("toughness", "tearing toughness of a scenario's material: a trouser tear with each solver");
  c->add_option("scenario", o.scenario, "scenario file (TOML): material, thickness and each solver's numerics")->required();
  c->add_option("--set", o.sets, "override a key: section.key=value (repeatable)");
  c->add_option("--solvers", o.solvers, "lattice, fem or lattice,fem")->check(CLI::IsMember({"lattice", "fem", "lattice,fem", "fem,lattice"}));
  c->add_option("--out,-o", o.out, "output directory (default: out/toughness/<scenario name>)");
  c->add_option("--threads,-t", o.threads, "OpenMP threads (default: all cores)")->check(CLI::Range(1, 1024));
  c->add_option("--length", o.tear.length, "strip length [h]")->check(CLI::PositiveNumber);
  c->add_option("--width", o.tear.width, "strip width [h]")->check(CLI::PositiveNumber);
  c->add_option("--slit", o.tear.slit, "slit length [h]")->check(CLI::PositiveNumber);
  c->add_option("--opening", o.tear.opening, "final opening of the legs [h]")->check(CLI::PositiveNumber);
  c->add_option("--window", o.window, "tip positions A B of the steady window [h]")->expected(2);
  c->add_option("--fem-step", o.fem_step, "opening per FEM load step [h] (default: band_size / 4)")->check(CLI::PositiveNumber);
  c->add_option("--clamp-margin", o.tear.clamp_margin, "lateral edges clamped beyond slit + this [h]")->check(CLI::NonNegativeNumber);
  c->add_option("--path-halfwidth", o.tear.path_halfwidth,
                "FEM: only triangles with centroid |y| below this many element sizes may fail (0: any)")->check(CLI::NonNegativeNumber);
  c->add_flag("!--ends-held", o.tear.ends_slide,
              "hold the leg ends in all three directions (default: along the pull only, free to slide in x and y)");
  c->add_flag("--quiet,-q", o.quiet, "no progress or log lines on stdout");
  c->add_flag("--overwrite", o.overwrite, "replace an earlier run in the output directory");
  return c;
}

int cmd_toughness(ToughnessOptions o) {
  if (o.threads > 0) omp_set_num_threads(o.threads);
  io::Scenario s = io::load_scenario(o.scenario, o.sets);
  check_lattice_scenario(s);
  if (o.window.size() == 2) {
    o.tear.window_from = o.window[0];
    o.tear.window_to = o.window[1];
  }
  const validation::TrouserTear& t = o.tear;
  if (!(t.slit < t.window_from && t.window_from < t.window_to && t.window_to < t.length))
    throw io::SpecError(o.scenario, 0, "--window",
                        fmt::format("need slit < window start < window end < length (got {}, {}, {}, {} h)", t.slit,
                                    t.window_from, t.window_to, t.length));
  if (!std::isfinite(s.material.fracture_strain))
    throw io::SpecError(o.scenario, s.resolved.line("material.fracture_strain"), "material.fracture_strain",
                        "must be finite for a toughness test: the strip must tear");
  RunDirOptions ro;
  ro.out_override = o.out.empty() ? (fs::path("out") / "toughness" / s.name).string() : o.out;
  ro.quiet = o.quiet;
  ro.overwrite = o.overwrite;
  RunDir dir(s, ro, "toughness");
  io::RunLog& log = dir.log();
  const double h = s.sheet.thickness, Eh = s.material.E * h;
  log.info(fmt::format("trouser tear {}h x {}h, slit {}h, opening to {}h, window {}-{}h; material: E {}, nu {}, "
                       "yield strain {}, fracture strain {}",
                       t.length, t.width, t.slit, t.opening, t.window_from, t.window_to, s.material.E, s.material.nu,
                       s.material.yield_strain, s.material.fracture_strain));
  std::vector<SolverTear> runs;
  if (o.solvers.find("lattice") != std::string::npos) {
    fs::create_directories(dir.path() / "lattice");
    runs.push_back(lattice_tear(s, o, dir.path() / "lattice", log));
  }
  if (o.solvers.find("fem") != std::string::npos) runs.push_back(fem_tear(s, o, dir.path() / "fem", log));
  const std::string ue = s.si_units ? "J/m^2" : "E h", uf = s.si_units ? "N" : "E h^2";
  io::CsvWriter csv(dir.file("toughness.csv"),
                    {{"solver", "-"}, {"Gamma_dissipated", ue}, {"Gamma_work", ue}, {"Gamma_book", ue}, {"force_mean", uf},
                     {"tip_from", "h"}, {"tip_to", "h"}, {"opening_from", "h"}, {"opening_to", "h"},
                     {"balance_error_relative", "-"}, {"wall_s", "s"}, {"ok", "-"}},
                    {io::units_banner(s), "trouser tear (validation/toughness.hpp) of " + s.source_file, "solver: 0 lattice, 1 fem"});
  int rc = 0;
  std::map<std::string, double> gamma;
  for (SolverTear& r : runs) {
    r.fit = validation::steady_toughness(r.samples, t, h);
    const auto& f = r.fit;
    csv.write_row({r.solver == "lattice" ? 0.0 : 1.0, f.gamma_dissipated / (s.si_units ? 1.0 : Eh),
                   f.gamma_work / (s.si_units ? 1.0 : Eh),
                   f.gamma_book / (s.si_units ? 1.0 : Eh), f.force_mean / (s.si_units ? 1.0 : Eh * h), f.tip_from / h,
                   f.tip_to / h, f.opening_from / h, f.opening_to / h, r.balance_error_relative, r.wall_s,
                   f.ok ? 1.0 : 0.0});
    if (!f.ok) {
      log.error(fmt::format("{}: no steady tear: {}{}", r.solver, f.message, r.note.empty() ? "" : " (" + r.note + ")"));
      rc = 1;
      continue;
    }
    gamma[r.solver] = f.gamma_dissipated / Eh;
    log.info(fmt::format("{}: Gamma_dissipated/(E h) = {:.4f}, Gamma_work/(E h) = {:.4f}, Gamma_book/(E h) = {:.4f}, mean pull {:.4g} {} (tip {:.1f} -> "
                         "{:.1f} h at opening {:.1f} -> {:.1f} h), energy balance error {:.2f} %, wall {:.1f} s",
                         r.solver, f.gamma_dissipated / Eh, f.gamma_work / Eh, f.gamma_book / Eh, f.force_mean / (Eh * h), uf, f.tip_from / h,
                         f.tip_to / h, f.opening_from / h, f.opening_to / h, 100 * r.balance_error_relative, r.wall_s));
  }
  if (gamma.count("lattice") && gamma.count("fem"))
    log.info(fmt::format("Gamma_fem / Gamma_lattice = {:.3f}", gamma["fem"] / gamma["lattice"]));
  log.info(fmt::format("wrote {}", dir.path().string()));
  return rc;
}

}  // namespace tearlab::app
