#include "fem/scenario_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include "contact/scenario_tool.hpp"
#include "contact/tool.hpp"
#include "fem/checkpoint.hpp"
#include "fem/failure.hpp"
#include "fem/guards.hpp"
#include "fem/petsc_newton.hpp"
#include "fem/run_common.hpp"
#include "fem/shell_solver.hpp"
#include "io/csv_writer.hpp"
#include "io/vtk_writer.hpp"

namespace tearlab::fem {

namespace {

using detail::u_energy;
using detail::u_force;
using detail::u_len;
using detail::u_time;

/// after_deletion = continue: the increment after a step that deleted elements, relative to the last
/// one (the release is fastest right after the deletion).
constexpr double kIncrementAfterDeletion = 0.5;
/// solver.fem.step_near_failure applies while the largest failure ratio is at least this.
constexpr double kNearFailureRatio = 0.8;

}  // namespace

io::Frame fem_frame(const io::Scenario& s, const ShellModel& m, const ShellSolver& sol, double time) {
  io::Frame fr;
  const int n = m.nodes();
  fr.points = Eigen::Map<const Eigen::Matrix3Xd>(sol.x().data(), 3, n);
  fr.time = time;
  for (int f = 0; f < m.faces(); ++f) {
    const auto& t = m.face(f);
    fr.add_cell(5, {t[0], t[1], t[2]});  // VTK_TRIANGLE
  }
  const Eigen::Matrix3Xd U = fr.points - m.mesh().X;
  fr.add_point_vector("displacement", U);
  std::vector<Voigt> em, k;
  sol.face_fields(em, k);
  Eigen::MatrixXd E(3, m.faces()), K(3, m.faces());
  Eigen::VectorXd eqp(m.faces()), ws(m.faces()), wb(m.faces());
  std::vector<int> deleted(static_cast<std::size_t>(m.faces()));
  const Voigt33 C = m.params().material.elastic_matrix();
  const double h = m.params().thickness;
  const ThicknessQuadrature& q = m.quadrature();
  for (int f = 0; f < m.faces(); ++f) {
    E.col(f) = em[f];
    K.col(f) = k[f];
    double e = 0;
    Voigt ep_m = Voigt::Zero(), ep_k = Voigt::Zero();
    for (std::size_t i = 0; i < q.z.size(); ++i) {
      const PointState& st = m.state(f)[i];
      e = std::max(e, st.eq_plastic);
      ep_m += q.w[i] * st.eps_p / h;
      ep_k += q.w[i] * q.z[i] * st.eps_p / (h * h * h / 12);
    }
    eqp[f] = e;
    const Voigt a = em[f] - ep_m, b = k[f] - ep_k;
    ws[f] = m.alive(f) ? 0.5 * h * a.dot(C * a) : 0.0;
    wb[f] = m.alive(f) ? 0.5 * h * h * h / 12 * b.dot(C * b) : 0.0;
    deleted[f] = m.alive(f) ? 0 : 1;
  }
  fr.add_cell_vector("membrane_strain", E);
  fr.add_cell_vector("curvature", K);
  fr.add_cell_scalar("eq_plastic_strain", eqp);
  fr.add_cell_scalar("stretching_energy_density", ws);
  fr.add_cell_scalar("bending_energy_density", wb);
  fr.add_cell_int("deleted", deleted);
  fr.add_string("units", io::units_banner(s));
  fr.add_string("solver", "fem");
  fr.add_string("strain_measure", "Green-Lagrange (membrane_strain: E11, E22, 2 E12 in the face's reference frame)");
  return fr;
}

namespace {

// Removes OUT/frames/last_good_*.vtu left by an earlier run of the directory.
void remove_last_good_frames(const std::filesystem::path& frames_dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(frames_dir, ec)) return;
  std::vector<std::filesystem::path> old;
  for (const auto& e : std::filesystem::directory_iterator(frames_dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("last_good_", 0) == 0 && e.path().extension() == ".vtu") old.push_back(e.path());
  }
  for (const auto& p : old) std::filesystem::remove(p, ec);
}

}  // namespace

FemRunResult run_fem(const io::Scenario& s, const meshing::TriMesh& mesh, const std::filesystem::path& out_dir,
                     io::RunLog& log, const FemRunOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  FemRunResult res;
  const double h = s.sheet.thickness, E = s.material.E, Eh = E * h;

  ShellMesh sm = detail::shell_mesh(s, mesh);
  const ShellParams par = detail::shell_params(s);
  std::vector<Support> sup;
  for (const std::string& edge : s.sheet.clamped) sup.push_back({edge, SupportKind::Clamped, {}, 0.0, {true, true, true}});
  ShellModel model(std::move(sm), par, sup, {});
  res.nodes = model.nodes();
  res.faces = model.faces();

  ShellSolverOptions so;
  so.distributed = true;
  so.newton.atol = 1e-9 * Eh * h;
  so.newton.rtol = 1e-9;
  so.newton.linear = detail::linear_solver(s.fem.linear_solver, s.fem.dynamic);
  so.newton.contact_lookahead = s.fem.contact_lookahead;
  so.regularisation = s.fem.regularisation * Eh;
  so.min_increment = s.fem.min_step;
  so.dynamic = s.fem.dynamic;
  so.density = s.material.density;
  so.time_scale = s.tool.speed > 0 ? 1.0 / s.tool.speed : 1.0;
  so.damping = s.fem.damping * std::sqrt(E / s.material.density) / h;
  so.integrator = s.fem.integrator == "backward_euler" ? ShellSolverOptions::Integrator::BackwardEuler
                                                       : ShellSolverOptions::Integrator::Newmark;
  so.on_cutback = [&log](const std::string& why) { log.info("cut-back: " + why); };
  // penalty per node: scaled by the mean nodal area (a lattice site stands for h^2)
  double area = 0;
  for (int f = 0; f < model.faces(); ++f) area += model.reference(f).area;
  const double k_scale = s.fem.contact_scale * area / model.nodes() / (h * h);
  // self-contact: the lattice's repulsion (range h, stiffness per pair of sites) scaled alike; the
  // Newton list holds the pairs within 1.5 h (a load step moves the tool at most solver.fem.step)
  if (s.fem.self_contact) so.self_contact = SelfContactParams{h, k_scale * s.lattice.repulsion_stiffness * Eh, 0.5 * h};
  ShellSolver solver(model, so);
  const contact::Tool tool = contact::scenario_tool(s);
  Obstacle tob{"tool", tool, tool.start(), k_scale * s.tool.stiffness * Eh, 0.5 * h, s.tool.friction, 1e-3 * h, {}};
  solver.add_obstacle(tob, [tool](double sv) { return Eigen::Vector3d(tool.start() + tool.direction() * sv); });
  if (s.substrate.enabled) {
    const contact::Tool sub = contact::make_substrate(s.substrate.height);
    Obstacle sob{"substrate", sub, Eigen::Vector3d::Zero(), k_scale * s.substrate.stiffness * Eh, 0.5 * h, s.substrate.friction,
                 1e-3 * h, {}};
    solver.add_obstacle(sob, [](double) { return Eigen::Vector3d::Zero(); });
  }

  const bool root = solver.newton().rank() == 0;
  const int ranks = solver.newton().size();
  const std::string ul = u_len(s), ut = u_time(s), uf = u_force(s), ue = u_energy(s);
  const double speed = s.tool.speed > 0 ? s.tool.speed : 1.0;
  const double travel = s.tool.travel;

  // loop state, or the checkpoint's
  const bool checkpointing = !opt.checkpoint_file.empty();
  const double ckpt_interval = s.output.checkpoint_interval;
  FemLoopState loop;
  loop.next_history = s.output.history_interval;
  loop.next_frame = s.output.frame_interval;
  loop.next_checkpoint = ckpt_interval > 0 ? ckpt_interval : std::numeric_limits<double>::infinity();
  loop.increment = s.fem.step;
  if (opt.resume) {
    const FemCheckpointInfo info = load_fem_checkpoint(opt.checkpoint_file, opt.scenario_hash, model, solver, loop);
    res.resumed_from_step = info.steps;
    log.info(fmt::format("resumed from {} at load step {} (tool travel {:.6g} {}, {} elements deleted)",
                         opt.checkpoint_file.string(), info.steps, info.lambda, ul, loop.deleted));
    if (info.ranks != ranks)
      log.warn(fmt::format("the checkpoint was written by {} MPI rank(s), this run has {}: the continuation agrees "
                           "with an uninterrupted run to solver tolerance, not to the last digit",
                           info.ranks, ranks));
  }
  res.steps = static_cast<int>(loop.steps);
  res.newton_iterations = static_cast<int>(loop.newton_iterations);
  res.cutbacks = static_cast<int>(loop.cutbacks);
  res.deleted = static_cast<int>(loop.deleted);
  res.assembly_s = loop.assembly_s;
  res.solve_s = loop.solve_s;

  FemFault fault;
  {
    std::string ftext = opt.fault;
    if (ftext.empty())
      if (const char* env = std::getenv("TEARLAB_TEST_FAULT"); env != nullptr) ftext = env;
    fault = parse_fem_fault(ftext);
    if (fault.kind != FemFault::Kind::none)
      log.warn(fmt::format("fault injection active (TEARLAB_TEST_FAULT: {}): this run tests the blow-up guards", ftext));
  }
  FemGuardLimits gl;
  gl.displacement_bound = 10.0 * (s.sheet.length + s.sheet.width);
  gl.energy_floor = 1e-8 * E * h * h * h * model.nodes();
  gl.length_unit = ul;
  gl.energy_unit = ue;
  FemGuard guard(gl);

  // On resume the outputs keep what they hold up to the checkpoint's time and grow from there.
  const double keep_until = opt.resume ? solver.lambda() / speed : std::numeric_limits<double>::infinity();
  const std::vector<std::string> comments = {io::units_banner(s), "tearlab fem solver: " + s.source_file};
  std::unique_ptr<io::CsvWriter> hist, crack;
  std::unique_ptr<io::PvdSeries> series;
  if (root) {
    hist = std::make_unique<io::CsvWriter>(
        out_dir / "history.csv",
        std::vector<io::CsvColumn>{{"time", ut},          {"tool_displacement", ul}, {"force_x", uf},
                                   {"force_y", uf},       {"force_z", uf},           {"E_elastic", ue},
                                   {"W_plastic", ue},     {"E_deleted", ue},         {"E_contact", ue},
                                   {"W_friction", ue},    {"W_regularisation", ue},  {"W_damping", ue},
                                   {"W_numerical", ue},   {"E_kinetic", ue},
                                   {"W_tool", ue},        {"W_external", ue},        {"balance_error", ue},
                                   {"deleted_elements", "-"}, {"newton_iterations", "-"}},
        comments, opt.resume, keep_until);
    std::vector<std::string> cc = comments;
    cc.push_back("one row per deleted element: reference centroid, time, tool travel, mode (1 tensile, 2 shear)");
    if (opt.resume) io::keep_csv_rows_until(out_dir / "crack_path.csv", 3, keep_until);  // time: 4th column
    crack = std::make_unique<io::CsvWriter>(
        out_dir / "crack_path.csv",
        std::vector<io::CsvColumn>{{"x", ul}, {"y", ul}, {"z", ul}, {"time", ut}, {"tool_displacement", ul},
                                   {"mode", "-"}},
        cc, opt.resume);
    series = std::make_unique<io::PvdSeries>(opt.resume ? io::PvdSeries::reopen(out_dir, "series", keep_until)
                                                        : io::PvdSeries(out_dir, "series"));
    remove_last_good_frames(series->frames_dir());
  }
  auto write_history = [&](int newton) {
    if (!root) return;
    const EnergyBook& b = solver.energy();
    const Eigen::Vector3d F = solver.obstacle_force(0);
    hist->write_row({solver.lambda() / speed, solver.lambda(), F.x(), F.y(), F.z(), b.elastic, b.plastic, b.deleted,
                     b.contact, b.friction, b.regularisation, b.damping, b.numerical, b.kinetic, b.tool_work,
                     b.external_work, b.balance_error(), static_cast<double>(res.deleted), static_cast<double>(newton)});
  };
  // the frame of the last state that passed the guards (written when a later one fails)
  io::Frame last_good;
  long last_good_step = -1;
  auto write_frame = [&]() {
    if (!root) return;
    series->add(last_good_step == res.steps ? last_good : fem_frame(s, model, solver, solver.lambda() / speed));
  };
  // guards on the committed state; a failure writes the last good frame and throws
  auto guard_check = [&]() {
    if (fault.kind != FemFault::Kind::none && res.steps >= std::max(1L, fault.step)) {
      apply_fem_fault(fault, model, solver, s.sheet.length + s.sheet.width);
      log.warn(fmt::format("fault injected after load step {}", res.steps));
      fault.kind = FemFault::Kind::none;
    }
    if (const std::optional<FemBlowUp> bad = guard.check(model, solver)) {
      std::filesystem::path frame;
      if (root && last_good_step >= 0) {
        frame = series->frames_dir() / fmt::format("last_good_{:06d}.vtu", last_good_step);
        io::write_vtu(frame, last_good);
        log.info("wrote the last good frame (load step " + std::to_string(last_good_step) + "): " + frame.string());
      }
      const std::string msg = fmt::format("fem: blow-up at load step {} (tool travel {:.6g} {}): {}{}", res.steps,
                                          solver.lambda(), ul, bad->message,
                                          frame.empty() ? std::string()
                                                        : "; last good frame (load step " +
                                                              std::to_string(last_good_step) + "): " + frame.string());
      throw FemBlowUpError(msg, frame);  // logged by the caller
    }
    if (root) last_good = fem_frame(s, model, solver, solver.lambda() / speed);
    last_good_step = res.steps;
  };
  const double ckpt_wall_s = s.output.checkpoint_minutes * 60.0;
  auto last_ckpt = std::chrono::steady_clock::now();
  auto write_ckpt = [&](const char* why) {
    loop.steps = res.steps;
    loop.newton_iterations = res.newton_iterations;
    loop.cutbacks = res.cutbacks;
    loop.deleted = res.deleted;
    loop.assembly_s = res.assembly_s;
    loop.solve_s = res.solve_s;
    const auto w0 = std::chrono::steady_clock::now();
    if (root) write_fem_checkpoint(opt.checkpoint_file, opt.scenario_hash, model, solver, loop, ranks);
    last_ckpt = std::chrono::steady_clock::now();
    ++res.checkpoints;
    log.info(fmt::format("checkpoint ({}) at load step {}, tool travel {:.6g} {}: {} ({:.2f} s)", why, res.steps,
                         solver.lambda(), ul, opt.checkpoint_file.string(),
                         std::chrono::duration<double>(last_ckpt - w0).count()));
  };

  log.info(fmt::format("fem: {} nodes, {} triangles, {} thickness points ({}), {} rank(s); tool travel {} {}",
                       model.nodes(), model.faces(), par.points, s.fem.quadrature, ranks, s.tool.travel, ul));
  const std::vector<double> gamma = detail::scenario_failure_strains(s, model);
  const double failure_factor = detail::scenario_failure_factor(s);
  log.info(fmt::format("failure strain {:.4g} = material.fracture_strain {:.4g} x {:.4g} (failure_calibration {}, "
                       "failure_strain_scale {:.4g}){}",
                       s.material.fracture_strain * failure_factor, s.material.fracture_strain, failure_factor,
                       s.fem.failure_calibration, s.fem.failure_strain_scale,
                       s.fem.failure_regularisation == "crack_band" ? ", x sqrt(h / l_e) per face (crack band)" : ""));

  guard_check();
  if (!opt.resume) {
    write_history(0);
    write_frame();
  }
  // dynamic runs may carry the release of a deletion through the next steps instead of re-solving
  const bool carry = s.fem.dynamic && s.fem.after_deletion == "continue";
  while (solver.lambda() < travel - 1e-12) {
    // step boundary: every output of the previous step is written
    if (opt.stop_flag != nullptr) {
      const int sig = static_cast<int>(PetscSession::max_all(static_cast<double>(*opt.stop_flag)));
      if (sig != 0) {
        res.interrupted = true;
        res.stop_signal = sig;
        log.end_progress();
        if (checkpointing) write_ckpt("stop requested");
        break;
      }
    }
    double& inc = loop.increment;
    const double target = std::min(travel, solver.lambda() + inc);
    const StepReport r = solver.advance(target, inc);
    res.newton_iterations += r.newton_iterations;
    res.cutbacks += r.cutbacks;
    res.assembly_s += r.assembly_s;
    res.solve_s += r.solve_s;
    if (!r.converged) {
      res.message = fmt::format("fem: load stepping gave up at tool travel {:.6g} {}: {}{}", solver.lambda(), ul,
                                r.message, flat_fold_note(model, solver.x(), ul));
      write_history(r.newton_iterations);
      write_frame();
      break;
    }
    inc = std::clamp(solver.last_increment(), s.fem.min_step, s.fem.step);  // regrows up to the nominal step
    ++res.steps;
    int step_newton = r.newton_iterations;
    // deletion passes between converged steps
    const DeletionReport dr =
        detail::deletion_passes(s, solver, model, gamma, crack.get(), solver.lambda() / speed, solver.lambda(), !carry);
    res.deleted += dr.deleted;
    // continue mode: the release runs through the next steps; take them shorter (regrown by the
    // load stepping after easy steps)
    if (dr.deleted > 0 && carry)
      inc = std::max(s.fem.min_step, kIncrementAfterDeletion * inc);
    // steps near failure: a face is deleted between steps, strained past its limit by what the
    // step added, so the crack's toughness depends on the step it runs in (docs/fem.md)
    if (s.fem.step_near_failure < s.fem.step && (dr.deleted > 0 || dr.max_ratio >= kNearFailureRatio))
      inc = std::max(s.fem.min_step, std::min(inc, s.fem.step_near_failure));
    if (dr.relaxed_only > 0)
      log.warn(fmt::format("fem: at tool travel {:.4g} {}: {} re-solve(s) after deletion ended on the spring-relaxed "
                           "state, not a static equilibrium",
                           solver.lambda(), ul, dr.relaxed_only));
    step_newton += dr.newton_iterations;
    res.newton_iterations += dr.newton_iterations;
    if (!dr.converged)
      res.message = fmt::format("fem: re-solve after deleting elements failed at tool travel {:.6g} {}: {}",
                                solver.lambda(), ul, dr.message);
    if (!res.message.empty()) {
      write_history(step_newton);
      write_frame();
      break;
    }
    guard_check();
    const double sv = solver.lambda();
    const bool last = sv >= travel - 1e-12;
    if (sv >= loop.next_history - 1e-12 || last) {
      write_history(step_newton);
      loop.next_history = (std::floor(sv / s.output.history_interval + 1e-9) + 1) * s.output.history_interval;
    }
    if (sv >= loop.next_frame - 1e-12 || last) {
      write_frame();
      loop.next_frame = (std::floor(sv / s.output.frame_interval + 1e-9) + 1) * s.output.frame_interval;
    }
    log.progress(static_cast<std::uint64_t>(std::lround(1000 * sv / travel)), 1000,
                 fmt::format("travel {:.2f} {}, {} deleted, Newton {} (step {})", sv, ul, res.deleted, step_newton,
                             res.steps));
    if (checkpointing && !last) {
      bool due = false;
      if (sv >= loop.next_checkpoint - 1e-12) {
        due = true;
        loop.next_checkpoint = (std::floor(sv / ckpt_interval + 1e-9) + 1) * ckpt_interval;
      }
      // the wall clock differs between ranks: rank 0 decides
      if (ckpt_wall_s > 0 &&
          PetscSession::max_all(
              root && std::chrono::duration<double>(std::chrono::steady_clock::now() - last_ckpt).count() >= ckpt_wall_s
                  ? 1.0
                  : 0.0) > 0)
        due = true;
      if (due) write_ckpt("periodic");
    }
  }
  log.end_progress();
  const EnergyBook& b = solver.energy();
  res.tool_travel = solver.lambda();
  res.time = solver.lambda() / speed;
  res.elastic = b.elastic;
  res.plastic = b.plastic;
  res.deleted_energy = b.deleted;
  res.contact = b.contact;
  res.friction = b.friction;
  res.regularisation = b.regularisation;
  res.damping = b.damping;
  res.numerical = b.numerical;
  res.kinetic = b.kinetic;
  res.tool_work = b.tool_work;
  res.external_work = b.external_work;
  res.balance_error = b.balance_error();
  const double input = std::abs(b.tool_work) + std::abs(b.external_work);
  res.balance_error_relative = input > 0 ? std::abs(res.balance_error) / input : 0.0;
  res.completed = res.message.empty();
  res.relaxed_only = solver.relaxed_only_resolves();
  res.frames = root ? static_cast<int>(series->size()) : 0;
  res.energy_guard_margin = guard.energy_margin();
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  log.info(fmt::format("fem: {} steps, {} Newton iterations ({} cutbacks), {} elements deleted; assembly {:.1f} s, "
                       "linear solves {:.1f} s, wall {:.1f} s",
                       res.steps, res.newton_iterations, res.cutbacks, res.deleted, res.assembly_s, res.solve_s,
                       res.wall_s));
  log.info(detail::linear_solver_summary(solver.newton()));
  log.info(fmt::format("energy: tool work {:.6g}, elastic {:.6g}, plastic {:.6g}, deleted/fracture {:.6g}, contact "
                       "{:.6g}, friction {:.6g}, regularisation {:.6g}, damping {:.6g}, numerical {:.6g}, kinetic {:.6g}; balance "
                       "error {:.3g} ({:.2f} % of the input){}",
                       b.tool_work, b.elastic, b.plastic, b.deleted, b.contact, b.friction, b.regularisation, b.damping,
                       b.numerical, b.kinetic,
                       res.balance_error, 100 * res.balance_error_relative,
                       res.balance_error_relative > 0.01 ? "  ** above 1 % **" : ""));
  if (res.interrupted) {
    log.warn(fmt::format("stopped by signal {} at load step {} (tool travel {:.6g} {}); continue with: tearlab resume "
                         "{}",
                         res.stop_signal, res.steps, res.tool_travel, ul, out_dir.string()));
    return res;
  }
  if (!res.completed) throw std::runtime_error(res.message);
  if (checkpointing && root) {
    std::error_code ec;
    if (std::filesystem::remove(opt.checkpoint_file, ec)) log.info("run complete: removed " + opt.checkpoint_file.string());
  }
  return res;
}

}  // namespace tearlab::fem
