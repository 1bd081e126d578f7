#include "lattice/solver.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <optional>
#include <vector>
#include <stdexcept>
#include <string_view>

#include "contact/scenario_tool.hpp"
#include "io/csv_writer.hpp"
#include "io/json_summary.hpp"
#include "io/vtk_writer.hpp"
#include "lattice/checkpoint.hpp"
#include "meshing/types.hpp"

namespace tearlab::lattice {

namespace fs = std::filesystem;

Model model_from_scenario(const io::Scenario& s, const meshing::Lattice& lat) {
  SheetMaterial mat;
  mat.E = s.material.E;
  mat.nu = s.material.nu;
  mat.rho = s.material.density;
  mat.h = s.sheet.thickness;
  mat.yield_strain = s.material.yield_strain;
  mat.fracture_strain = s.material.fracture_strain;
  mat.plastic_transverse_shear = s.lattice.plastic_transverse_shear;
  std::uint8_t mask = 0;
  for (const auto& e : s.sheet.clamped) mask |= meshing::edge_bit_from_name(e);
  Model m = build_model(lat, mat, mask);
  apply_imperfection(m, s.sheet.imperfection * s.sheet.thickness, s.sheet.seed);
  std::vector<Cut> cuts;
  for (const auto& c : s.sheet.cuts) cuts.push_back({c[0], c[1], c[2], c[3]});
  cut_bonds(m, cuts);
  return m;
}

DynamicsParams dynamics_from_scenario(const io::Scenario& s, const Model& m) {
  DynamicsParams p;
  const double Eh = s.material.E * s.sheet.thickness;
  const double h = s.sheet.thickness;
  const double c = std::sqrt(s.material.E / s.material.density);
  p.k_rep = s.lattice.repulsion_stiffness * Eh;
  p.skin = s.lattice.skin * h;
  p.contact_radius = s.lattice.contact_radius * h;
  p.damping = s.lattice.damping * c / h;
  p.bond_damping = s.lattice.bond_damping * c / h;
  p.scalar_kernel = s.lattice.bond_kernel == "scalar";

  p.tool = contact::scenario_tool(s);
  const double m_mean = s.material.density * h * h * h;
  // Contact law: normal spring k_n = tool.stiffness E h, tangential spring k_t = k_n / 2, and a
  // normal dashpot at 20 % of critical damping of a site of mean mass.
  p.tool_contact.kn = s.tool.stiffness * Eh;
  p.tool_contact.kt = 0.5 * p.tool_contact.kn;
  p.tool_contact.mu = s.tool.friction;
  p.tool_contact.gamma_n = 0.4 * std::sqrt(p.tool_contact.kn * m_mean);
  if (s.substrate.enabled) {
    p.substrate = contact::make_substrate(s.substrate.height);
    p.substrate_contact.kn = s.substrate.stiffness * Eh;
    p.substrate_contact.kt = 0.5 * p.substrate_contact.kn;
    p.substrate_contact.mu = s.substrate.friction;
    p.substrate_contact.gamma_n = 0.4 * std::sqrt(p.substrate_contact.kn * m_mean);
  }
  const double extra = 6 * p.k_rep + p.tool_contact.kn + p.substrate_contact.kn;
  p.dt = s.lattice.dt_factor * critical_time_step(m, extra);
  return p;
}

BlowUpError::BlowUpError(const std::string& what, BlowUp blow_up, fs::path last_good_frame,
                         std::int64_t last_good_step, double last_good_time)
    : std::runtime_error(what),
      blow_up_(std::move(blow_up)),
      last_good_frame_(std::move(last_good_frame)),
      last_good_step_(last_good_step),
      last_good_time_(last_good_time) {}

FaultInjection parse_fault_injection(const std::string& text) {
  auto bad = [&text]() {
    return std::invalid_argument("TEARLAB_TEST_FAULT: '" + text +
                                 "' is not one of dt_scale=X (X > 0), energy@STEP, nan@STEP (STEP >= 0)");
  };
  auto number = [&](const std::string& t, bool integer) {
    if (t.empty()) throw bad();
    char* end = nullptr;
    const double v = integer ? static_cast<double>(std::strtoll(t.c_str(), &end, 10)) : std::strtod(t.c_str(), &end);
    if (end == t.c_str() || *end != '\0' || !std::isfinite(v)) throw bad();
    return v;
  };
  FaultInjection f;
  if (text.rfind("dt_scale=", 0) == 0) {
    f.kind = FaultInjection::Kind::dt_scale;
    f.dt_scale = number(text.substr(9), false);
    if (!(f.dt_scale > 0)) throw bad();
  } else if (text.rfind("energy@", 0) == 0 || text.rfind("nan@", 0) == 0) {
    const bool energy = text[0] == 'e';
    f.kind = energy ? FaultInjection::Kind::energy : FaultInjection::Kind::nan_velocity;
    const double step = number(text.substr(energy ? 7 : 4), true);
    if (step < 0) throw bad();
    f.step = static_cast<std::int64_t>(step);
  } else {
    throw bad();
  }
  return f;
}

namespace {

/// The most steps one Dynamics::advance call of the run loop takes: the loop looks at a stop
/// request and the wall-clock checkpoint every this many steps (well under a second on the paper's
/// sheet), and the fused passes save (k - 1) / k of the closing kicks' passes.
constexpr int kStepsPerCall = 16;

std::string u_len(const io::Scenario& s) { return s.si_units ? "m" : "h"; }
std::string u_time(const io::Scenario& s) { return s.si_units ? "s" : "h/c"; }
std::string u_force(const io::Scenario& s) { return s.si_units ? "N" : "E h^2"; }
std::string u_energy(const io::Scenario& s) { return s.si_units ? "J" : "E h^3"; }

// The frame of the current state, made on demand while it is written (io::lines_on_demand): the
// points, the bonds' line cells and the per-bond and per-site fields are computed from the model
// block by block, so that writing a frame costs 8 bytes per site (one per-site sum at a time)
// instead of a copy of every array (~240 bytes per site). `m` must not change until the frame
// is written.
io::Frame make_frame(const io::Scenario& s, const Model& m, double time) {
  const std::size_t nb = m.bonds.size(), ns = static_cast<std::size_t>(m.n);
  io::Frame f = io::lines_on_demand(
      ns, [&m](std::size_t first, std::size_t n, double* out) { std::copy_n(m.X.data() + 3 * first, 3 * n, out); },
      nb,
      [&m](std::size_t first, std::size_t n, std::int64_t* out) {
        for (std::size_t k = 0; k < n; ++k) {
          out[2 * k] = m.bonds[first + k].i;
          out[2 * k + 1] = m.bonds[first + k].j;
        }
      });
  f.time = time;
  auto want = [&](const char* name) {
    return std::find(s.output.fields.begin(), s.output.fields.end(), name) != s.output.fields.end();
  };
  if (want("displacement"))
    f.add_point_fill("displacement", 3, [&m](std::size_t first, std::size_t n, double* out) {
      const double *x = m.X.data() + 3 * first, *x0 = m.X_ref.data() + 3 * first;
      for (std::size_t k = 0; k < 3 * n; ++k) out[k] = x[k] - x0[k];
    });
  if (want("velocity"))
    f.add_point_fill("velocity", 3, [&m](std::size_t first, std::size_t n, double* out) {
      std::copy_n(m.V.data() + 3 * first, 3 * n, out);
    });
  if (want("reference_position"))
    f.add_point_fill("reference_position", 3, [&m](std::size_t first, std::size_t n, double* out) {
      std::copy_n(m.X_ref.data() + 3 * first, 3 * n, out);
    });

  // Per-site densities: sums over the bonds, each made when the writer asks for its first block
  // and freed after its last (the writer asks in order, once each), so one array of N doubles
  // at a time. share(r, b_i, b_j) adds the bond's two halves; density(k, sum) is what is written.
  // The bond energies are therefore evaluated once per energy density written, not once per frame.
  auto site_sum = [&m, ns, nb](auto share, auto density) -> io::TupleFill {
    auto sum = std::make_shared<std::vector<double>>();
    return [&m, ns, nb, sum, share, density](std::size_t first, std::size_t n, double* out) {
      if (first == 0) {
        sum->assign(ns, 0.0);
        for (std::size_t bi = 0; bi < nb; ++bi) {
          const BondRecord& r = m.bonds[bi];
          share(r, (*sum)[static_cast<std::size_t>(r.i)], (*sum)[static_cast<std::size_t>(r.j)]);
        }
      }
      for (std::size_t k = 0; k < n; ++k) out[k] = density(first + k, (*sum)[first + k]);
      if (first + n == ns) std::vector<double>().swap(*sum);
    };
  };
  auto energy_share = [&m](bool stretching) {
    return [&m, stretching](const BondRecord& r, double& si, double& sj) {
      if (r.broken()) return;
      const Bond b = m.bond(r);
      const Mat3 Ri = rotation_of(m, b.i), Rj = rotation_of(m, b.j);
      const BondEnergy e = bond_energy(b, m.X.col(b.i), Ri, m.X.col(b.j), Rj);
      const double half = 0.5 * (stretching ? e.axial + e.shear : e.bending + e.torsion);
      si += half;
      sj += half;
    };
  };
  const Eigen::VectorXd& area = m.area;
  auto per_area = [&area](std::size_t k, double x) { return x / area[static_cast<Eigen::Index>(k)]; };
  if (want("stretching_energy"))
    f.add_point_fill("stretching_energy_density", 1, site_sum(energy_share(true), per_area));
  if (want("bending_energy"))
    f.add_point_fill("bending_energy_density", 1, site_sum(energy_share(false), per_area));
  if (want("plastic_strain")) {
    // equivalent plastic strain: plastic work per volume over sigma_y
    const double sy = m.material.yield_strain * m.material.E, h = m.material.h;
    auto plastic_share = [](const BondRecord& r, double& si, double& sj) {
      si += 0.5 * r.plastic_work;
      sj += 0.5 * r.plastic_work;
    };
    f.add_point_fill("plastic_strain", 1, site_sum(plastic_share, [&area, sy, h](std::size_t k, double x) {
      return std::isfinite(sy) ? x / area[static_cast<Eigen::Index>(k)] / (sy * h) : 0.0;
    }));
  }
  if (want("bond_strain"))
    f.add_cell_fill("bond_strain", 1, [&m](std::size_t first, std::size_t n, double* out) {
      for (std::size_t k = 0; k < n; ++k) {
        const Bond b = m.bond(m.bonds[first + k]);
        const Mat3 Ri = rotation_of(m, b.i), Rj = rotation_of(m, b.j);
        out[k] = bond_strain(b, m.X.col(b.i), Ri, m.X.col(b.j), Rj).eps_total;
      }
    });
  if (want("broken")) {
    f.add_cell_fill(
        "broken", 1,
        [&m](std::size_t first, std::size_t n, double* out) {
          for (std::size_t k = 0; k < n; ++k) {
            const BondRecord& r = m.bonds[first + k];
            out[k] = r.broken() ? r.mode : 0;
          }
        },
        true);
    f.add_cell_fill("break_time", 1, [&m](std::size_t first, std::size_t n, double* out) {
      for (std::size_t k = 0; k < n; ++k) out[k] = m.bonds[first + k].break_time;
    });
  }
  f.add_point_fill(
      "clamped", 1,
      [&m](std::size_t first, std::size_t n, double* out) {
        for (std::size_t k = 0; k < n; ++k) out[k] = m.fixed[first + k];
      },
      true);
  f.add_string("units", io::units_banner(s));
  f.add_string("solver", "lattice");
  return f;
}

// Removes OUT/frames/last_good_*.vtu left by an earlier run of the directory.
void remove_last_good_frames(const fs::path& frames_dir) {
  std::error_code ec;
  if (!fs::is_directory(frames_dir, ec)) return;
  std::vector<fs::path> old;
  for (const auto& e : fs::directory_iterator(frames_dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("last_good_", 0) == 0 && e.path().extension() == ".vtu") old.push_back(e.path());
  }
  for (const fs::path& f : old) fs::remove(f, ec);
}

// The state of the last check that passed, enough to write its frame (make_frame) once a later
// check fails: the sites' X, V, Q (80 bytes per site; W is not in a frame) and the bonds through
// the dynamics' bond journal (Dynamics::mark_bonds: only the bonds that broke or flowed since the
// check are copied, as they were).
struct LastGoodState {
  std::int64_t step = -1;
  double time = 0;
  Eigen::Matrix3Xd X, V;
  Eigen::Matrix4Xd Q;

  void capture(Dynamics& dyn, std::int64_t at_step, double at_time) {
    const Model& m = dyn.model();
    step = at_step;
    time = at_time;
    X = m.X;
    V = m.V;
    Q = m.Q;
    dyn.mark_bonds();
  }
  // Puts the captured state back into the model of `dyn` (the run is over when this is called).
  void restore_into(Dynamics& dyn) const {
    Model& m = dyn.model();
    m.X = X;
    m.V = V;
    m.Q = Q;
    dyn.undo_bonds();
  }
};

// Applies an energy or NaN fault (FaultInjection) to the model of `dyn`.
void apply_fault(const FaultInjection& f, Dynamics& dyn) {
  Model& m = dyn.model();
  if (f.kind == FaultInjection::Kind::nan_velocity) {
    for (int k = m.n / 2; k < m.n; ++k)
      if (!m.fixed[static_cast<std::size_t>(k)]) {
        m.V(0, k) = std::numeric_limits<double>::quiet_NaN();
        return;
      }
    return;
  }
  if (f.kind != FaultInjection::Kind::energy) return;
  const EnergyBudget b = dyn.budget();
  const double h = m.material.h;
  const double target = 10 * (std::abs(b.stored()) + std::abs(b.external_work()) + std::abs(b.initial)) +
                        1e-3 * m.material.E * h * h * h * m.n;
  double mass = 0, pz = 0;
  for (int k = 0; k < m.n; ++k)
    if (!m.fixed[static_cast<std::size_t>(k)]) {
      mass += m.mass[k];
      pz += m.mass[k] * m.V(2, k);
    }
  if (!(mass > 0)) return;
  // 1/2 M u^2 = target and u along the momentum: the kinetic energy rises by at least `target`
  const double u = std::copysign(std::sqrt(2 * target / mass), pz);
  for (int k = 0; k < m.n; ++k)
    if (!m.fixed[static_cast<std::size_t>(k)]) m.V(2, k) += u;
}

}  // namespace

LatticeRunResult run_lattice(const io::Scenario& s, meshing::Lattice lat, const fs::path& out_dir,
                             io::RunLog& log, const LatticeRunOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  FaultInjection fault = opt.fault;
  if (fault.kind == FaultInjection::Kind::none)
    if (const char* env = std::getenv("TEARLAB_TEST_FAULT"); env != nullptr && *env != '\0')
      fault = parse_fault_injection(env);
  Model m = model_from_scenario(s, lat);
  lat = meshing::Lattice{};  // everything the run needs is in the model now
  io::release_free_memory();
  DynamicsParams params = dynamics_from_scenario(s, m);
  if (fault.kind == FaultInjection::Kind::dt_scale) params.dt *= fault.dt_scale;
  Dynamics dyn(m, std::move(params));
  const DynamicsParams& p = dyn.params();
  const double c = std::sqrt(s.material.E / s.material.density);
  const double h = s.sheet.thickness;
  const std::int64_t total_steps =
      static_cast<std::int64_t>(std::ceil(s.tool.travel / s.tool.speed / p.dt));
  const double ckpt_interval = s.output.checkpoint_interval;
  const bool checkpointing = !opt.checkpoint_file.empty();
  RunLoopState loop;
  loop.next_history = s.output.history_interval;
  loop.next_frame = s.output.frame_interval;
  loop.next_checkpoint = ckpt_interval > 0 ? ckpt_interval : std::numeric_limits<double>::infinity();

  LatticeRunResult r;
  if (opt.resume) {
    const CheckpointInfo info = load_checkpoint(opt.checkpoint_file, opt.scenario_hash, dyn, loop);
    r.resumed_from_step = info.steps;
    log.info(fmt::format("resumed from {} at step {} of {} (t = {:.6g} {}, tool travel {:.6g} {}, {} bonds broken)",
                         opt.checkpoint_file.string(), info.steps, total_steps, info.time * c / h, u_time(s),
                         p.tool->travelled(info.time), u_len(s), dyn.broken_count()));
    if (info.threads != omp_get_max_threads())
      log.warn(fmt::format("the checkpoint was written with {} OpenMP threads, this run has {}: the continuation is "
                           "deterministic but not bitwise identical to an uninterrupted run",
                           info.threads, omp_get_max_threads()));
  }

  log.info(fmt::format("lattice: {} sites, {} bonds, {} clamped; nu = {:.3f} (k_s/k_n = k_t/k_b = {:.4f}); resident "
                       "memory {:.0f} MB (peak {:.0f} MB)",
                       m.n, m.bonds.size(), std::count(m.fixed.begin(), m.fixed.end(), 1), s.material.nu, m.r_ratio,
                       io::current_resident_bytes() / 1e6, io::peak_resident_bytes() / 1e6));
  log.info(fmt::format("time step dt = {:.4g} {} ({} x the stability limit), damping {:.3g} c/h (bonds {:.3g} c/h), {} steps for a "
                       "tool travel of {} at {} c",
                       p.dt * c / h, u_time(s), s.lattice.dt_factor, s.lattice.damping, s.lattice.bond_damping, total_steps, s.tool.travel,
                       s.tool.speed / c));
  log.info(fmt::format("OpenMP threads: {}", omp_get_max_threads()));
  if (fault.kind != FaultInjection::Kind::none)
    log.warn(fmt::format("fault injection active (TEARLAB_TEST_FAULT / LatticeRunOptions::fault: {}): this run "
                         "tests the blow-up guards",
                         fault.kind == FaultInjection::Kind::dt_scale ? fmt::format("dt_scale={}", fault.dt_scale)
                         : fault.kind == FaultInjection::Kind::energy ? fmt::format("energy@{}", fault.step)
                                                                      : fmt::format("nan@{}", fault.step)));

  // On resume the outputs keep what they hold up to the checkpoint time and grow from there.
  const double keep_until = opt.resume ? dyn.time() : std::numeric_limits<double>::infinity();
  const std::string ul = u_len(s), ut = u_time(s), uf = u_force(s), ue = u_energy(s);
  const std::vector<std::string> comments = {io::units_banner(s), "tearlab lattice solver: " + s.source_file};
  io::CsvWriter hist(out_dir / "history.csv",
                     {{"time", ut},           {"tool_displacement", ul}, {"force_x", uf},
                      {"force_y", uf},        {"force_z", uf},           {"E_axial", ue},
                      {"E_shear", ue},        {"E_bending", ue},         {"E_torsion", ue},
                      {"E_repulsion", ue},    {"E_contact", ue},         {"E_kinetic", ue},
                      {"W_plastic", ue},      {"E_fracture", ue},        {"W_damping", ue},
                      {"W_friction", ue},     {"W_tool", ue},            {"balance_error", ue},
                      {"broken_bonds", "-"}},
                     comments, opt.resume, keep_until);
  std::vector<std::string> crack_comments = comments;
  crack_comments.push_back("one row per broken bond: reference midpoint, time, tool travel, mode (1 tensile, 2 shear)");
  if (opt.resume) io::keep_csv_rows_until(out_dir / "crack_path.csv", 3, keep_until);  // time: 4th column
  io::CsvWriter crack(out_dir / "crack_path.csv",
                      {{"x", ul}, {"y", ul}, {"z", ul}, {"time", ut}, {"tool_displacement", ul}, {"mode", "-"}},
                      crack_comments, opt.resume);
  io::PvdSeries series = opt.resume ? io::PvdSeries::reopen(out_dir, "series", keep_until)
                                    : io::PvdSeries(out_dir, "series");
  remove_last_good_frames(series.frames_dir());

  auto write_history = [&](const EnergyBudget& b) {
    const Eigen::Vector3d F = dyn.tool_reaction().force;
    hist.write_row({dyn.time(), p.tool->travelled(dyn.time()), F.x(), F.y(), F.z(), b.elastic.axial, b.elastic.shear,
                    b.elastic.bending, b.elastic.torsion, b.repulsion, b.contact_stored, b.kinetic, b.plastic,
                    b.fracture, b.damping, b.friction + b.contact_damping, b.tool_work, b.balance_error(),
                    static_cast<double>(dyn.broken_count())});
  };
  auto write_breaks = [&]() {
    for (const BreakEvent& e : dyn.take_breaks()) {
      const BondRecord& b = m.bonds[static_cast<std::size_t>(e.bond)];
      const Vec3 mid = 0.5 * (m.X_ref.col(b.i) + m.X_ref.col(b.j));
      crack.write_row({mid.x(), mid.y(), mid.z(), e.time, p.tool->travelled(e.time), static_cast<double>(e.mode)});
    }
  };
  // Blow-up guards (lattice/guards.hpp) and the frame of the last state that passed.
  GuardLimits limits = default_guard_limits(m, s.sheet.length, s.sheet.width);
  limits.length_unit = ul;
  limits.energy_unit = ue;
  limits.time_unit = ut;
  BlowUpGuard guard(limits);
  LastGoodState last_good;
  std::int64_t checked_step = -1;
  bool fault_pending = fault.kind == FaultInjection::Kind::energy || fault.kind == FaultInjection::Kind::nan_velocity;
  auto fail = [&](const BlowUp& bad) {
    log.end_progress();
    fs::path frame;
    std::string where = "; no earlier state passed the checks, no last good frame";
    if (last_good.step >= 0) {
      const fs::path f = series.frames_dir() / fmt::format("last_good_{:06d}.vtu", guard.last_good_step());
      try {
        last_good.restore_into(dyn);
        io::write_vtu(f, make_frame(s, m, last_good.time));
        frame = f;
        where = fmt::format("; last good state (step {}, t = {:.6g} {}) written to {}", guard.last_good_step(),
                            guard.last_good_time(), ut, f.string());
        log.warn(fmt::format("blow-up: the last state that passed the checks (step {}, t = {:.6g} {}) is in {}",
                             guard.last_good_step(), guard.last_good_time(), ut, f.string()));
      } catch (const std::exception& e) {
        where = fmt::format("; the last good frame could not be written: {}", e.what());
      }
    }
    throw BlowUpError(bad.message + where, bad, frame, guard.last_good_step(), guard.last_good_time());
  };
  // Checks the current state once per step; returns its budget. A state that passes becomes the
  // last good frame.
  EnergyBudget checked_budget;
  double guard_s = 0;  // wall time of the checks (budget, guards, snapshot)
  auto guard_check = [&]() -> const EnergyBudget& {
    if (checked_step == dyn.steps()) return checked_budget;
    if (fault_pending && dyn.steps() >= fault.step) {
      fault_pending = false;
      apply_fault(fault, dyn);
      log.warn(fmt::format("fault injected at step {}", dyn.steps()));
    }
    const auto c0 = std::chrono::steady_clock::now();
    checked_budget = dyn.budget();
    if (const std::optional<BlowUp> bad = guard.check(dyn, checked_budget)) fail(*bad);
    checked_step = dyn.steps();
    last_good.capture(dyn, dyn.steps(), dyn.time());
    guard_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
    return checked_budget;
  };
  const double ckpt_wall_s = s.output.checkpoint_minutes * 60.0;
  auto last_ckpt = std::chrono::steady_clock::now();
  auto write_ckpt = [&](const char* why) {
    guard_check();  // never checkpoint a state that fails
    const auto w0 = std::chrono::steady_clock::now();
    write_checkpoint(opt.checkpoint_file, opt.scenario_hash, dyn, loop);
    last_ckpt = std::chrono::steady_clock::now();
    ++r.checkpoints;
    log.info(fmt::format("checkpoint ({}) at step {}, t = {:.6g} {}, tool travel {:.6g} {}: {} ({:.2f} s)", why,
                         dyn.steps(), dyn.time() * c / h, u_time(s), p.tool->travelled(dyn.time()), u_len(s),
                         opt.checkpoint_file.string(), std::chrono::duration<double>(last_ckpt - w0).count()));
  };

  {
    const EnergyBudget& b0 = guard_check();  // the first state: the energy reference, the first good frame
    if (!opt.resume) {
      series.add(make_frame(s, m, dyn.time()));
      write_history(b0);
    }
  }
  const auto loop0 = std::chrono::steady_clock::now();
  const std::int64_t updates0 = loop.intact_bond_updates;
  while (dyn.steps() < total_steps) {
    // Step boundary: every output of the previous step is written.
    if (opt.stop_flag != nullptr && *opt.stop_flag != 0) {
      r.interrupted = true;
      r.stop_signal = static_cast<int>(*opt.stop_flag);
      log.end_progress();
      if (checkpointing) write_ckpt("stop requested");
      break;
    }
    // The steps up to the next one that has something to do (a history row, a frame, a
    // checkpoint by travel, the last step), at most kStepsPerCall, run in one call: the same
    // states as step by step (Dynamics::advance), with fewer passes over the sites. Break events
    // carry their own time and are written after the call; the stop request and the wall-clock
    // checkpoint are looked at between calls.
    int count = 1;
    {
      double t = dyn.time();
      std::int64_t k = dyn.steps();
      for (count = 1; count <= kStepsPerCall; ++count) {
        t += p.dt;  // as Dynamics adds it
        ++k;
        const double tr = p.tool->travelled(t);
        if (k >= total_steps || tr >= loop.next_history - 1e-12 || tr >= loop.next_frame - 1e-12 ||
            (checkpointing && tr >= loop.next_checkpoint - 1e-12))
          break;
      }
      count = std::min(count, kStepsPerCall);
    }
    const std::int64_t evaluations0 = dyn.intact_bond_evaluations();
    try {
      dyn.advance(count);
    } catch (const std::exception& e) {
      // A step that fails on a wild state (the neighbour search refuses non-finite or
      // astronomically spread positions) is a blow-up when the guards see one: report it as such.
      if (std::optional<BlowUp> bad = guard.check(dyn, dyn.budget())) {
        bad->message += fmt::format(" (the time step itself failed: {})", e.what());
        fail(*bad);
      }
      throw;
    }
    loop.intact_bond_updates += dyn.intact_bond_evaluations() - evaluations0;
    write_breaks();
    const double trav = p.tool->travelled(dyn.time());
    const bool last = dyn.steps() >= total_steps;
    const bool history_due = trav >= loop.next_history - 1e-12 || last;
    const bool frame_due = trav >= loop.next_frame - 1e-12 || last;
    if (history_due || frame_due) {
      const EnergyBudget& b = guard_check();
      if (history_due) write_history(b);
    }
    if (history_due) {
      loop.next_history = (std::floor(trav / s.output.history_interval + 1e-9) + 1) * s.output.history_interval;
      const Eigen::Vector3d F = dyn.tool_reaction().force;
      log.progress(static_cast<std::uint64_t>(dyn.steps()), static_cast<std::uint64_t>(total_steps),
                   fmt::format("travel {:.1f} F = ({:.3g}, {:.3g}, {:.3g}) broken {}", trav, F.x(), F.y(), F.z(),
                               dyn.broken_count()));
    }
    if (frame_due) {
      series.add(make_frame(s, m, dyn.time()));  // a state that has just passed the checks
      loop.next_frame = (std::floor(trav / s.output.frame_interval + 1e-9) + 1) * s.output.frame_interval;
    }
    if (checkpointing && !last) {
      bool due = false;
      if (trav >= loop.next_checkpoint - 1e-12) {
        due = true;
        loop.next_checkpoint = (std::floor(trav / ckpt_interval + 1e-9) + 1) * ckpt_interval;
      }
      if (ckpt_wall_s > 0 &&
          std::chrono::duration<double>(std::chrono::steady_clock::now() - last_ckpt).count() >= ckpt_wall_s)
        due = true;
      if (due) write_ckpt("periodic");
    }
  }
  log.end_progress();
  const double loop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - loop0).count();

  r.steps = dyn.steps();
  r.dt = p.dt;
  r.time = dyn.time();
  r.tool_travel = p.tool->travelled(dyn.time());
  r.sites = m.n;
  r.bonds = static_cast<std::int64_t>(m.bonds.size());
  r.broken = dyn.broken_count();
  r.frames = static_cast<std::int64_t>(series.size());
  r.neighbour_rebuilds = dyn.neighbour_rebuilds();
  r.bond_updates_per_s = loop_s > 0 ? static_cast<double>(loop.intact_bond_updates - updates0) / loop_s : 0;
  r.budget = dyn.budget();
  r.balance_error_relative =
      r.budget.tool_work != 0 ? std::abs(r.budget.balance_error()) / std::abs(r.budget.tool_work) : 0;
  r.energy_guard = guard.energy_stats();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (r.interrupted) {
    log.warn(fmt::format("stopped by signal {} at step {} of {} (t = {:.6g} {}); continue with: tearlab resume {}",
                         r.stop_signal, r.steps, total_steps, r.time * c / h, u_time(s), out_dir.string()));
    return r;
  }
  if (checkpointing) {
    std::error_code ec;
    if (fs::remove(opt.checkpoint_file, ec)) log.info("run complete: removed " + opt.checkpoint_file.string());
  }
  const EnergyBudget& b = r.budget;
  r.peak_resident_bytes = io::peak_resident_bytes();
  log.info(fmt::format("done: {} steps in {:.1f} s ({:.3g} bond updates/s), {} bonds broken, {} neighbour rebuilds; "
                       "peak resident memory {:.0f} MB ({:.0f} B per site)",
                       r.steps, r.wall_s, r.bond_updates_per_s, r.broken, r.neighbour_rebuilds,
                       r.peak_resident_bytes / 1e6, static_cast<double>(r.peak_resident_bytes) / m.n));
  log.info(fmt::format(
      "energy balance [{}]: tool work {:.6g} = elastic {:.6g} + repulsion {:.6g} + contact {:.6g} + kinetic {:.6g} + "
      "plastic {:.6g} + fracture {:.6g} + damping {:.6g} + friction {:.6g}; error {:.3g} ({:.2f} % of the tool work)",
      ue, b.tool_work, b.elastic.total(), b.repulsion, b.contact_stored, b.kinetic, b.plastic, b.fracture, b.damping,
      b.friction + b.contact_damping, b.balance_error(), 100 * r.balance_error_relative));
  log.info(fmt::format("blow-up guards: {} energy checks, largest rise of the mechanical energy above the work put "
                       "in {:.3g} of the tolerance (step {}); checks and last-good snapshots {:.2f} s",
                       r.energy_guard.checks, r.energy_guard.max_ratio, r.energy_guard.max_ratio_step, guard_s));
  if (r.balance_error_relative > 0.01)
    log.warn(fmt::format("energy balance error {:.2f} % exceeds 1 % of the tool work", 100 * r.balance_error_relative));
  return r;
}

}  // namespace tearlab::lattice
