#include "apps/commands.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <chrono>

#include "apps/sheet_setup.hpp"
#include "io/json_summary.hpp"
#include "io/vtk_writer.hpp"
#include "lattice/solver.hpp"
#include "meshing/stats.hpp"

namespace tearlab::app {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

int cmd_mesh(const io::Scenario& s, const RunDirOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  RunDir dir(s, opt, "mesh");
  auto& log = dir.log();

  const meshing::Lattice lat = build_lattice(s, log);
  const meshing::LatticeStats ls = meshing::lattice_stats(lat, s.sheet.thickness);
  log.info(meshing::format_stats(ls));
  io::Frame lf = lattice_reference_frame(s, lat);
  io::write_vtu(dir.file("lattice.vtu"), lf);
  io::PvdSeries series(dir.path(), "series");
  series.add(lf);

  const meshing::TriMesh mesh = build_fem_mesh(s, log);
  const meshing::MeshStats ms = meshing::mesh_stats(mesh);
  log.info(meshing::format_stats(ms));
  io::write_vtu(dir.file("fem_mesh.vtu"), fem_mesh_frame(s, mesh));

  nlohmann::json j;
  j["command"] = "mesh";
  j["scenario"] = s.source_file;
  j["units"] = io::units_banner(s);
  j["threads"] = omp_get_max_threads();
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
  j["fem_mesh"] = {{"nodes", ms.nodes},
                   {"elements", ms.elements},
                   {"quality_min", ms.quality_min},
                   {"quality_mean", ms.quality_mean},
                   {"angle_min_deg", ms.angle_min_deg}};
  j["wall_time_s"] = seconds_since(t0);
  j["exit_status"] = "ok";
  io::write_json_summary(dir.file("summary.json"), j);
  log.info(fmt::format("wrote {} and {} ({:.2f} s)", dir.file("series.pvd").string(),
                       dir.file("fem_mesh.vtu").string(), seconds_since(t0)));
  return 0;
}

int cmd_run(const io::Scenario& s, const RunDirOptions& opt) {
  if (s.solver_kind != "lattice")
    throw io::SpecError(s.source_file, s.resolved.line("solver.kind"), "solver.kind",
                        fmt::format("the \"{}\" solver is not part of this build of tearlab (available: lattice)",
                                    s.solver_kind));
  if (s.material.nu > 1.0 / 3.0)
    throw io::SpecError(s.source_file, s.resolved.line("material.nu"), "material.nu",
                        fmt::format("the beam lattice represents Poisson ratios up to 1/3, got {}", s.material.nu));
  const auto t0 = std::chrono::steady_clock::now();
  RunDir dir(s, opt, "run");
  auto& log = dir.log();
  nlohmann::json j;
  j["command"] = "run";
  j["solver"] = "lattice";
  j["scenario"] = s.source_file;
  j["units"] = io::units_banner(s);
  j["threads"] = omp_get_max_threads();
  try {
    const meshing::Lattice lat = build_lattice(s, log);
    const lattice::LatticeRunResult r = lattice::run_lattice(s, lat, dir.path(), log);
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
    j["energy"] = {{"tool_work", b.tool_work},       {"elastic", b.elastic.total()}, {"repulsion", b.repulsion},
                   {"contact", b.contact_stored},    {"kinetic", b.kinetic},         {"plastic", b.plastic},
                   {"fracture", b.fracture},         {"damping", b.damping},
                   {"friction", b.friction + b.contact_damping}, {"balance_error", b.balance_error()},
                   {"balance_error_relative", r.balance_error_relative}};
    j["energy_balance_ok"] = r.balance_error_relative <= 0.01;
    j["wall_time_s"] = seconds_since(t0);
    j["exit_status"] = "ok";
    io::write_json_summary(dir.file("summary.json"), j);
    log.info(fmt::format("wrote {}", dir.path().string()));
    return 0;
  } catch (const std::exception& e) {
    log.error(e.what());
    j["wall_time_s"] = seconds_since(t0);
    j["exit_status"] = "failed";
    j["error"] = e.what();
    io::write_json_summary(dir.file("summary.json"), j);
    throw;
  }
}

}  // namespace tearlab::app
