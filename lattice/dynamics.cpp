#include "lattice/dynamics.hpp"

#include "lattice/bond_dashpot.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <tuple>
#include <vector>
#include <stdexcept>
#include <string>

namespace tearlab::lattice {

// c = cos x and s = (dt/2) sin(x)/x for the half angle x = |w| dt / 2 of a site's rotation in one
// step. Below x = 0.1 (every step of a quasi-static run: x ~ 1e-4) by their Taylor series to x^8,
// whose first omitted terms, x^10/10! = 2.8e-17 and x^10/11! = 2.5e-18 at x = 0.1, are below half
// an ulp of 1: the same values as std::cos and std::sin to rounding, without two libm calls per
// site and step (3 % of the paper sheet's step on one thread).
void half_angle_rotation(double x, double dt, double& c, double& s) {
  if (x <= 0.1) {
    const double u = x * x;
    c = 1 + u * (-1.0 / 2 + u * (1.0 / 24 + u * (-1.0 / 720 + u * (1.0 / 40320))));
    s = 0.5 * dt * (1 + u * (-1.0 / 6 + u * (1.0 / 120 + u * (-1.0 / 5040 + u * (1.0 / 362880)))));
  } else {
    c = std::cos(x);
    s = 0.5 * dt * (std::sin(x) / x);
  }
}

namespace {
std::vector<contact::IndexPair> intact_bond_pairs(const Model& m) {
  std::vector<contact::IndexPair> p;
  p.reserve(m.bonds.size());
  for (const BondRecord& b : m.bonds)
    if (!b.broken()) p.push_back({std::min(b.i, b.j), std::max(b.i, b.j)});
  return p;
}

// Stored energy of the contact springs of all sites against one tool at time t.
double contact_energy(const contact::Tool& tool, double t, const Eigen::Matrix3Xd& X, double radius,
                      const contact::DemContactParams& p, const Eigen::Matrix3Xd& hist) {
  double e = 0;
  for (Eigen::Index k = 0; k < X.cols(); ++k) {
    const contact::SdfEval s = tool.eval(X.col(k), t);
    const double ov = radius - s.phi;
    if (ov <= 0) continue;
    e += 0.5 * p.kn * ov * ov;
    if (hist.cols() == X.cols()) e += 0.5 * p.kt * hist.col(k).squaredNorm();
  }
  return e;
}
}  // namespace

Dynamics::Dynamics(Model& m, DynamicsParams p)
    : m_(m),
      p_(std::move(p)),
      F_(Eigen::Matrix3Xd::Zero(3, m.n)),
      T_(Eigen::Matrix3Xd::Zero(3, m.n)),
      // contact histories only for the bodies there are (24 bytes per site each)
      hist_tool_(Eigen::Matrix3Xd::Zero(3, p_.tool ? m.n : 0)),
      hist_sub_(Eigen::Matrix3Xd::Zero(3, p_.substrate ? m.n : 0)),
      excl_(contact::ExclusionList::from_pairs(m.n, intact_bond_pairs(m))),
      verlet_(m.material.h, p_.skin) {
  if (!(p_.dt > 0)) throw std::invalid_argument("time step must be positive");
  if (!(p_.bond_damping >= 0)) throw std::invalid_argument("bond damping must be >= 0");
  if (p_.bond_damping > 0) {
    std::vector<int> z(static_cast<std::size_t>(m.n), 0);
    for (const BondRecord& b : m.bonds) {
      ++z[static_cast<std::size_t>(b.i)];
      ++z[static_cast<std::size_t>(b.j)];
    }
    const int z_max = z.empty() ? 0 : *std::max_element(z.begin(), z.end());
    if (!(p_.bond_damping * p_.dt * z_max < 1))
      throw std::invalid_argument("bond damping " + std::to_string(p_.bond_damping) + " is unstable with dt = " +
                                  std::to_string(p_.dt) + " and sites of " + std::to_string(z_max) +
                                  " bonds: it needs bond_damping dt z_max < 1");
    dV_ = Eigen::Matrix3Xd::Zero(3, m.n);
    dW_ = Eigen::Matrix3Xd::Zero(3, m.n);
  }
  ws_.scalar_kernel = p_.scalar_kernel;
  if (!bonds_in_owner_order(m_.bonds))
    throw std::invalid_argument("the bonds must be sorted by their first site, with i < j (as build_model makes them)");
  evaluate_forces();
  initial_ = budget().stored();
}

void Dynamics::mark_bonds() {
  if (++ws_.journal_mark == 0) {  // wrapped after 2^32 marks: no bond may carry the new mark
    for (BondRecord& b : m_.bonds) b.journal_mark = 0;
    ws_.journal_mark = 1;
  }
  ws_.journal_on = true;
  for (auto& j : ws_.journal) j.clear();
}

void Dynamics::undo_bonds() {
  for (auto& j : ws_.journal) {
    for (const ForceWorkspace::JournalEntry& e : j) {
      m_.bonds[static_cast<std::size_t>(e.bond)] = e.before;  // a BondFrame appended since stays unused
      if (e.before.frame >= 0) m_.bond_frames[static_cast<std::size_t>(e.before.frame)] = e.frame_before;
    }
    j.clear();
  }
  ws_.journal_on = false;  // the mark number keeps growing: no record carries the next one
}

std::size_t Dynamics::journaled_bonds() const {
  std::size_t n = 0;
  for (const auto& j : ws_.journal) n += j.size();
  return n;
}

void Dynamics::evaluate_forces(double max_displacement2, bool forces_zeroed) {
  // the drift pass measured the sites' largest displacement since the list was built (< 0: not
  // measured, the list measures it)
  if (max_displacement2 >= 0)
    verlet_.update_measured(max_displacement2, m_.X, &excl_);
  else
    verlet_.update(m_.X, &excl_);
  last_ = compute_forces(m_, t_, verlet_.pairs(), p_.k_rep, ws_, F_, T_, forces_zeroed);
  plastic_ += last_.plastic_work;
  fracture_ += last_.fracture_energy;
  std::vector<contact::IndexPair> freed;  // the two sites of a broken bond now repel
  for (int b : last_.broken) {
    const BondRecord& bd = m_.bonds[static_cast<std::size_t>(b)];
    excl_.remove(bd.i, bd.j);
    const double r = (m_.X.col(bd.i) - m_.X.col(bd.j)).norm();
    if (r < std::min(m_.material.h, (m_.X_ref.col(bd.i) - m_.X_ref.col(bd.j)).norm()))
      m_.reduced_range[Model::pair_key(bd.i, bd.j)] = r;
    freed.push_back({bd.i, bd.j});
    breaks_.push_back({b, t_, bd.mode});
    ++broken_total_;
  }
  verlet_.include_pairs(std::move(freed));
  if (p_.tool)
    contact::apply_tool_contact(*p_.tool, t_, p_.dt, m_.X, m_.V, p_.contact_radius, p_.tool_contact, hist_tool_, F_,
                                tool_r_);
  if (p_.substrate)
    contact::apply_tool_contact(*p_.substrate, t_, p_.dt, m_.X, m_.V, p_.contact_radius, p_.substrate_contact,
                                hist_sub_, F_, sub_r_);
}

namespace {

/// Thread t's share [k0, k1) of n sites in a team of `team` (the same split in every pass whose
/// per-thread sums must not depend on the schedule).
void site_chunk(int n, int t, int team, int& k0, int& k1) {
  k0 = static_cast<int>(static_cast<std::int64_t>(n) * t / team);
  k1 = static_cast<int>(static_cast<std::int64_t>(n) * (t + 1) / team);
}

/// The closing half-kick of free site k and its damping; returns the kinetic energy the damping
/// removed. One formula for the fused pass and the last step's own closing pass.
inline double close_site(Model& m, const Eigen::Matrix3Xd& F, const Eigen::Matrix3Xd& T, int k, double dt,
                         double decay) {
  m.V.col(k) += (0.5 * dt / m.mass[k]) * F.col(k);
  m.W.col(k) += (0.5 * dt / m.inertia[k]) * T.col(k);
  const double ke = 0.5 * (m.mass[k] * m.V.col(k).squaredNorm() + m.inertia[k] * m.W.col(k).squaredNorm());
  m.V.col(k) *= decay;
  m.W.col(k) *= decay;
  return ke * (1 - decay * decay);
}

}  // namespace

double Dynamics::drift_pass(bool close_previous) {
  const double dt = p_.dt;
  const int n = m_.n;
  // the largest squared displacement since the neighbour list was built, in the same pass (every
  // site, the clamped ones too; a max is exact in any order)
  const bool measure = verlet_.built_for(n);
  const Eigen::Matrix3Xd& ref = verlet_.reference();
  const double decay = std::exp(-p_.damping * dt);
  // per-thread partial sums of the damping loss over fixed chunks, added in thread order: bitwise
  // reproducible for a given thread count (an OpenMP reduction is not)
  std::vector<double>& partial = partial_;
  std::vector<double>& moved = moved_;
  partial.assign(static_cast<std::size_t>(omp_get_max_threads()), 0.0);
  moved.assign(partial.size(), 0.0);
  int team = 1;
#pragma omp parallel
  {
#pragma omp single
    team = omp_get_num_threads();
    const int t = omp_get_thread_num();
    int k0, k1;
    site_chunk(n, t, team, k0, k1);
    double part = 0, max2 = 0;
    for (int k = k0; k < k1; ++k) {
      if (m_.fixed[static_cast<std::size_t>(k)]) {
        if (measure) max2 = std::max(max2, (m_.X.col(k) - ref.col(k)).squaredNorm());
        F_.col(k).setZero();
        T_.col(k).setZero();
        continue;
      }
      if (close_previous) part += close_site(m_, F_, T_, k, dt, decay);  // the step before's closing kick
      m_.V.col(k) += (0.5 * dt / m_.mass[k]) * F_.col(k);
      m_.W.col(k) += (0.5 * dt / m_.inertia[k]) * T_.col(k);
      // the loads have been used: zeroed here, in lines this pass holds, for the force evaluation
      // that follows (compute_forces(..., zeroed)) instead of in a pass of its own
      F_.col(k).setZero();
      T_.col(k).setZero();
      m_.X.col(k) += dt * m_.V.col(k);
      // Q <- exp(dt W / 2) (x) Q  (world-frame angular velocity: left multiplication)
      const Vec3 w = m_.W.col(k);
      const double a = w.norm() * dt;
      if (a > 0) {
        double c, s;  // cos(a/2) and sin(a/2) / |w|
        half_angle_rotation(0.5 * a, dt, c, s);
        const double dw = c, dx = s * w.x(), dy = s * w.y(), dz = s * w.z();
        const double qw = m_.Q(0, k), qx = m_.Q(1, k), qy = m_.Q(2, k), qz = m_.Q(3, k);
        Eigen::Vector4d q(dw * qw - dx * qx - dy * qy - dz * qz, dw * qx + dx * qw + dy * qz - dz * qy,
                          dw * qy - dx * qz + dy * qw + dz * qx, dw * qz + dx * qy - dy * qx + dz * qw);
        m_.Q.col(k) = q / q.norm();
      }
      if (measure) max2 = std::max(max2, (m_.X.col(k) - ref.col(k)).squaredNorm());
    }
    partial[static_cast<std::size_t>(t)] = part;
    moved[static_cast<std::size_t>(t)] = max2;
  }
  double lost = 0, max2 = 0;
  for (int t = 0; t < team; ++t) {
    lost += partial[static_cast<std::size_t>(t)];
    max2 = std::max(max2, moved[static_cast<std::size_t>(t)]);
  }
  if (close_previous) damping_ += lost;
  return measure ? max2 : -1.0;
}

void Dynamics::closing_kick() {
  const double dt = p_.dt;
  const int n = m_.n;
  const double decay = std::exp(-p_.damping * dt);
  std::vector<double>& partial = partial_;
  partial.assign(static_cast<std::size_t>(omp_get_max_threads()), 0.0);
  int team = 1;
#pragma omp parallel
  {
#pragma omp single
    team = omp_get_num_threads();
    const int t = omp_get_thread_num();
    int k0, k1;
    site_chunk(n, t, team, k0, k1);
    double part = 0;
    for (int k = k0; k < k1; ++k)
      if (!m_.fixed[static_cast<std::size_t>(k)]) part += close_site(m_, F_, T_, k, dt, decay);
    partial[static_cast<std::size_t>(t)] = part;
  }
  double lost = 0;
  for (int t = 0; t < team; ++t) lost += partial[static_cast<std::size_t>(t)];
  damping_ += lost;
}

void Dynamics::kick_last_loads() {
  // A bond that broke or flowed at the new positions still acts with its load before the change
  // in the half-kick that closes this step (BondUpdate::last_load: the whole load of a broken
  // bond, the elastic predictor's load less the returned one): its force entered the opening
  // half-kick, so without it the kinetic energy misses (F_trial - F) . dx / 2 (velocity Verlet's
  // energy identity across a force that switches). Serial, in bond order, so the same for any
  // thread count.
  const double dt = p_.dt;
  for (const ForceSummary::LastLoad& l : last_.last_loads) {
    for (const auto& [k, f, tau] : {std::tuple{l.i, l.load.f_i, l.load.tau_i}, std::tuple{l.j, l.load.f_j, l.load.tau_j}}) {
      if (m_.fixed[static_cast<std::size_t>(k)]) continue;
      m_.V.col(k) += (0.5 * dt / m_.mass[k]) * f;
      m_.W.col(k) += (0.5 * dt / m_.inertia[k]) * tau;
    }
  }
}

void Dynamics::bond_damping_kick() {
  // Serial in bond order (the same sums for any thread count); the velocities are those after the
  // closing half-kick, read for every bond before any changes (dV_, dW_ collect the impulses).
  const double dt = p_.dt, g = p_.bond_damping;
  dV_.setZero();
  dW_.setZero();
  for (const BondRecord& b : m_.bonds) {
    if (b.broken()) continue;
    const auto i = static_cast<std::size_t>(b.i), j = static_cast<std::size_t>(b.j);
    const bool fi = m_.fixed[i] != 0, fj = m_.fixed[j] != 0;
    if (fi && fj) continue;
    const DashpotPair pair{(fi ? 0 : 1 / m_.mass[b.i]) + (fj ? 0 : 1 / m_.mass[b.j]),
                           (fi ? 0 : 1 / m_.inertia[b.i]) + (fj ? 0 : 1 / m_.inertia[b.j])};
    const DashpotLoad l = dashpot_load(g, pair, m_.X.col(b.j) - m_.X.col(b.i), m_.V.col(b.i), m_.V.col(b.j),
                                       m_.W.col(b.i), m_.W.col(b.j));
    dV_.col(b.i) += dt * l.f_i;
    dV_.col(b.j) += dt * l.f_j;
    dW_.col(b.i) += dt * l.tau_i;
    dW_.col(b.j) += dt * l.tau_j;
  }
  double lost = 0;
  for (int k = 0; k < m_.n; ++k) {
    if (m_.fixed[static_cast<std::size_t>(k)]) continue;
    const Vec3 dv = dV_.col(k) / m_.mass[k], dw = dW_.col(k) / m_.inertia[k];
    // the exact change of kinetic energy: m (V.dv + |dv|^2/2) + I (W.dw + |dw|^2/2)
    lost -= m_.mass[k] * (m_.V.col(k).dot(dv) + 0.5 * dv.squaredNorm()) +
            m_.inertia[k] * (m_.W.col(k).dot(dw) + 0.5 * dw.squaredNorm());
    m_.V.col(k) += dv;
    m_.W.col(k) += dw;
  }
  damping_ += lost;
}

void Dynamics::advance(int count) {
  if (count < 1) throw std::invalid_argument("Dynamics::advance: count must be >= 1");
  const auto bonds = static_cast<std::int64_t>(m_.bonds.size());
  // with bond dashpots the closing half-kick, the dashpots and the next opening half-kick are
  // three passes (the dashpots need every site's closed velocity); without, one fused pass
  const bool dashpots = p_.bond_damping > 0;
  for (int i = 0; i < count; ++i) {
    if (dashpots && i > 0) {
      closing_kick();
      bond_damping_kick();
    }
    const double max2 = drift_pass(i > 0 && !dashpots);
    t_ += p_.dt;
    ++steps_;
    evaluate_forces(max2, true);
    kick_last_loads();
    intact_evaluations_ += bonds - broken_total_;
  }
  closing_kick();
  if (dashpots) bond_damping_kick();
}

EnergyBudget Dynamics::budget() const {
  EnergyBudget b;
  b.elastic = last_.bond_energy;
  b.repulsion = last_.repulsion_energy;
  double ke = 0;
  for (int k = 0; k < m_.n; ++k)
    ke += 0.5 * (m_.mass[k] * m_.V.col(k).squaredNorm() + m_.inertia[k] * m_.W.col(k).squaredNorm());
  b.kinetic = ke;
  if (p_.tool) b.contact_stored += contact_energy(*p_.tool, t_, m_.X, p_.contact_radius, p_.tool_contact, hist_tool_);
  if (p_.substrate)
    b.contact_stored += contact_energy(*p_.substrate, t_, m_.X, p_.contact_radius, p_.substrate_contact, hist_sub_);
  b.plastic = plastic_;
  b.fracture = fracture_;
  b.damping = damping_;
  b.friction = tool_r_.friction_loss + sub_r_.friction_loss;
  b.contact_damping = tool_r_.damping_loss + sub_r_.damping_loss;
  b.tool_work = tool_r_.work;
  b.substrate_work = sub_r_.work;
  b.initial = initial_;
  return b;
}

DynamicsState Dynamics::state() const {
  DynamicsState s;
  s.time = t_;
  s.steps = steps_;
  s.F = F_;
  s.T = T_;
  // a body that is absent has no history: zeros in the state (and the checkpoint format)
  s.hist_tool = hist_tool_.cols() == m_.n ? hist_tool_ : Eigen::Matrix3Xd::Zero(3, m_.n);
  s.hist_sub = hist_sub_.cols() == m_.n ? hist_sub_ : Eigen::Matrix3Xd::Zero(3, m_.n);
  s.excluded = excl_.to_pairs();
  s.verlet = verlet_.state();
  s.tool_reaction = tool_r_;
  s.substrate_reaction = sub_r_;
  s.last = last_;
  s.plastic = plastic_;
  s.fracture = fracture_;
  s.damping = damping_;
  s.initial = initial_;
  s.pending_breaks = breaks_;
  s.broken_total = broken_total_;
  return s;
}

void Dynamics::restore(DynamicsState s) {
  const Eigen::Index n = m_.n;
  auto check_3n = [n](const Eigen::Matrix3Xd& a, const char* what) {
    if (a.cols() != n)
      throw std::invalid_argument(std::string("Dynamics::restore: ") + what + " has " + std::to_string(a.cols()) +
                                  " columns, the model has " + std::to_string(n) + " sites");
  };
  check_3n(s.F, "F");
  check_3n(s.T, "T");
  check_3n(s.hist_tool, "the tool contact history");
  check_3n(s.hist_sub, "the substrate contact history");
  if (s.verlet.valid) check_3n(s.verlet.reference, "the neighbour list reference");
  const auto nb = static_cast<std::int64_t>(m_.bonds.size());
  for (const BreakEvent& e : s.pending_breaks)
    if (e.bond < 0 || e.bond >= nb) throw std::invalid_argument("Dynamics::restore: break of an unknown bond");
  for (int b : s.last.broken)
    if (b < 0 || b >= nb) throw std::invalid_argument("Dynamics::restore: break of an unknown bond");
  // from_pairs (std::out_of_range) and VerletList::restore (std::invalid_argument) check indices.
  contact::ExclusionList excl = contact::ExclusionList::from_pairs(m_.n, s.excluded);
  verlet_.restore(std::move(s.verlet));  // validates before it changes anything

  t_ = s.time;
  steps_ = s.steps;
  F_ = std::move(s.F);
  T_ = std::move(s.T);
  for (auto& j : ws_.journal) j.clear();  // a journal of the state before does not apply
  ws_.journal_on = false;
  hist_tool_ = p_.tool ? std::move(s.hist_tool) : Eigen::Matrix3Xd(3, 0);
  hist_sub_ = p_.substrate ? std::move(s.hist_sub) : Eigen::Matrix3Xd(3, 0);
  excl_ = std::move(excl);
  tool_r_ = s.tool_reaction;
  sub_r_ = s.substrate_reaction;
  last_ = std::move(s.last);
  plastic_ = s.plastic;
  fracture_ = s.fracture;
  damping_ = s.damping;
  initial_ = s.initial;
  breaks_ = std::move(s.pending_breaks);
  broken_total_ = s.broken_total;
}

std::vector<BreakEvent> Dynamics::take_breaks() {
  std::vector<BreakEvent> out;
  out.swap(breaks_);
  return out;
}

}  // namespace tearlab::lattice
