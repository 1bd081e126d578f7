// tearlab::fem — self-contact of the shell (formulas in fem/self_contact.hpp).
#include "fem/self_contact.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>

#include "contact/pair_repulsion.hpp"
#include "contact/point_edge_repulsion.hpp"

namespace tearlab::fem {

namespace {

Eigen::Matrix3Xd as_points(const Eigen::VectorXd& x) {
  return Eigen::Map<const Eigen::Matrix3Xd>(x.data(), 3, x.size() / 3);
}

template <class T>
std::vector<T> sorted_union(const std::vector<T>& a, const std::vector<T>& b) {
  std::vector<T> r;
  r.reserve(a.size() + b.size());
  std::set_union(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(r));
  return r;
}

}  // namespace

bool SelfContactList::includes(const SelfContactList& o) const {
  return std::includes(pairs.begin(), pairs.end(), o.pairs.begin(), o.pairs.end()) &&
         std::includes(edges.begin(), edges.end(), o.edges.begin(), o.edges.end());
}

void SelfContactList::merge(const SelfContactList& o) {
  pairs = sorted_union(pairs, o.pairs);
  edges = sorted_union(edges, o.edges);
}

std::vector<std::pair<int, int>> SelfContactList::couplings() const {
  std::vector<std::pair<int, int>> c;
  c.reserve(pairs.size() + 2 * edges.size());
  for (const auto& q : pairs) c.emplace_back(q.i, q.j);
  for (const auto& t : edges) {
    c.emplace_back(t[0], t[1]);
    c.emplace_back(t[0], t[2]);
  }
  return c;
}

SelfContact::SelfContact(const ShellModel& model, SelfContactParams params) : m_(model), p_(params) {
  if (!(p_.range >= 0) || !(p_.stiffness >= 0) || !(p_.skin >= 0))
    throw std::invalid_argument("self-contact: range, stiffness and skin must be >= 0");
  for (int f = 0; f < model.faces(); ++f) {
    const auto& t = model.face(f);
    for (int k = 0; k < 3; ++k) edges_.push_back({std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])});
  }
  std::sort(edges_.begin(), edges_.end());
  edges_.erase(std::unique(edges_.begin(), edges_.end()), edges_.end());
  face_edges_.resize(static_cast<std::size_t>(model.faces()));
  for (int f = 0; f < model.faces(); ++f) {
    const auto& t = model.face(f);
    for (int k = 0; k < 3; ++k) {
      const std::array<int, 2> e{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])};
      face_edges_[f][k] = static_cast<int>(std::lower_bound(edges_.begin(), edges_.end(), e) - edges_.begin());
    }
  }
  if (!p_.enabled()) return;
  // the terms that would hold energy at rest
  const SelfContactList rest = search(model.reference_positions(), p_.range, false);
  excl_ = contact::ExclusionList::from_pairs(model.nodes(), rest.pairs);
  const auto NE = static_cast<std::uint64_t>(edges_.size());
  for (const auto& t : rest.edges) {
    const std::array<int, 2> e{t[1], t[2]};
    const auto id = static_cast<std::uint64_t>(std::lower_bound(edges_.begin(), edges_.end(), e) - edges_.begin());
    excl_edges_.push_back(static_cast<std::uint64_t>(t[0]) * NE + id);
  }
  std::sort(excl_edges_.begin(), excl_edges_.end());
}

SelfContactList SelfContact::search(const Eigen::VectorXd& x, double cutoff, bool exclude) const {
  SelfContactList out;
  const int N = m_.nodes();
  const int NE = static_cast<int>(edges_.size());
  const std::vector<char>& orphan = m_.orphan();
  bool any_orphan = false;
  for (char o : orphan) any_orphan = any_orphan || o != 0;
  contact::PairPredicate skip;
  if (any_orphan) skip = [&orphan](int i, int j) { return orphan[i] != 0 || orphan[j] != 0; };
  const Eigen::Matrix3Xd X = as_points(x);
  out.pairs = finder_.find(X, cutoff, exclude ? &excl_ : nullptr, skip);

  // node-edge terms: nodes against the midpoints of the alive edges, within cutoff + half the
  // longest edge (a node within `cutoff` of an edge's line inside its span is that close to it)
  std::vector<char> alive(static_cast<std::size_t>(NE), 0);
  for (int f = 0; f < m_.faces(); ++f)
    if (m_.alive(f))
      for (int e : face_edges_[f]) alive[e] = 1;
  Eigen::Matrix3Xd P(3, N + NE);
  P.leftCols(N) = X;
  double lmax = 0;
  for (int e = 0; e < NE; ++e) {
    const Eigen::Vector3d a = X.col(edges_[e][0]), b = X.col(edges_[e][1]);
    P.col(N + e) = 0.5 * (a + b);
    if (alive[e]) lmax = std::max(lmax, (b - a).norm());
  }
  if (lmax <= 0) return out;
  const std::vector<contact::IndexPair> cand =
      finder_.find(P, cutoff + 0.5 * lmax, nullptr, [N](int i, int j) { return !(i < N && j >= N); });
  const auto NEu = static_cast<std::uint64_t>(NE);
  for (const auto& c : cand) {
    const int p = c.i, e = c.j - N;
    if (!alive[e] || orphan[p]) continue;
    const int a = edges_[e][0], b = edges_[e][1];
    if (p == a || p == b) continue;
    if (exclude && std::binary_search(excl_edges_.begin(), excl_edges_.end(), static_cast<std::uint64_t>(p) * NEu + e))
      continue;
    const Eigen::Vector3d q = X.col(p) - X.col(a), ev = X.col(b) - X.col(a);
    const double ee = ev.squaredNorm(), qe = q.dot(ev);
    if (!(ee > 0)) continue;
    const double s = qe / ee, u = q.squaredNorm() - qe * qe / ee;
    if (s > 0 && s < 1 && u < cutoff * cutoff) {
      out.edges.push_back({p, a, b});
    } else if (!exclude) {
      // at rest: also a node within the cutoff of the segment's end (the closest point of the
      // closed segment), whose pair with that end is excluded too; the weight w(s) that hands the
      // term over to the pair terms there hands it over to nothing (fem/self_contact.hpp)
      const double sc = std::clamp(s, 0.0, 1.0);
      if ((q - sc * ev).squaredNorm() < cutoff * cutoff) out.edges.push_back({p, a, b});
    }
  }
  std::sort(out.edges.begin(), out.edges.end());
  return out;
}

SelfContactList SelfContact::list(const Eigen::VectorXd& x, double cutoff) const {
  if (!p_.enabled()) return {};
  return search(x, cutoff, true);
}

double SelfContact::energy(const Eigen::VectorXd& x) const {
  const SelfContactList l = list(x, p_.range);
  return SelfContactForm(l, p_, Partition{}).value(x);
}

void SelfContact::add_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const {
  const SelfContactList l = list(x, p_.range);
  SelfContactForm(l, p_, Partition{}).add_gradient(x, g);
}

double SelfContactForm::value(const Eigen::VectorXd& x) const {
  double s = 0;
  const auto [lo, hi] = part_.range(static_cast<int>(list_.pairs.size()));
  for (int k = lo; k < hi; ++k) {
    const contact::IndexPair& q = list_.pairs[static_cast<std::size_t>(k)];
    s += contact::pair_repulsion_energy(x.segment<3>(3 * q.i), x.segment<3>(3 * q.j), p_.stiffness, p_.range);
  }
  const auto [elo, ehi] = part_.range(static_cast<int>(list_.edges.size()));
  for (int k = elo; k < ehi; ++k) {
    const auto& t = list_.edges[static_cast<std::size_t>(k)];
    s += contact::point_edge_repulsion_energy(x.segment<3>(3 * t[0]), x.segment<3>(3 * t[1]), x.segment<3>(3 * t[2]),
                                              p_.stiffness, p_.range);
  }
  return s;
}

void SelfContactForm::add_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const {
  const auto [lo, hi] = part_.range(static_cast<int>(list_.pairs.size()));
  for (int k = lo; k < hi; ++k) {
    const contact::IndexPair& q = list_.pairs[static_cast<std::size_t>(k)];
    const Eigen::Vector3d f =
        contact::pair_repulsion_force(x.segment<3>(3 * q.i), x.segment<3>(3 * q.j), p_.stiffness, p_.range);
    g.segment<3>(3 * q.i) -= f;  // gradient = minus the force
    g.segment<3>(3 * q.j) += f;
  }
  const auto [elo, ehi] = part_.range(static_cast<int>(list_.edges.size()));
  for (int k = elo; k < ehi; ++k) {
    const auto& t = list_.edges[static_cast<std::size_t>(k)];
    const contact::PointEdgePotential pe =
        contact::point_edge_repulsion(x.segment<3>(3 * t[0]), x.segment<3>(3 * t[1]), x.segment<3>(3 * t[2]),
                                      p_.stiffness, p_.range, contact::HessianMode::EXACT, false);
    for (int n = 0; n < 3; ++n) g.segment<3>(3 * t[n]) += pe.gradient.segment<3>(3 * n);
  }
}

// Every listed term adds its block, a zero one outside the range: the matrix's structure is that
// of the list, so that a term coming into range does not add a nonzero to an assembled matrix
// (PETSc's distributed AIJ fixes its off-process columns at the first assembly).
void SelfContactForm::add_hessian(const Eigen::VectorXd& x, HessianSink& sink) const {
  const contact::HessianMode hm = psd_ ? contact::HessianMode::PSD : contact::HessianMode::EXACT;
  const auto [lo, hi] = part_.range(static_cast<int>(list_.pairs.size()));
  for (int k = lo; k < hi; ++k) {
    const contact::IndexPair& q = list_.pairs[static_cast<std::size_t>(k)];
    const Eigen::Vector3d xi = x.segment<3>(3 * q.i), xj = x.segment<3>(3 * q.j);
    const contact::PairPotential pp = contact::pair_repulsion(xi, xj, p_.stiffness, p_.range, hm);
    const int d[6] = {3 * q.i, 3 * q.i + 1, 3 * q.i + 2, 3 * q.j, 3 * q.j + 1, 3 * q.j + 2};
    sink.add(d, 6, pp.hessian.data());
  }
  const auto [elo, ehi] = part_.range(static_cast<int>(list_.edges.size()));
  for (int k = elo; k < ehi; ++k) {
    const auto& t = list_.edges[static_cast<std::size_t>(k)];
    const contact::PointEdgePotential pe = contact::point_edge_repulsion(
        x.segment<3>(3 * t[0]), x.segment<3>(3 * t[1]), x.segment<3>(3 * t[2]), p_.stiffness, p_.range, hm);
    int d[9];
    for (int n = 0; n < 3; ++n)
      for (int c = 0; c < 3; ++c) d[3 * n + c] = 3 * t[n] + c;
    sink.add(d, 9, pe.hessian.data());
  }
}

}  // namespace tearlab::fem
