// The FEM solver on a shell problem of a scenario (fem/shell_run.hpp).
#include "fem/shell_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <optional>

#include "fem/failure.hpp"
#include "fem/guards.hpp"
#include "fem/petsc_newton.hpp"
#include "fem/run_common.hpp"
#include "fem/scenario_run.hpp"
#include "io/csv_writer.hpp"
#include "io/vtk_writer.hpp"

namespace tearlab::fem {

namespace {

Eigen::Vector3d vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

std::string join(const std::vector<std::string>& v) {
  std::string o;
  for (const auto& s : v) o += (o.empty() ? "" : ", ") + s;
  return o;
}

// Supports and loads of the scenario's [shell] table; every group must exist in `groups`.
void shell_conditions(const io::Scenario& s, const std::map<std::string, std::vector<int>>& groups,
                      std::vector<Support>& sup, std::vector<Load>& loads) {
  const io::ShellProblemParams& p = s.shell;
  std::vector<std::string> names;
  for (const auto& [g, nodes] : groups) names.push_back(g);
  auto check = [&](const char* key, const std::vector<std::string>& list) {
    for (const std::string& g : list)
      if (!groups.count(g))
        throw io::SpecError(s.source_file, s.resolved.line(key), key,
                            fmt::format("the mesh has no node group '{}' (it has: {})", g, join(names)));
  };
  auto add = [&](const char* key, const std::vector<std::string>& list, SupportKind kind, Eigen::Vector3d v,
                 double angle = 0.0) {
    check(key, list);
    for (const std::string& g : list) sup.push_back({g, kind, v, angle, {true, true, true}});
  };
  add("shell.pinned", p.pinned, SupportKind::Pinned, Eigen::Vector3d::Zero());
  add("shell.clamped", p.clamped, SupportKind::Clamped, Eigen::Vector3d::Zero());
  add("shell.symmetry_x", p.symmetry_x, SupportKind::Symmetry, Eigen::Vector3d::UnitX());
  add("shell.symmetry_y", p.symmetry_y, SupportKind::Symmetry, Eigen::Vector3d::UnitY());
  add("shell.symmetry_z", p.symmetry_z, SupportKind::Symmetry, Eigen::Vector3d::UnitZ());
  add("shell.fix_x", p.fix_x, SupportKind::Fix, Eigen::Vector3d::UnitX());
  add("shell.fix_y", p.fix_y, SupportKind::Fix, Eigen::Vector3d::UnitY());
  add("shell.fix_z", p.fix_z, SupportKind::Fix, Eigen::Vector3d::UnitZ());
  add("shell.displacement_groups", p.displacement_groups, SupportKind::Displacement, vec(p.displacement));
  add("shell.rotation_groups", p.rotation_groups, SupportKind::Rotation, vec(p.rotation_axis),
      p.rotation_angle_deg * M_PI / 180.0);
  check("shell.point_force_groups", p.point_force_groups);
  check("shell.edge_force_groups", p.edge_force_groups);
  check("shell.edge_moment_groups", p.edge_moment_groups);
  for (const std::string& g : p.point_force_groups) loads.push_back({LoadKind::PointForce, g, vec(p.point_force), 0.0});
  for (const std::string& g : p.edge_force_groups) loads.push_back({LoadKind::EdgeForce, g, vec(p.edge_force), 0.0});
  if (p.edge_moment != 0)
    for (const std::string& g : p.edge_moment_groups)
      loads.push_back({LoadKind::EdgeMoment, g, Eigen::Vector3d::Zero(), p.edge_moment});
  if (p.pressure != 0) loads.push_back({LoadKind::Pressure, "", Eigen::Vector3d::Zero(), p.pressure});
  if (vec(p.body_force).norm() > 0) loads.push_back({LoadKind::BodyForce, "", vec(p.body_force), 0.0});

  // [[shell.support]] and [[shell.load]] (shapes checked when the scenario was read)
  auto check_entry = [&](const io::ShellEntry& e) {
    if (!groups.count(e.group))
      throw io::SpecError(s.source_file, e.line, e.name + ".group",
                          fmt::format("the mesh has no node group '{}' (it has: {})", e.group, join(names)));
  };
  auto v3 = [](const std::vector<double>& v) { return Eigen::Vector3d(v[0], v[1], v[2]); };
  for (const io::ShellEntry& e : p.supports) {
    check_entry(e);
    Support x{e.group, SupportKind::Pinned, Eigen::Vector3d::Zero(), 0.0, {true, true, true}};
    if (e.kind == "clamped") x.kind = SupportKind::Clamped;
    if (e.kind == "symmetry_x" || e.kind == "symmetry_y" || e.kind == "symmetry_z") {
      x.kind = SupportKind::Symmetry;
      x.vec = Eigen::Vector3d::Unit(e.kind.back() - 'x');
    }
    if (e.kind == "fix" || e.kind == "displacement") {
      if (e.kind == "fix") x.kind = SupportKind::Fix;
      if (e.kind == "displacement") {
        x.kind = SupportKind::Displacement;
        x.vec = v3(e.value);
      }
      if (!e.components.empty()) {
        x.components = {false, false, false};
        for (const std::string& c : e.components) x.components[static_cast<std::size_t>(c[0] - 'x')] = true;
      }
      if (e.kind == "fix")
        for (int c = 0; c < 3; ++c) x.vec[c] = x.components[static_cast<std::size_t>(c)] ? 1.0 : 0.0;
    }
    if (e.kind == "rotation") {
      x.kind = SupportKind::Rotation;
      x.vec = vec(e.axis);
      x.angle = e.value[0] * M_PI / 180.0;
    }
    sup.push_back(x);
  }
  for (const io::ShellEntry& e : p.loads) {
    check_entry(e);
    Load l{LoadKind::PointForce, e.group, Eigen::Vector3d::Zero(), 0.0};
    if (e.kind == "point_force" || e.kind == "edge_force" || e.kind == "body_force") {
      l.kind = e.kind == "point_force" ? LoadKind::PointForce
               : e.kind == "edge_force" ? LoadKind::EdgeForce
                                        : LoadKind::BodyForce;
      l.vec = v3(e.value);
    } else {
      l.kind = e.kind == "pressure" ? LoadKind::Pressure : LoadKind::EdgeMoment;
      l.value = e.value[0];
    }
    loads.push_back(l);
  }
}

std::map<std::string, std::vector<int>> groups_with_all(const meshing::TriMesh& mesh) {
  std::map<std::string, std::vector<int>> g = mesh.node_groups;
  std::vector<int>& all = g["all"];
  all.resize(static_cast<std::size_t>(mesh.num_nodes()));
  for (std::size_t v = 0; v < all.size(); ++v) all[v] = static_cast<int>(v);
  return g;
}

}  // namespace

void check_shell_groups(const io::Scenario& s, const meshing::TriMesh& mesh) {
  std::vector<Support> sup;
  std::vector<Load> loads;
  const auto groups = groups_with_all(mesh);
  shell_conditions(s, groups, sup, loads);
  // an edge moment or edge force needs boundary edges (both nodes in the group) to act on
  std::map<std::pair<int, int>, int> edge_faces;
  for (const auto& t : mesh.F)
    for (int i = 0; i < 3; ++i) ++edge_faces[std::minmax(t[(i + 1) % 3], t[(i + 2) % 3])];
  auto has_boundary_edge = [&](const std::string& g) {
    std::vector<char> in(static_cast<std::size_t>(mesh.num_nodes()), 0);
    for (int v : groups.at(g)) in[static_cast<std::size_t>(v)] = 1;
    return std::any_of(edge_faces.begin(), edge_faces.end(), [&](const auto& e) {
      const auto [a, b] = e.first;
      return e.second == 1 && in[static_cast<std::size_t>(a)] && in[static_cast<std::size_t>(b)];
    });
  };
  if (s.shell.edge_moment != 0)
    for (const std::string& g : s.shell.edge_moment_groups)
      if (!has_boundary_edge(g))
        throw io::SpecError(s.source_file, s.resolved.line("shell.edge_moment_groups"), "shell.edge_moment_groups",
                            fmt::format("node group '{}' has no boundary edge of the mesh for the moment to act on", g));
  for (const io::ShellEntry& e : s.shell.loads)
    if ((e.kind == "edge_moment" || e.kind == "edge_force") && !has_boundary_edge(e.group))
      throw io::SpecError(s.source_file, e.line, e.name + ".group",
                          fmt::format("node group '{}' has no boundary edge of the mesh for the {} to act on", e.group,
                                      e.kind));
}

ShellRunResult run_shell(const io::Scenario& s, const meshing::TriMesh& mesh, const std::filesystem::path& out_dir,
                         io::RunLog& log, const ShellRunOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  ShellRunResult res;
  const double h = s.sheet.thickness, E = s.material.E;

  ShellMesh sm = detail::shell_mesh(s, mesh);
  sm.groups = groups_with_all(mesh);
  std::vector<Support> sup;
  std::vector<Load> loads;
  shell_conditions(s, sm.groups, sup, loads);
  ShellModel model(std::move(sm), detail::shell_params(s), sup, loads);
  res.nodes = model.nodes();
  res.faces = model.faces();

  // probes: the nearest node to each reference position (of the mesh before the imperfection)
  for (const auto& p : s.shell.probes) {
    int best = 0;
    double d = std::numeric_limits<double>::infinity();
    for (int v = 0; v < mesh.num_nodes(); ++v) {
      const double dv = (mesh.V.col(v) - vec(p)).norm();
      if (dv < d) {
        d = dv;
        best = v;
      }
    }
    res.probe_nodes.push_back(best);
    log.info(fmt::format("probe {} at ({}, {}, {}): node {} at distance {:.3g} {}", res.probe_nodes.size(), p[0], p[1],
                         p[2], best, d, detail::u_len(s)));
  }

  const double F_loads = std::hypot(model.load_vector().norm(), model.moment_force_scale());
  const double F0 = F_loads > 0 ? F_loads : E * h * h;
  // The force residual has a rounding floor: the unknowns are positions, not displacements, so
  // each nodal force carries about E h ulp(|X|) of rounding; measured floors are 0.5-4 times
  // E h eps max|X| sqrt(dofs) (slit annular plate 4.0, pinched hemisphere 0.3). Below 16 times
  // that Newton only stagnates (it did 2-4 iterations more per load step at the floor).
  const double X_max = std::max(model.reference_positions().cwiseAbs().maxCoeff(), h);
  const double floor = E * h * std::numeric_limits<double>::epsilon() * X_max * std::sqrt(double(model.dofs()));
  ShellSolverOptions so;
  so.distributed = true;
  so.newton.atol = std::max(1e-10 * F0, 16.0 * floor);
  so.newton.rtol = 1e-9;
  so.newton.linear = detail::linear_solver(s.fem.linear_solver, false);
  // MUMPS without its scaling: on Sze's four benchmarks the same iterations and results, the LU
  // 13-36 % faster (NewtonOptions::lu_scaling; docs/fem.md)
  so.newton.lu_scaling = false;
  so.regularisation = s.fem.regularisation * E * h;
  so.min_increment = 1e-6;
  // the full Newton step, then the residual-norm search, then a cut-back (ShellSolverOptions)
  so.line_search = ShellSolverOptions::LineSearch::FullStep;
  so.fallback_line_searches = {ShellSolverOptions::LineSearch::Residual};
  so.dynamic = false;
  ShellSolver solver(model, so);
  const bool root = solver.newton().rank() == 0;

  const std::string ul = detail::u_len(s), uf = detail::u_force(s), ue = detail::u_energy(s);
  const std::vector<std::string> comments = {io::units_banner(s), "tearlab fem solver, shell problem: " + s.source_file};
  std::vector<io::CsvColumn> cols = {{"load_factor", "-"}};
  for (std::size_t k = 1; k <= res.probe_nodes.size(); ++k)
    for (const char* c : {"x", "y", "z"}) cols.push_back({fmt::format("probe{}_u{}", k, c), ul});
  for (const char* c : {"x", "y", "z"}) cols.push_back({fmt::format("reaction_{}", c), uf});
  for (const char* c : {"E_elastic", "W_plastic", "E_deleted", "W_regularisation", "W_external", "balance_error"})
    cols.push_back({c, ue});
  cols.push_back({"deleted_elements", "-"});
  cols.push_back({"newton_iterations", "-"});
  std::unique_ptr<io::CsvWriter> hist, crack;
  std::unique_ptr<io::PvdSeries> series;
  if (root) {
    hist = std::make_unique<io::CsvWriter>(out_dir / "history.csv", cols, comments);
    std::vector<std::string> cc = comments;
    cc.push_back("one row per deleted element: reference centroid, load factor (as time and as tool_displacement), "
                 "mode (1 tensile, 2 shear)");
    crack = std::make_unique<io::CsvWriter>(
        out_dir / "crack_path.csv",
        std::vector<io::CsvColumn>{{"x", ul}, {"y", ul}, {"z", ul}, {"time", "-"}, {"tool_displacement", "-"},
                                   {"mode", "-"}},
        cc);
    series = std::make_unique<io::PvdSeries>(out_dir, "series");
  }
  const std::vector<char> mask = model.constrained_mask();
  auto reaction = [&]() {
    const Eigen::VectorXd R = solver.reactions();
    Eigen::Vector3d F = Eigen::Vector3d::Zero();
    for (int d = 0; d < model.dofs(); ++d)
      if (mask[static_cast<std::size_t>(d)]) F[d % 3] += R[d];
    return F;
  };
  auto write_history = [&](int newton) {
    if (!root) return;
    std::vector<double> row = {solver.lambda()};
    for (int v : res.probe_nodes)
      for (int c = 0; c < 3; ++c) row.push_back(solver.x()[3 * v + c] - model.mesh().X(c, v));
    const Eigen::Vector3d F = reaction();
    row.insert(row.end(), {F.x(), F.y(), F.z()});
    const EnergyBook& b = solver.energy();
    row.insert(row.end(), {b.elastic, b.plastic, b.deleted, b.regularisation, b.external_work, b.balance_error(),
                           static_cast<double>(res.deleted), static_cast<double>(newton)});
    hist->write_row(row);
  };
  auto write_frame = [&]() {
    if (!root) return;
    series->add(fem_frame(s, model, solver, solver.lambda()));
  };

  FemGuardLimits gl;
  gl.displacement_bound = 10.0 * (mesh.V.rowwise().maxCoeff() - mesh.V.rowwise().minCoeff()).norm();
  gl.energy_floor = 1e-8 * E * h * h * h * model.nodes();
  gl.length_unit = ul;
  gl.energy_unit = ue;
  FemGuard guard(gl);
  std::optional<io::Frame> last_good;
  auto guard_check = [&]() {
    if (const std::optional<FemBlowUp> bad = guard.check(model, solver)) {
      std::filesystem::path frame;
      if (root && last_good) {
        frame = series->frames_dir() / fmt::format("last_good_{:06d}.vtu", res.steps - 1);
        io::write_vtu(frame, *last_good);
      }
      throw FemBlowUpError(fmt::format("fem: blow-up at load step {} (load factor {:.6g}): {}{}", res.steps,
                                       solver.lambda(), bad->message,
                                       frame.empty() ? std::string() : "; last good frame: " + frame.string()),
                           frame);
    }
    if (root) last_good = fem_frame(s, model, solver, solver.lambda());
  };

  log.info(fmt::format("fem shell problem: {} nodes, {} triangles, {} supports, {} loads, {} thickness points ({}), {} "
                       "rank(s), {} load steps, bending {}; Newton |F| tolerance {:.3g} {} (rounding floor estimate "
                       "{:.3g})",
                       model.nodes(), model.faces(), sup.size(), loads.size(), model.quadrature().z.size(),
                       s.fem.quadrature, solver.newton().size(), s.shell.steps,
                       model.params().bending == Bending::SharedGradient   ? "shared_gradient"
                       : model.params().bending == Bending::QuadraticPatch ? "quadratic_patch"
                                                                           : "midedge_average",
                       so.newton.atol,
                       detail::u_force(s), floor));
  std::vector<double> gamma = detail::scenario_failure_strains(s, model);
  if (!opt.breakable.empty()) {
    if (opt.breakable.size() != gamma.size())
      throw std::invalid_argument(fmt::format("run_shell: {} breakable flags for {} triangles", opt.breakable.size(),
                                              gamma.size()));
    for (std::size_t f = 0; f < gamma.size(); ++f)
      if (!opt.breakable[f]) gamma[f] = std::numeric_limits<double>::infinity();
  }
  guard_check();
  write_history(0);
  write_frame();
  const int steps = static_cast<int>(s.shell.steps);
  const int frame_every = std::max(1, steps / 100);
  for (int k = 1; k <= steps; ++k) {
    const double lam = static_cast<double>(k) / steps;
    const StepReport r = solver.advance(lam, solver.last_increment() > 0 ? -1 : 1.0 / steps);
    res.newton_iterations += r.newton_iterations;
    res.cutbacks += r.cutbacks;
    res.assembly_s += r.assembly_s;
    res.solve_s += r.solve_s;
    if (!r.converged) {
      res.message = fmt::format("fem: load stepping gave up at load factor {:.6g}: {}{}", solver.lambda(), r.message,
                                flat_fold_note(model, solver.x(), detail::u_len(s)));
      write_history(r.newton_iterations);
      write_frame();
      break;
    }
    ++res.steps;
    int step_newton = r.newton_iterations;
    const DeletionReport dr =
        detail::deletion_passes(s, solver, model, gamma, crack.get(), solver.lambda(), solver.lambda());
    res.deleted += dr.deleted;
    step_newton += dr.newton_iterations;
    res.newton_iterations += dr.newton_iterations;
    if (!dr.converged) {
      res.message = fmt::format("fem: re-solve after deleting elements failed at load factor {:.6g}: {}",
                                solver.lambda(), dr.message);
      write_history(step_newton);
      write_frame();
      break;
    }
    guard_check();
    std::string resid;
    for (double v : r.residuals) resid += fmt::format("{}{:.3e}", resid.empty() ? "" : " ", v);
    const std::string fallback_ls =
        r.fallback_line_searches > 0 ? fmt::format(", {} with a fallback line search", r.fallback_line_searches) : "";
    log.info(fmt::format("step {} / {}: load factor {:.6g}, {} Newton iteration(s) ({} substep(s){}, {} cutback(s)), "
                         "|F| of the last substep: {} {}",
                         k, steps, solver.lambda(), step_newton, r.substeps, fallback_ls, r.cutbacks, resid, uf));
    res.last_residuals = r.residuals;
    write_history(step_newton);
    if (k % frame_every == 0 || k == steps) write_frame();
  }
  const EnergyBook& b = solver.energy();
  res.lambda = solver.lambda();
  res.elastic = b.elastic;
  res.plastic = b.plastic;
  res.deleted_energy = b.deleted;
  res.regularisation = b.regularisation;
  res.external_work = b.external_work;
  res.balance_error = b.balance_error();
  res.balance_error_relative = std::abs(b.external_work) > 0 ? std::abs(res.balance_error) / std::abs(b.external_work) : 0;
  res.energy_guard_margin = guard.energy_margin();
  for (int v : res.probe_nodes)
    res.probe_displacement.push_back({solver.x()[3 * v] - model.mesh().X(0, v),
                                      solver.x()[3 * v + 1] - model.mesh().X(1, v),
                                      solver.x()[3 * v + 2] - model.mesh().X(2, v)});
  const Eigen::Vector3d F = reaction();
  res.reaction = {F.x(), F.y(), F.z()};
  res.frames = root ? static_cast<int>(series->size()) : 0;
  res.completed = res.message.empty();
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  log.info(fmt::format("fem: {} steps, {} Newton iterations ({} cutbacks), {} elements deleted; assembly {:.2f} s, "
                       "linear solves {:.2f} s, wall {:.2f} s",
                       res.steps, res.newton_iterations, res.cutbacks, res.deleted, res.assembly_s, res.solve_s,
                       res.wall_s));
  log.info(detail::linear_solver_summary(solver.newton()));
  for (std::size_t k = 0; k < res.probe_nodes.size(); ++k)
    log.info(fmt::format("probe {} (node {}): displacement ({:.6g}, {:.6g}, {:.6g}) {}", k + 1, res.probe_nodes[k],
                         res.probe_displacement[k][0], res.probe_displacement[k][1], res.probe_displacement[k][2], ul));
  log.info(fmt::format("energy: external work {:.6g} = elastic {:.6g} + plastic {:.6g} + deleted {:.6g} + "
                       "regularisation {:.6g}; balance error {:.3g} ({:.2f} % of the work){}",
                       b.external_work, b.elastic, b.plastic, b.deleted, b.regularisation, res.balance_error,
                       100 * res.balance_error_relative, res.balance_error_relative > 0.01 ? "  ** above 1 % **" : ""));
  if (!res.completed) throw std::runtime_error(res.message);
  return res;
}

}  // namespace tearlab::fem
