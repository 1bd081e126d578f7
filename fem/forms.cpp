#include "fem/forms.hpp"

#include <algorithm>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "contact/penalty_potential.hpp"

namespace tearlab::fem {

namespace {

constexpr int kBlock = 256;  // faces evaluated in parallel per block, then summed in order

// DOF indices of a stencil's node slots (-1 for unused slots).
template <std::size_t K>
std::array<int, 3 * K> stencil_dofs(const std::array<int, K>& nodes) {
  std::array<int, 3 * K> d{};
  for (std::size_t k = 0; k < K; ++k)
    for (int c = 0; c < 3; ++c) d[3 * k + c] = nodes[k] >= 0 ? 3 * nodes[k] + c : -1;
  return d;
}

// The faces [lo, hi) in blocks of kBlock: each block's elements evaluated in parallel (`eval(f)`:
// the element's gradient or Hessian over its stencil), then added in face order, so that the sum
// does not depend on the number of threads. `nodes(f)`: the stencil's node slots (6 or 12).
template <class Vec, class Eval, class Nodes>
void block_gradient(const ShellModel& m, int lo, int hi, Eval eval, Nodes nodes, Eigen::VectorXd& g) {
  std::vector<Vec, Eigen::aligned_allocator<Vec>> ge(kBlock);
  for (int b0 = lo; b0 < hi; b0 += kBlock) {
    const int b1 = std::min(hi, b0 + kBlock);
#pragma omp parallel for schedule(static)
    for (int f = b0; f < b1; ++f) {
      ge[f - b0].setZero();
      if (m.alive(f)) ge[f - b0] = eval(f);
    }
    for (int f = b0; f < b1; ++f) {
      if (!m.alive(f)) continue;
      const auto d = stencil_dofs(nodes(f));
      for (std::size_t k = 0; k < d.size(); ++k)
        if (d[k] >= 0) g[d[k]] += ge[f - b0][static_cast<Eigen::Index>(k)];
    }
  }
}

// H projected on the PSD cone (eigenvalues clamped at 0), unless it is positive semi-definite to
// within 1e-12 of its largest diagonal entry already: a Cholesky factorisation of H + delta I
// succeeds exactly when every eigenvalue of H exceeds -delta (to rounding), and costs ~1/30 of the
// eigen-decomposition, which was ~13 % of a tearing run (perf: Eigen's tridiagonalisation and QR
// steps of the 18 x 18 blocks). A block passed unprojected differs from its projection by at most
// delta in norm.
template <class Mat>
void project_psd(Mat& H) {
  const double delta = 1e-12 * std::max(H.diagonal().cwiseAbs().maxCoeff(), 1e-300);
  const Eigen::LLT<Mat> llt(H + delta * Mat::Identity(H.rows(), H.cols()));
  if (llt.info() == Eigen::Success) return;
  const Eigen::SelfAdjointEigenSolver<Mat> es(H);
  H = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() * es.eigenvectors().transpose();
}

// The same for the Hessian blocks, each projected on the PSD cone when `psd`.
template <class Mat, class Eval, class Nodes>
void block_hessian(const ShellModel& m, int lo, int hi, bool psd, Eval eval, Nodes nodes, HessianSink& sink) {
  std::vector<Mat, Eigen::aligned_allocator<Mat>> he(kBlock);
  for (int b0 = lo; b0 < hi; b0 += kBlock) {
    const int b1 = std::min(hi, b0 + kBlock);
#pragma omp parallel for schedule(static)
    for (int f = b0; f < b1; ++f) {
      if (!m.alive(f)) continue;
      he[f - b0] = eval(f);
      if (psd) project_psd(he[f - b0]);
    }
    for (int f = b0; f < b1; ++f) {
      if (!m.alive(f)) continue;
      const auto d = stencil_dofs(nodes(f));
      sink.add(d.data(), static_cast<int>(d.size()), he[f - b0].data());
    }
  }
}

}  // namespace

double ShellForm::value(const Eigen::VectorXd& x) const {
  const auto [lo, hi] = part_.range(m_.faces());
  std::vector<double> u(kBlock);
  double sum = 0.0;
  for (int b0 = lo; b0 < hi; b0 += kBlock) {
    const int b1 = std::min(hi, b0 + kBlock);
#pragma omp parallel for schedule(static)
    for (int f = b0; f < b1; ++f) {
      u[f - b0] = 0.0;
      if (!m_.alive(f)) continue;
      u[f - b0] = m_.face_value(f, x, ctx_.lambda, m_.params().material).U;
    }
    for (int f = b0; f < b1; ++f) sum += u[f - b0];
  }
  return sum;
}

void ShellForm::add_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const {
  const auto [lo, hi] = part_.range(m_.faces());
  if (m_.wide())
    block_gradient<WideVector>(
        m_, lo, hi,
        [&](int f) {
          return wide_shell_element(m_.reference(f), m_.wide_weights(f), m_.params().material, m_.quadrature(),
                                    m_.gather_wide(f, x), m_.edge_bc(f, ctx_.lambda), m_.state(f), EvalLevel::Gradient)
              .grad;
        },
        [&](int f) { return m_.wide_nodes(f); }, g);
  else
    block_gradient<StencilVector>(
        m_, lo, hi,
        [&](int f) {
          return shell_element(m_.reference(f), m_.params().material, m_.quadrature(), m_.gather(f, x),
                               m_.edge_bc(f, ctx_.lambda), m_.state(f), EvalLevel::Gradient)
              .grad;
        },
        [&](int f) { return m_.stencil_nodes(f); }, g);
}

void ShellForm::add_hessian(const Eigen::VectorXd& x, HessianSink& sink) const {
  const auto [lo, hi] = part_.range(m_.faces());
  if (m_.wide())
    block_hessian<WideMatrix>(
        m_, lo, hi, psd_,
        [&](int f) {
          return wide_shell_element(m_.reference(f), m_.wide_weights(f), m_.params().material, m_.quadrature(),
                                    m_.gather_wide(f, x), m_.edge_bc(f, ctx_.lambda), m_.state(f), EvalLevel::Hessian)
              .hess;
        },
        [&](int f) { return m_.wide_nodes(f); }, sink);
  else
    block_hessian<StencilMatrix>(
        m_, lo, hi, psd_,
        [&](int f) {
          return shell_element(m_.reference(f), m_.params().material, m_.quadrature(), m_.gather(f, x),
                               m_.edge_bc(f, ctx_.lambda), m_.state(f), EvalLevel::Hessian)
              .hess;
        },
        [&](int f) { return m_.stencil_nodes(f); }, sink);
}

double LoadForm::value(const Eigen::VectorXd& x) const {
  if (part_.rank != 0) return 0.0;
  double v = -ctx_.lambda * m_.load_vector().dot(x - m_.reference_positions());
  const auto& me = m_.moment_edges();
  for (std::size_t k = 0; k < me.size(); ++k)
    if (m_.alive(me[k].face))
      v -= ctx_.lambda * me[k].mL *
           edge_rotation(m_.moment_edge_positions(static_cast<int>(k), x), me[k].n_c, me[k].theta_c);
  return v;
}

void LoadForm::add_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const {
  if (part_.rank != 0) return;
  g -= ctx_.lambda * m_.load_vector();
  const auto& me = m_.moment_edges();
  for (std::size_t k = 0; k < me.size(); ++k) {
    if (!m_.alive(me[k].face)) continue;
    const ScalarJet<9> th =
        edge_rotation_jet(m_.moment_edge_positions(static_cast<int>(k), x), me[k].n_c, me[k].theta_c);
    for (int j = 0; j < 3; ++j) g.segment<3>(3 * me[k].nodes[j]) -= ctx_.lambda * me[k].mL * th.g.segment<3>(3 * j);
  }
}

void LoadForm::add_hessian(const Eigen::VectorXd& x, HessianSink& sink) const {
  if (part_.rank != 0) return;
  const auto& me = m_.moment_edges();
  for (std::size_t k = 0; k < me.size(); ++k) {
    if (!m_.alive(me[k].face)) continue;
    const ScalarJet<9> th =
        edge_rotation_jet(m_.moment_edge_positions(static_cast<int>(k), x), me[k].n_c, me[k].theta_c);
    std::array<int, 9> d{};
    for (int j = 0; j < 3; ++j)
      for (int c = 0; c < 3; ++c) d[3 * j + c] = 3 * me[k].nodes[j] + c;
    const Eigen::Matrix<double, 9, 9> H = -ctx_.lambda * me[k].mL * th.H;
    sink.add(d.data(), 9, H.data());
  }
}

double ContactForm::value(const Eigen::VectorXd& x) const {
  const auto [lo, hi] = part_.range(m_.nodes());
  double s = 0.0;
  for (int v = lo; v < hi; ++v) {
    if (m_.orphan()[v]) continue;  // a node without faces carries no sheet: no contact
    const Eigen::Vector3d p = x.segment<3>(3 * v);
    const contact::SdfEval e = ob_.tool.eval_at(p, ob_.position);
    s += contact::penalty_energy(e, ob_.kappa, ob_.delta).value;
    if (!ob_.lag.empty() && ob_.mu > 0 && ob_.lag[v].normal_force > 0)
      s += contact::friction_potential(p, ob_.lag[v], ob_.mu, ob_.eps).value;
  }
  return s;
}

void ContactForm::lookahead(const Eigen::VectorXd& x, const Eigen::VectorXd& s,
                            std::vector<NodeModelTerm>& out) const {
  const auto [lo, hi] = part_.range(m_.nodes());
  for (int v = lo; v < hi; ++v) {
    if (m_.orphan()[v]) continue;
    const Eigen::Vector3d p = x.segment<3>(3 * v);
    const contact::SdfEval e0 = ob_.tool.eval_at(p, ob_.position);
    if (e0.phi < ob_.delta) continue;  // in contact at x: already in the model
    const contact::SdfEval e1 = ob_.tool.eval_at(p + s.segment<3>(3 * v), ob_.position);
    if (e1.phi >= ob_.delta) continue;
    NodeModelTerm t;
    t.node = v;
    t.a = ob_.kappa * (e0.phi - ob_.delta) * e0.grad;
    t.H = ob_.kappa * e0.grad * e0.grad.transpose();
    out.push_back(t);
  }
}

void ContactForm::add_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const {
  const auto [lo, hi] = part_.range(m_.nodes());
  for (int v = lo; v < hi; ++v) {
    if (m_.orphan()[v]) continue;
    const Eigen::Vector3d p = x.segment<3>(3 * v);
    const contact::SdfEval e = ob_.tool.eval_at(p, ob_.position);
    if (e.phi < ob_.delta) g.segment<3>(3 * v) += contact::penalty_energy(e, ob_.kappa, ob_.delta).gradient;
    if (!ob_.lag.empty() && ob_.mu > 0 && ob_.lag[v].normal_force > 0)
      g.segment<3>(3 * v) += contact::friction_potential(p, ob_.lag[v], ob_.mu, ob_.eps).gradient;
  }
}

void ContactForm::add_hessian(const Eigen::VectorXd& x, HessianSink& sink) const {
  const auto [lo, hi] = part_.range(m_.nodes());
  for (int v = lo; v < hi; ++v) {
    if (m_.orphan()[v]) continue;
    const Eigen::Vector3d p = x.segment<3>(3 * v);
    const contact::SdfEval e = ob_.tool.eval_at(p, ob_.position);
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    bool any = false;
    if (e.phi < ob_.delta) {
      // exact, or its Gauss–Newton (PSD) part in the projected retry (see the constructor)
      const contact::HessianMode hm = psd_ ? contact::HessianMode::PSD : contact::HessianMode::EXACT;
      H += contact::penalty_energy(e, ob_.kappa, ob_.delta, hm).hessian;
      any = true;
    }
    if (!ob_.lag.empty() && ob_.mu > 0 && ob_.lag[v].normal_force > 0) {
      H += contact::friction_potential(p, ob_.lag[v], ob_.mu, ob_.eps, contact::HessianMode::PSD).hessian;
      any = true;
    }
    if (!any) continue;
    const int d[3] = {3 * v, 3 * v + 1, 3 * v + 2};
    sink.add(d, 3, H.data());
  }
}

double ContactForm::penalty_energy(const Eigen::VectorXd& x) const {
  double s = 0.0;
  for (int v = 0; v < m_.nodes(); ++v)
    if (!m_.orphan()[v])
      s += contact::penalty_energy(ob_.tool.eval_at(x.segment<3>(3 * v), ob_.position), ob_.kappa, ob_.delta).value;
  return s;
}

double ContactForm::friction_energy(const Eigen::VectorXd& x) const {
  double s = 0.0;
  if (ob_.lag.empty() || ob_.mu <= 0) return s;
  for (int v = 0; v < m_.nodes(); ++v)
    if (!m_.orphan()[v] && ob_.lag[v].normal_force > 0)
      s += contact::friction_potential(x.segment<3>(3 * v), ob_.lag[v], ob_.mu, ob_.eps).value;
  return s;
}

Eigen::Vector3d ContactForm::force_on_obstacle(const Eigen::VectorXd& x) const {
  Eigen::Vector3d F = Eigen::Vector3d::Zero();
  for (int v = 0; v < m_.nodes(); ++v) {
    if (m_.orphan()[v]) continue;
    const Eigen::Vector3d p = x.segment<3>(3 * v);
    const contact::SdfEval e = ob_.tool.eval_at(p, ob_.position);
    if (e.phi < ob_.delta) F += contact::penalty_energy(e, ob_.kappa, ob_.delta).gradient;
    if (!ob_.lag.empty() && ob_.mu > 0 && ob_.lag[v].normal_force > 0)
      F += contact::friction_potential(p, ob_.lag[v], ob_.mu, ob_.eps).gradient;
  }
  return F;
}

double NodalSpringForm::value(const Eigen::VectorXd& x) const {
  const auto [lo, hi] = part_.range(static_cast<int>(k_.size()));
  double s = 0.0;
  for (int v = lo; v < hi; ++v) s += 0.5 * k_[v] * (x.segment<3>(3 * v) - xhat_.segment<3>(3 * v)).squaredNorm();
  return s;
}

void NodalSpringForm::add_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const {
  const auto [lo, hi] = part_.range(static_cast<int>(k_.size()));
  for (int v = lo; v < hi; ++v) g.segment<3>(3 * v) += k_[v] * (x.segment<3>(3 * v) - xhat_.segment<3>(3 * v));
}

void NodalSpringForm::add_hessian(const Eigen::VectorXd&, HessianSink& sink) const {
  const auto [lo, hi] = part_.range(static_cast<int>(k_.size()));
  for (int v = lo; v < hi; ++v) {
    if (k_[v] == 0.0) continue;
    const Eigen::Matrix3d H = k_[v] * Eigen::Matrix3d::Identity();
    const int d[3] = {3 * v, 3 * v + 1, 3 * v + 2};
    sink.add(d, 3, H.data());
  }
}

std::vector<std::vector<int>> node_adjacency(const ShellModel& model) {
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(model.nodes()));
  for (int v = 0; v < model.nodes(); ++v) adj[v].push_back(v);
  for (int f = 0; f < model.faces(); ++f) {
    std::vector<int> s;
    if (model.wide()) {
      const auto& w = model.wide_nodes(f);
      s.assign(w.begin(), w.end());
    } else {
      const std::array<int, 6> n = model.stencil_nodes(f);
      s.assign(n.begin(), n.end());
    }
    for (int a : s)
      if (a >= 0)
        for (int b : s)
          if (b >= 0) adj[a].push_back(b);
  }
  for (auto& a : adj) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
  }
  return adj;
}

}  // namespace tearlab::fem
