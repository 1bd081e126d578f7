#include "apps/sheet_setup.hpp"

#include <fmt/format.h>

#include <omp.h>

#include <chrono>
#include <stdexcept>

#include "meshing/fem_mesh.hpp"
#include "meshing/mesh_jitter.hpp"
#include "meshing/random_lattice.hpp"
#include "meshing/stats.hpp"

namespace tearlab::app {

meshing::SheetGeometry sheet_geometry(const io::Scenario& s) {
  meshing::SheetGeometry g;
  g.length = s.sheet.length;
  g.width = s.sheet.width;
  g.notch_length = s.sheet.notch_length;
  g.notch_width = s.sheet.notch_width;
  g.notch_y = s.sheet.notch_y;
  return g;
}

namespace {
// gmsh sets the OpenMP thread count to its own General.NumThreads when it initialises; the
// solvers' thread count is restored after every call into meshing.
struct KeepThreads {
  int n = omp_get_max_threads();
  ~KeepThreads() { omp_set_num_threads(n); }
};
}  // namespace

meshing::Lattice build_lattice(const io::Scenario& s, io::RunLog& log) {
  const KeepThreads keep;
  const auto t0 = std::chrono::steady_clock::now();
  meshing::LatticeOptions opt;
  opt.min_spacing = s.sheet.min_spacing;
  meshing::Lattice lat;
  if (s.sheet.mesh_file.empty()) {
    lat = meshing::make_random_lattice(sheet_geometry(s), s.sheet.thickness, s.sheet.seed, opt);
  } else {
    const meshing::TriMesh domain = meshing::load_mesh_file(s.sheet.mesh_file);
    lat = meshing::make_random_lattice_in_mesh(domain, s.sheet.thickness, s.sheet.seed, opt);
  }
  io::release_free_memory();  // the triangulation's temporaries, before the model is built
  log.info(fmt::format("random lattice (seed {}): {} sites, {} bonds in {:.2f} s; resident memory {:.0f} MB "
                       "(peak {:.0f} MB)",
                       s.sheet.seed, lat.num_sites(), lat.num_bonds(),
                       std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                       io::current_resident_bytes() / 1e6, io::peak_resident_bytes() / 1e6));
  return lat;
}

meshing::TriMesh build_fem_mesh(const io::Scenario& s, io::RunLog& log) {
  const auto t0 = std::chrono::steady_clock::now();
  const meshing::TriMesh mesh = make_scenario_fem_mesh(s);
  log.info(fmt::format("FEM mesh: {} nodes, {} triangles in {:.2f} s", mesh.num_nodes(), mesh.num_elements(),
                       std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()));
  if (s.fem.band_mesh == "random")
    log.info(fmt::format("FEM band: random nodes at band_size {}, seed {} (solver.fem.band_mesh)", s.fem.band_size,
                         s.sheet.seed));
  if (s.fem.mesh_jitter > 0)
    log.info(fmt::format("FEM mesh jitter {} of the shortest edge, seed {}: interior nodes moved in the plane "
                         "(solver.fem.mesh_jitter)",
                         s.fem.mesh_jitter, s.sheet.seed));
  return mesh;
}

void check_fem_mesh_jitter(const io::Scenario& s) {
  // a generated sheet is planar; a user's mesh is made (and jittered) once here to see
  if (s.fem.mesh_jitter > 0 && !s.sheet.mesh_file.empty()) (void)make_scenario_fem_mesh(s);
}

meshing::TriMesh make_scenario_fem_mesh(const io::Scenario& s) {
  const KeepThreads keep;
  meshing::TriMesh mesh;
  if (s.sheet.mesh_file.empty()) {
    meshing::FemMeshOptions opt;
    opt.size = s.fem.mesh_size;
    opt.band_size = s.fem.band_size;
    opt.random_band = s.fem.band_mesh == "random";
    opt.band_seed = s.sheet.seed;
    opt.band_halfwidth = s.fem.band_halfwidth > 0 ? s.fem.band_halfwidth
                                                  : (s.tool.shape == "blade" ? s.tool.blade_width : s.tool.diameter);
    mesh = meshing::make_fem_mesh(sheet_geometry(s), opt);
  } else {
    mesh = meshing::load_mesh_file(s.sheet.mesh_file);
  }
  if (s.fem.mesh_jitter > 0) {
    try {
      meshing::jitter_interior_nodes(mesh, s.fem.mesh_jitter, s.sheet.seed);
    } catch (const std::invalid_argument& e) {  // a curved mesh: the jitter moves nodes in the sheet's plane
      throw io::SpecError(s.source_file, s.resolved.line("solver.fem.mesh_jitter"), "solver.fem.mesh_jitter",
                          fmt::format("{} needs a planar sheet, and {} is not ({})", s.fem.mesh_jitter,
                                      s.sheet.mesh_file.empty() ? std::string("the sheet") : s.sheet.mesh_file,
                                      e.what()));
    }
  }
  return mesh;
}

io::Frame lattice_reference_frame(const io::Scenario& s, const meshing::Lattice& lat) {
  Eigen::Matrix2Xi B(2, lat.num_bonds());
  Eigen::VectorXd len(lat.num_bonds()), dual(lat.num_bonds());
  for (int b = 0; b < lat.num_bonds(); ++b) {
    const auto& e = lat.bonds[static_cast<std::size_t>(b)];
    B(0, b) = e[0];
    B(1, b) = e[1];
    len[b] = (lat.X.col(e[1]) - lat.X.col(e[0])).norm();
    dual[b] = lat.bond_dual_length[static_cast<std::size_t>(b)];
  }
  io::Frame f = io::points_and_lines(lat.X, B);
  f.add_point_scalar("site_area", Eigen::Map<const Eigen::VectorXd>(lat.site_area.data(), lat.num_sites()));
  std::vector<int> flags(lat.edge_flags.begin(), lat.edge_flags.end()), clamped(flags.size(), 0);
  std::uint8_t mask = 0;
  for (const auto& e : s.sheet.clamped) mask |= meshing::edge_bit_from_name(e);
  for (std::size_t k = 0; k < flags.size(); ++k) clamped[k] = (lat.edge_flags[k] & mask) ? 1 : 0;
  f.add_point_int("edge_flags", flags);
  f.add_point_int("clamped", clamped);
  f.add_cell_scalar("bond_length", len);
  f.add_cell_scalar("dual_length", dual);
  f.add_string("units", io::units_banner(s));
  return f;
}

io::Frame fem_mesh_frame(const io::Scenario& s, const meshing::TriMesh& mesh) {
  Eigen::Matrix3Xi F(3, mesh.num_elements());
  Eigen::VectorXd q(mesh.num_elements());
  for (int e = 0; e < mesh.num_elements(); ++e) {
    const auto& t = mesh.F[static_cast<std::size_t>(e)];
    F.col(e) << t[0], t[1], t[2];
    q[e] = meshing::triangle_quality(mesh.V.col(t[0]), mesh.V.col(t[1]), mesh.V.col(t[2]));
  }
  io::Frame f = io::triangles(mesh.V, F);
  f.add_cell_scalar("quality", q);
  std::vector<int> flags(mesh.edge_flags.begin(), mesh.edge_flags.end());
  if (flags.size() != static_cast<std::size_t>(mesh.num_nodes())) flags.assign(static_cast<std::size_t>(mesh.num_nodes()), 0);
  f.add_point_int("edge_flags", flags);
  f.add_string("units", io::units_banner(s));
  return f;
}

}  // namespace tearlab::app
