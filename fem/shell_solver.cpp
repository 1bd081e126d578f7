#include "fem/shell_solver.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>

#include "contact/penalty_potential.hpp"

namespace tearlab::fem {

namespace {
constexpr double kBeta = 0.25, kGamma = 0.5;  // Newmark, trapezoidal rule
}

class ShellSolver::Problem : public NonlinearProblem {
 public:
  Problem(int n, std::vector<char> mask, HessianMode mode) : n_(n), mask_(std::move(mask)), mode_(mode) {}
  int dofs() const override { return n_; }
  const std::vector<char>& constrained() const override { return mask_; }
  double energy(const Eigen::VectorXd& x) const override {
    double e = 0;
    for (const auto& f : forms) e += f->value(x);
    return e;
  }
  void gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const override {
    for (const auto& f : forms) f->add_gradient(x, g);
  }
  void hessian(const Eigen::VectorXd& x, HessianSink& s) const override {
    for (const auto& f : forms) f->add_hessian(x, s);
  }
  void model_terms(const Eigen::VectorXd& x, const Eigen::VectorXd& s,
                   std::vector<NodeModelTerm>& out) const override {
    for (const ContactForm* c : contacts) c->lookahead(x, s, out);
  }
  /// Hybrid mode (hybrid_wants_exact): projected element Hessians far from the solution, exact
  /// ones near it (quadratic convergence to the stable equilibrium, where the exact Hessian is
  /// positive definite).
  void before_hessian(const NewtonProgress& p) override {
    if (mode_ != HessianMode::Hybrid) return;
    const bool psd = !hybrid_wants_exact(p);
    if (shell != nullptr) shell->set_psd(psd);
    for (ContactForm* c : contacts) c->set_psd(psd);
    if (self != nullptr) self->set_psd(psd);
  }
  std::vector<std::unique_ptr<Form>> forms;
  ShellForm* shell = nullptr;
  std::vector<ContactForm*> contacts;
  SelfContactForm* self = nullptr;

 private:
  int n_;
  std::vector<char> mask_;
  HessianMode mode_;
};

ShellSolver::ShellSolver(ShellModel& model, ShellSolverOptions opt) : model_(model), opt_(std::move(opt)) {
  newton_ = std::make_unique<PetscNewton>(opt_.distributed, model_.nodes(), node_adjacency(model_), opt_.newton);
  newton_->set_line_search(opt_.line_search);
  x_ = model_.reference_positions();
  model_.apply_dirichlet(0.0, x_);
  v_ = Eigen::VectorXd::Zero(model_.dofs());
  a_ = Eigen::VectorXd::Zero(model_.dofs());
  xhat_ = x_;
  k_nodal_ = Eigen::VectorXd::Zero(model_.nodes());
  if (opt_.self_contact.enabled()) self_contact_ = std::make_unique<SelfContact>(model_, opt_.self_contact);
}

void ShellSolver::list_self_contact_terms() {
  self_list_ = SelfContactList{};
  if (!self_contact_) return;
  self_list_ = self_contact_->list(x_, opt_.self_contact.range + opt_.self_contact.skin);
  newton_->set_extra_couplings(self_list_.couplings());
}

ShellSolver::~ShellSolver() = default;

void ShellSolver::add_obstacle(Obstacle ob, std::function<Eigen::Vector3d(double)> position) {
  ob.position = position(lambda_);
  obstacles_.push_back(std::move(ob));
  force_prev_.push_back(ContactForm(model_, obstacles_.back(), Partition{}).force_on_obstacle(x_));
  positions_.push_back(std::move(position));
}

double ShellSolver::shell_elastic(const Eigen::VectorXd& x) const {
  double s = 0;
  for (int f = 0; f < model_.faces(); ++f)
    if (model_.alive(f))
      s += model_.face_value(f, x, lambda_, model_.params().material).U;
  return s;
}

double ShellSolver::contact_energy(const Eigen::VectorXd& x) const {
  double e = 0;
  for (const auto& ob : obstacles_) e += ContactForm(model_, ob, Partition{}).penalty_energy(x);
  if (self_contact_) e += self_contact_->energy(x);
  return e;
}

double ShellSolver::face_elastic(int f) const {
  return model_.face_value(f, x_, lambda_, model_.params().material).elastic;
}

Eigen::Vector3d ShellSolver::obstacle_force(int k) const {
  const ContactForm cf(model_, obstacles_[static_cast<std::size_t>(k)], Partition{});
  return cf.force_on_obstacle(x_);
}

Eigen::VectorXd ShellSolver::reactions() const {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(model_.dofs());
  StepContext c;
  c.lambda = lambda_;
  ShellForm(model_, c, Partition{}).add_gradient(x_, g);
  LoadForm(model_, c, Partition{}).add_gradient(x_, g);
  for (const auto& ob : obstacles_) ContactForm(model_, ob, Partition{}).add_gradient(x_, g);
  if (self_contact_) self_contact_->add_gradient(x_, g);
  return g;  // force the supports exert on the sheet (it balances the internal forces there)
}

void ShellSolver::face_fields(std::vector<Voigt>& eps_m, std::vector<Voigt>& kappa) const {
  eps_m.assign(static_cast<std::size_t>(model_.faces()), Voigt::Zero());
  kappa.assign(static_cast<std::size_t>(model_.faces()), Voigt::Zero());
  for (int f = 0; f < model_.faces(); ++f) {
    if (!model_.alive(f)) continue;
    const FaceValue v = model_.face_value(f, x_, lambda_, model_.params().material);
    eps_m[f] = v.eps_m;
    kappa[f] = v.kappa;
  }
}

bool ShellSolver::try_step(double lambda, StepReport& rep) {
  const double dl = lambda - lambda_;
  ctx_.lambda = lambda;
  // predictor: the secant extrapolation of the last committed increment (a jump of the prescribed
  // DOFs alone would kink the elements next to them), then the prescribed values at lambda
  Eigen::VectorXd x = x_;
  if (dl_prev_ > 0 && dl > 0 && x_prev_.size() == x_.size()) x += (dl / dl_prev_) * (x_ - x_prev_);
  model_.apply_dirichlet(lambda, x);
  // obstacles at the end of the step; friction lagged from the committed state
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    Obstacle& ob = obstacles_[k];
    const Eigen::Vector3d p0 = positions_[k](lambda_), p1 = positions_[k](lambda);
    ob.position = p1;
    if (ob.mu > 0) {
      ob.lag.assign(static_cast<std::size_t>(model_.nodes()), contact::FrictionLag{});
      for (int v = 0; v < model_.nodes(); ++v) {
        if (model_.orphan()[v]) continue;
        const Eigen::Vector3d xv = x_.segment<3>(3 * v);
        const contact::SdfEval e = ob.tool.eval_at(xv, p0);
        const double fn = contact::penalty_normal_force(e.phi, ob.kappa, ob.delta);
        if (fn > 0) ob.lag[v] = contact::make_friction_lag(e, fn, xv + (p1 - p0));
      }
    }
  }
  // nodal springs; the lumped mass is that of the faces alive in this step (deletion comes between steps)
  const Eigen::VectorXd m = opt_.dynamic ? model_.lumped_mass(opt_.density) : Eigen::VectorXd();
  if (opt_.dynamic) {
    const double dt = dl * opt_.time_scale;
    if (dt > 0 && euler_step()) {
      const double c = opt_.damping;
      const double kf = 1.0 / (dt * dt) + c / dt;  // k_i / m_i
      for (int v = 0; v < model_.nodes(); ++v) k_nodal_[v] = m[v] * kf;
      xpred_ = x_;
      xhat_ = x_ + (dt / (1.0 + c * dt)) * v_;
    } else if (dt > 0) {
      const double c = opt_.damping;
      const double kf = 1.0 / (kBeta * dt * dt) + c / (2 * kBeta * dt);  // k_i / m_i
      for (int v = 0; v < model_.nodes(); ++v) k_nodal_[v] = m[v] * kf;
      xpred_ = x_ + dt * v_ + dt * dt * (0.5 - kBeta) * a_;
      xhat_ = xpred_ - (c / kf) * (v_ + 0.5 * dt * a_);
    } else {
      k_nodal_.setConstant(opt_.regularisation);
      xhat_ = x_;
    }
  } else {
    k_nodal_.setConstant(opt_.regularisation);
    xhat_ = x_;
  }
  auto p = std::make_unique<Problem>(model_.dofs(), model_.constrained_mask(), mode_);
  const Partition part = newton_->partition();
  auto shell = std::make_unique<ShellForm>(model_, ctx_, part, mode_ != HessianMode::Exact);
  p->shell = shell.get();
  p->forms.push_back(std::move(shell));
  p->forms.push_back(std::make_unique<LoadForm>(model_, ctx_, part));
  for (const auto& ob : obstacles_) {
    auto c = std::make_unique<ContactForm>(model_, ob, part, mode_ != HessianMode::Exact);
    p->contacts.push_back(c.get());
    p->forms.push_back(std::move(c));
  }
  if (k_nodal_.maxCoeff() > 0) p->forms.push_back(std::make_unique<NodalSpringForm>("springs", k_nodal_, xhat_, part));
  if (self_contact_) {
    list_self_contact_terms();
    auto sc = std::make_unique<SelfContactForm>(self_list_, opt_.self_contact, part, mode_ != HessianMode::Exact);
    p->self = sc.get();
    p->forms.push_back(std::move(sc));
  }
  NewtonReport nr;
  const auto solve = [&] {
    nr = newton_->solve(*p, x);
    rep.newton_iterations += nr.iterations;
    rep.residuals = nr.residuals;
    rep.assembly_s += nr.assembly_s;
    rep.solve_s += nr.solve_s;
    newton_total_ += nr.iterations;
  };
  solve();
  // self-contact: a term within range at the solution that the list (from x_n) missed is added
  // and the step re-solved from there
  bool self_missed = false;
  for (int pass = 0; self_contact_ && nr.converged && x.allFinite(); ++pass) {
    const SelfContactList now = self_contact_->list(x, opt_.self_contact.range);
    if (self_list_.includes(now)) break;
    if (pass == 4) {
      self_missed = true;
      break;
    }
    self_list_.merge(now);
    newton_->set_extra_couplings(self_list_.couplings());
    solve();
  }
  if (!nr.converged || !x.allFinite() || self_missed) {
    rep.message = self_missed
                      ? fmt::format("self-contact at load factor {:.6g} (increment {:.3g}): terms still came within "
                                    "range unseen after 4 re-solves",
                                    lambda, dl)
                      : fmt::format("Newton did not converge at load factor {:.6g} (increment {:.3g}): {} after {} "
                                    "iterations",
                                    lambda, dl, nr.reason_text, nr.iterations);
    // restore the obstacle positions
    for (std::size_t k = 0; k < obstacles_.size(); ++k) obstacles_[k].position = positions_[k](lambda_);
    ctx_.lambda = lambda_;
    return false;
  }

  // --- energy bookkeeping over the step (trapezoidal), then commit
  const double P0 = rotation_power(x_, lambda_);
  // the supports also accelerate (and damp) the mass of the nodes they move: m (a + c v) on their DOFs
  auto inertial = [this, &m]() {
    Eigen::VectorXd r = Eigen::VectorXd::Zero(model_.dofs());
    if (!opt_.dynamic) return r;
    for (int d = 0; d < model_.dofs(); ++d) r[d] = m[d / 3] * (a_[d] + opt_.damping * v_[d]);
    return r;
  };
  const Eigen::VectorXd R0 = reactions() + inertial();
  const Eigen::VectorXd x0 = x_;
  const double lambda0 = lambda_;
  // friction dissipation of the step: grad_friction . slip
  for (const auto& ob : obstacles_) {
    if (ob.mu <= 0 || ob.lag.empty()) continue;
    for (int v = 0; v < model_.nodes(); ++v) {
      if (model_.orphan()[v] || ob.lag[v].normal_force <= 0) continue;
      const contact::PointPotential fp = contact::friction_potential(x.segment<3>(3 * v), ob.lag[v], ob.mu, ob.eps);
      book_.friction += fp.gradient.dot(x.segment<3>(3 * v) - ob.lag[v].x_ref);
    }
  }
  if (k_nodal_.maxCoeff() > 0 && !opt_.dynamic)
    for (int v = 0; v < model_.nodes(); ++v)
      book_.regularisation += 0.5 * k_nodal_[v] * (x.segment<3>(3 * v) - xhat_.segment<3>(3 * v)).squaredNorm();
  const bool euler = opt_.dynamic && dl > 0 && euler_step();
  if (euler) {
    // numerical dissipation of the step (see the header): kinetic part, then the end-point gaps of
    // the shell's incremental potential (from the committed state, before commit) and of the
    // contact penalty
    const double dt = dl * opt_.time_scale;
    const Eigen::VectorXd dx = x - x_;
    const Eigen::VectorXd v1 = dx / dt;
    double dkin = 0, damp = 0;
    for (int v = 0; v < model_.nodes(); ++v) {
      dkin += 0.5 * m[v] * (v1 - v_).segment<3>(3 * v).squaredNorm();
      damp += opt_.damping * dt * m[v] * v1.segment<3>(3 * v).squaredNorm();
    }
    const ShellForm sf(model_, ctx_, Partition{});
    Eigen::VectorXd gs = Eigen::VectorXd::Zero(model_.dofs());
    sf.add_gradient(x, gs);
    double gap = sf.value(x_) - sf.value(x) + gs.dot(dx);
    for (std::size_t k = 0; k < obstacles_.size(); ++k) {
      const Obstacle& ob = obstacles_[k];
      const Eigen::Vector3d dp = positions_[k](lambda) - positions_[k](lambda_);
      Obstacle at0 = ob;
      at0.position = positions_[k](lambda_);
      gap += ContactForm(model_, at0, Partition{}).penalty_energy(x_) -
             ContactForm(model_, ob, Partition{}).penalty_energy(x);
      for (int v = 0; v < model_.nodes(); ++v) {
        if (model_.orphan()[v]) continue;
        const contact::SdfEval e = ob.tool.eval_at(x.segment<3>(3 * v), ob.position);
        if (e.phi < ob.delta)
          gap += contact::penalty_energy(e, ob.kappa, ob.delta).gradient.dot(dx.segment<3>(3 * v) - dp);
      }
    }
    if (self_contact_) {
      Eigen::VectorXd gc = Eigen::VectorXd::Zero(model_.dofs());
      self_contact_->add_gradient(x, gc);
      gap += self_contact_->energy(x_) - self_contact_->energy(x) + gc.dot(dx);
    }
    book_.numerical += dkin + gap;
    book_.damping += damp;
    a_ = (v1 - v_) / dt;
    v_ = v1;
  } else if (opt_.dynamic && dl > 0) {
    const double dt = dl * opt_.time_scale;
    const Eigen::VectorXd a1 = (x - xpred_) / (kBeta * dt * dt);
    const Eigen::VectorXd v1 = v_ + dt * ((1.0 - kGamma) * a_ + kGamma * a1);
    if (opt_.damping > 0) {
      for (int v = 0; v < model_.nodes(); ++v)
        book_.damping += opt_.damping * m[v] * 0.5 * (v_ + v1).segment<3>(3 * v).dot((x - x_).segment<3>(3 * v));
    }
    v_ = v1;
    a_ = a1;
  }
  if (dl > 0) {
    x_prev_ = x_;
    dl_prev_ = dl;
  }
  const double moment_work = model_.moment_work_increment(x);  // before commit() moves theta_c
  x_ = x;
  commit(lambda);
  // work of the obstacles and of the supports and loads
  // the obstacle's force at the end of the step includes the friction of the step's lag; at its
  // start, the end force of the previous step
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    const Eigen::Vector3d F1 = ContactForm(model_, obstacles_[k], Partition{}).force_on_obstacle(x_);
    const Eigen::Vector3d dp = positions_[k](lambda) - positions_[k](lambda0);
    book_.tool_work += euler ? -F1.dot(dp) : -0.5 * (force_prev_[k] + F1).dot(dp);
    force_prev_[k] = F1;
  }
  const Eigen::VectorXd R1 = reactions() + inertial();
  const std::vector<char> mask = model_.constrained_mask();
  for (int d = 0; d < model_.dofs(); ++d)
    if (mask[d]) book_.external_work += (euler ? R1[d] : 0.5 * (R0[d] + R1[d])) * (x_[d] - x0[d]);
  book_.external_work += (euler ? lambda : 0.5 * (lambda0 + lambda)) * model_.load_vector().dot(x_ - x0);
  book_.external_work += 0.5 * (P0 + rotation_power(x_, lambda)) * (lambda - lambda0);
  book_.external_work += 0.5 * (lambda0 + lambda) * moment_work;
  return true;
}

double ShellSolver::rotation_power(const Eigen::VectorXd& x, double lambda) const {
  // dU/dlambda at fixed x over the faces with a prescribed edge rotation, by central differences
  // of the incremental potential from the committed state (its lambda-derivative is the stress
  // power of the rotating clamp); relative step 1e-6: truncation O(1e-12), round-off ~1e-10 U.
  const double d = 1e-6 * std::max(1.0, std::abs(lambda));
  double p = 0;
  for (int f = 0; f < model_.faces(); ++f) {
    if (!model_.alive(f) || !model_.has_rotation_edge(f)) continue;
    auto U = [&](double l) { return model_.face_value(f, x, l, model_.params().material).U; };
    p += (U(lambda + d) - U(lambda - d)) / (2 * d);
  }
  return p;
}

void ShellSolver::commit(double lambda) {
  lambda_ = lambda;
  ctx_.lambda = lambda;
  double elastic = 0;
  std::vector<double> diss(static_cast<std::size_t>(model_.faces()), 0.0);
  std::vector<double> el(static_cast<std::size_t>(model_.faces()), 0.0);
#pragma omp parallel for schedule(static)
  for (int f = 0; f < model_.faces(); ++f) {
    if (!model_.alive(f)) continue;
    FaceValue r = model_.face_value(f, x_, lambda, model_.params().material, true);
    model_.state(f) = std::move(r.updated);
    diss[f] = r.dissipation;
    el[f] = r.elastic;
  }
  for (int f = 0; f < model_.faces(); ++f) {
    book_.plastic += diss[f];
    elastic += el[f];
  }
  book_.elastic = elastic;
  model_.commit_moment_edges(x_);
  book_.contact = contact_energy(x_);
  if (opt_.dynamic) {
    const Eigen::VectorXd m = model_.lumped_mass(opt_.density);
    double k = 0;
    for (int v = 0; v < model_.nodes(); ++v) k += 0.5 * m[v] * v_.segment<3>(3 * v).squaredNorm();
    book_.kinetic = k;
  }
}

StepReport ShellSolver::advance(double lambda, double first_increment) {
  StepReport rep;
  // inc: the increment the stepping wants; a substep takes it, or the remainder of the step when
  // that is smaller, and the clipped substep does not shrink the increment carried to the next one
  double inc = first_increment > 0 ? first_increment : (last_inc_ > 0 ? last_inc_ : lambda - lambda_);
  while (lambda_ < lambda - 1e-15 * std::max(1.0, std::abs(lambda))) {
    const double dl = std::min(inc, lambda - lambda_);
    const double target = (lambda - lambda_ - dl) < 1e-12 * std::max(1.0, std::abs(lambda)) ? lambda : lambda_ + dl;
    StepReport sub;
    // exact Newton first, the hybrid (projected, then exact) after it failed
    mode_ = HessianMode::Exact;
    bool ok = try_step(target, sub);
    if (!ok) {
      mode_ = HessianMode::Hybrid;
      ok = try_step(target, sub);
      mode_ = HessianMode::Exact;
    }
    for (std::size_t k = 0; !ok && k < opt_.fallback_line_searches.size(); ++k) {
      // the same substep once more with the next fallback line search (ShellSolverOptions)
      newton_->set_line_search(opt_.fallback_line_searches[k]);
      ok = try_step(target, sub);
      newton_->set_line_search(opt_.line_search);
      if (ok) ++rep.fallback_line_searches;
    }
    if (ok) {
      rep.newton_iterations += sub.newton_iterations;
      rep.residuals = sub.residuals;
      rep.assembly_s += sub.assembly_s;
      rep.solve_s += sub.solve_s;
      ++rep.substeps;
      if (sub.newton_iterations < opt_.easy_iterations) inc = std::max(inc, opt_.growth * dl);
      last_inc_ = inc;  // the increment to try next (grown after an easy step)
    } else {
      rep.newton_iterations += sub.newton_iterations;
      rep.assembly_s += sub.assembly_s;
      rep.solve_s += sub.solve_s;
      ++rep.cutbacks;
      inc = 0.5 * dl;
      if (opt_.on_cutback) opt_.on_cutback(sub.message + fmt::format("; increment halved to {:.4g}", inc));
      if (inc < opt_.min_increment) {
        rep.converged = false;
        rep.lambda = lambda_;
        rep.message = sub.message + fmt::format("; gave up after {} cutbacks (increment below {:.3g})", rep.cutbacks,
                                                opt_.min_increment);
        return rep;
      }
    }
  }
  rep.converged = true;
  rep.lambda = lambda_;
  return rep;
}

StepReport ShellSolver::resolve() {
  StepReport rep;
  const double before = book_.balance_error();
  rep.converged = try_step(lambda_, rep);
  if (!rep.converged) {
    mode_ = HessianMode::Hybrid;
    rep.converged = try_step(lambda_, rep);
  }
  // The crack's advance releases energy in a burst that a static Newton step may not follow from
  // the pre-deletion shape. Relax it through a ladder of implicit steps with strong nodal springs
  // to the last positions (pseudo-viscous damping of the burst, booked as regularisation
  // dissipation), softening the springs tenfold per rung, then solve with the normal ones.
  const double k0 = opt_.regularisation;
  const double k_strong = 1e-2 * model_.params().material.E * model_.params().thickness;
  double k = k_strong, k_last = 0;
  bool any_rung = false;
  for (int rung = 0; !rep.converged && rung < 100 && k <= 1e3 * k_strong; ++rung) {
    opt_.regularisation = k;
    StepReport sub;
    const bool ok = try_step(lambda_, sub);
    rep.newton_iterations += sub.newton_iterations;
    ++rep.substeps;
    if (ok) {
      any_rung = true;
      k_last = k;
    }
    if (!ok) {
      k *= 10;  // stiffer springs: a smaller pseudo-time step
      continue;
    }
    if (sub.newton_iterations > 2) continue;  // still moving under this spring
    k *= 0.1;                                 // at rest: soften
    if (k < std::max(k0, 1e-10 * k_strong)) {
      opt_.regularisation = k0;
      StepReport fin;
      rep.converged = try_step(lambda_, fin);
      rep.newton_iterations += fin.newton_iterations;
      rep.residuals = fin.residuals;
      if (!rep.converged) {
        rep.message = fin.message;
        k = 1e-3 * k_strong;
      }
    }
  }
  opt_.regularisation = k0;
  mode_ = HessianMode::Exact;
  if (!rep.converged && any_rung) {
    // the relaxed state is a converged solution of the step with springs k_last to the previous
    // positions (a partly damped burst): continue from it rather than stop the run
    rep.converged = true;
    rep.relaxed_only = true;
    rep.message = fmt::format("static re-solve after deletion did not converge; continuing from the state relaxed "
                              "with nodal springs {:.3g} (last: {})",
                              k_last, rep.message);
    ++relaxed_only_;
  }
  rep.lambda = lambda_;
  // energy released by the crack's advance at fixed load: into the fracture account
  if (rep.converged) book_.deleted += book_.balance_error() - before;
  return rep;
}

void ShellSolver::delete_faces(const std::vector<int>& faces) {
  // the deleted faces' energy and the bending energy their neighbours lose at the new free edges
  const double before = shell_elastic(x_);
  Eigen::VectorXd g0, m0;
  if (opt_.dynamic) {
    StepContext c;
    c.lambda = lambda_;
    g0 = Eigen::VectorXd::Zero(model_.dofs());
    ShellForm(model_, c, Partition{}).add_gradient(x_, g0);
    if (self_contact_) self_contact_->add_gradient(x_, g0);  // its edge terms go with the faces
    m0 = model_.lumped_mass(opt_.density);
  }
  const double contact0 = contact_energy(x_);
  for (int f : faces) model_.delete_face(f, x_);
  book_.elastic = shell_elastic(x_);
  book_.deleted += before - book_.elastic;
  // nodes left without a face leave the contact
  const double contact1 = contact_energy(x_);
  book_.contact = contact1;
  book_.deleted += contact0 - contact1;
  if (!opt_.dynamic) return;
  // The committed state satisfied M0 (a + c v) = f0(x); the faces that are left give
  // f1 = f0 - (g1 - g0) with the lighter M1, so a = f1 / m1 - c v. The kinetic energy of the mass
  // that left (the deleted faces' share of their nodes, and nodes left without a face) goes with it.
  StepContext c;
  c.lambda = lambda_;
  Eigen::VectorXd g1 = Eigen::VectorXd::Zero(model_.dofs());
  ShellForm(model_, c, Partition{}).add_gradient(x_, g1);
  if (self_contact_) self_contact_->add_gradient(x_, g1);
  const Eigen::VectorXd m1 = model_.lumped_mass(opt_.density);
  const std::vector<char> mask = model_.constrained_mask();
  double k0 = 0, k1 = 0;
  for (int v = 0; v < model_.nodes(); ++v) {
    const double vv = v_.segment<3>(3 * v).squaredNorm();
    k0 += 0.5 * m0[v] * vv;
    if (m1[v] <= 0 || model_.orphan()[v]) {
      v_.segment<3>(3 * v).setZero();
      a_.segment<3>(3 * v).setZero();
      continue;
    }
    k1 += 0.5 * m1[v] * vv;
    for (int d = 3 * v; d < 3 * v + 3; ++d) {
      if (mask[d]) continue;
      const double f1 = m0[v] * (a_[d] + opt_.damping * v_[d]) - (g1[d] - g0[d]);
      a_[d] = f1 / m1[v] - opt_.damping * v_[d];
    }
  }
  book_.kinetic = k1;
  book_.deleted += k0 - k1;
}

ShellSolverState ShellSolver::state() const {
  ShellSolverState s;
  s.x = x_;
  s.v = v_;
  s.a = a_;
  s.x_prev = x_prev_;
  s.lambda = lambda_;
  s.last_increment = last_inc_;
  s.previous_increment = dl_prev_;
  s.book = book_;
  s.newton_total = newton_total_;
  s.relaxed_only = relaxed_only_;
  s.force_prev = force_prev_;
  return s;
}

void ShellSolver::restore(const ShellSolverState& s) {
  const Eigen::Index n = model_.dofs();
  if (s.x.size() != n || s.v.size() != n || s.a.size() != n || (s.x_prev.size() != 0 && s.x_prev.size() != n))
    throw std::invalid_argument("shell solver: the state is for another model");
  if (s.force_prev.size() != obstacles_.size())
    throw std::invalid_argument(fmt::format("shell solver: the state has {} obstacles, the solver {}",
                                            s.force_prev.size(), obstacles_.size()));
  x_ = s.x;
  v_ = s.v;
  a_ = s.a;
  x_prev_ = s.x_prev;
  lambda_ = s.lambda;
  last_inc_ = s.last_increment;
  dl_prev_ = s.previous_increment;
  book_ = s.book;
  newton_total_ = s.newton_total;
  relaxed_only_ = s.relaxed_only;
  force_prev_ = s.force_prev;
  ctx_.lambda = lambda_;
  for (std::size_t k = 0; k < obstacles_.size(); ++k) obstacles_[k].position = positions_[k](lambda_);
  xhat_ = x_;
}

}  // namespace tearlab::fem
