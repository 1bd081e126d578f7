#include "fem/shell_model.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <deque>
#include <stdexcept>
#include <unordered_map>

namespace tearlab::fem {

namespace {
std::uint64_t edge_key(int a, int b) {
  const auto lo = static_cast<std::uint64_t>(std::min(a, b)), hi = static_cast<std::uint64_t>(std::max(a, b));
  return (hi << 32) | lo;
}
}  // namespace

ShellModel::ShellModel(ShellMesh mesh, ShellParams params, std::vector<Support> supports, std::vector<Load> loads)
    : mesh_(std::move(mesh)), params_(params), supports_(std::move(supports)), loads_(std::move(loads)) {
  if (!(params_.thickness > 0)) throw std::invalid_argument("shell: thickness must be > 0");
  quad_ = thickness_quadrature(params_.rule, params_.points, params_.thickness);
  for (const auto& t : mesh_.tris)
    for (int v : t)
      if (v < 0 || v >= nodes()) throw std::invalid_argument("shell: face refers to a node that does not exist");
  for (const auto& s : supports_) (void)group_nodes(s.group);
  for (const auto& l : loads_)
    if (l.kind == LoadKind::PointForce || l.kind == LoadKind::EdgeForce || l.kind == LoadKind::EdgeMoment)
      (void)group_nodes(l.group);
  X_ref_ = Eigen::Map<const Eigen::VectorXd>(mesh_.X.data(), dofs());
  build_topology();
  alive_.assign(static_cast<std::size_t>(faces()), 1);
  orphan_.assign(static_cast<std::size_t>(nodes()), 1);
  node_faces_.assign(static_cast<std::size_t>(nodes()), 0);
  for (const auto& t : mesh_.tris)
    for (int v : t) {
      orphan_[v] = 0;
      ++node_faces_[v];
    }
  frozen_ = reference_positions();
  classify_edges();
  ref_.resize(static_cast<std::size_t>(faces()));
  if (wide()) {
    wide_nodes_.assign(static_cast<std::size_t>(faces()), {});
    wide_W_.assign(static_cast<std::size_t>(faces()), WideWeights::Zero());
  }
  for (int f = 0; f < faces(); ++f) rebuild_reference(f);
  state_.assign(static_cast<std::size_t>(faces()), std::vector<PointState>(quad_.z.size()));

  // Dirichlet data
  const int n = dofs();
  fixed_mask_.assign(static_cast<std::size_t>(n), 0);
  fixed_value0_ = reference_positions();
  fixed_dir_ = Eigen::VectorXd::Zero(n);
  for (const auto& s : supports_) {
    const std::vector<int> g = group_nodes(s.group);
    for (int v : g) {
      switch (s.kind) {
        case SupportKind::Pinned:
        case SupportKind::Clamped:
          for (int c = 0; c < 3; ++c) fixed_mask_[3 * v + c] = 1;
          break;
        case SupportKind::Symmetry:
        case SupportKind::Fix:
          for (int c = 0; c < 3; ++c)
            if (s.vec[c] != 0.0) fixed_mask_[3 * v + c] = 1;
          break;
        case SupportKind::Displacement:
          for (int c = 0; c < 3; ++c) {
            if (!s.components[c]) continue;
            fixed_mask_[3 * v + c] = 1;
            fixed_dir_[3 * v + c] = s.vec[c];
          }
          break;
        case SupportKind::Rotation:
          break;
      }
    }
  }

  // loads at lambda = 1
  f_ext_ = Eigen::VectorXd::Zero(n);
  for (const auto& l : loads_) {
    switch (l.kind) {
      case LoadKind::PointForce: {
        const std::vector<int> g = group_nodes(l.group);
        for (int v : g) f_ext_.segment<3>(3 * v) += l.vec / static_cast<double>(g.size());
        break;
      }
      case LoadKind::EdgeForce:
        for (const auto& [f, i] : group_boundary_edges(l.group)) {
          const int a = mesh_.tris[f][(i + 1) % 3], b = mesh_.tris[f][(i + 2) % 3];
          const double len = (mesh_.X.col(a) - mesh_.X.col(b)).norm();
          f_ext_.segment<3>(3 * a) += 0.5 * len * l.vec;
          f_ext_.segment<3>(3 * b) += 0.5 * len * l.vec;
        }
        break;
      case LoadKind::EdgeMoment: {
        const std::vector<std::pair<int, int>> edges = group_boundary_edges(l.group);
        if (edges.empty())
          throw std::invalid_argument("shell: the edge moment's node group \"" + l.group +
                                      "\" contains no boundary edge (both nodes of a free edge in the group)");
        for (const auto& [f, i] : edges) {
          const auto& t = mesh_.tris[f];
          MomentEdge me;
          me.face = f;
          me.nodes = {t[(i + 1) % 3], t[(i + 2) % 3], t[i]};
          const Eigen::Vector3d xa = mesh_.X.col(me.nodes[0]), xb = mesh_.X.col(me.nodes[1]);
          me.mL = l.value * (xb - xa).norm();
          me.axis = (xb - xa).normalized();
          me.n_c = (xb - xa).cross(Eigen::Vector3d(mesh_.X.col(me.nodes[2])) - xa).normalized();
          moment_edges_.push_back(me);
        }
        break;
      }
      case LoadKind::Pressure:
      case LoadKind::BodyForce: {
        // faces with all three nodes in the group (every face without a group or for "all")
        std::vector<char> in(static_cast<std::size_t>(nodes()), 1);
        if (!l.group.empty() && l.group != "all") {
          std::fill(in.begin(), in.end(), 0);
          for (int v : group_nodes(l.group)) in[static_cast<std::size_t>(v)] = 1;
        }
        for (int f = 0; f < faces(); ++f) {
          const auto& t = mesh_.tris[f];
          if (!in[static_cast<std::size_t>(t[0])] || !in[static_cast<std::size_t>(t[1])] ||
              !in[static_cast<std::size_t>(t[2])])
            continue;
          const Eigen::Vector3d fv = l.kind == LoadKind::Pressure
                                         ? Eigen::Vector3d(l.value * ref_[f].area * ref_[f].normal)
                                         : Eigen::Vector3d(params_.thickness * ref_[f].area * l.vec);
          for (int v : mesh_.tris[f]) f_ext_.segment<3>(3 * v) += fv / 3.0;
        }
        break;
      }
    }
  }
}

std::array<Eigen::Vector3d, 3> ShellModel::moment_edge_positions(int k, const Eigen::VectorXd& x) const {
  const MomentEdge& me = moment_edges_[static_cast<std::size_t>(k)];
  return {x.segment<3>(3 * me.nodes[0]), x.segment<3>(3 * me.nodes[1]), x.segment<3>(3 * me.nodes[2])};
}

double ShellModel::moment_work_increment(const Eigen::VectorXd& x) const {
  double w = 0;
  for (std::size_t k = 0; k < moment_edges_.size(); ++k) {
    const MomentEdge& me = moment_edges_[k];
    if (!alive(me.face)) continue;
    w += me.mL * (edge_rotation(moment_edge_positions(static_cast<int>(k), x), me.n_c, me.theta_c) - me.theta_c);
  }
  return w;
}

void ShellModel::commit_moment_edges(const Eigen::VectorXd& x) {
  for (std::size_t k = 0; k < moment_edges_.size(); ++k) {
    MomentEdge& me = moment_edges_[k];
    if (!alive(me.face)) continue;
    const std::array<Eigen::Vector3d, 3> p = moment_edge_positions(static_cast<int>(k), x);
    me.theta_c = edge_rotation(p, me.n_c, me.theta_c);
    const Eigen::Vector3d n = (p[1] - p[0]).cross(p[2] - p[0]).normalized();
    const Eigen::Vector3d q = n - n.dot(me.axis) * me.axis;
    if (q.norm() > 1e-6) me.n_c = q.normalized();  // else: n along the axis, the angle undefined
  }
}

double ShellModel::moment_force_scale() const {
  double s = 0;
  for (const MomentEdge& me : moment_edges_) s += std::pow(me.mL / ref_[static_cast<std::size_t>(me.face)].size, 2);
  return std::sqrt(s);
}

std::vector<std::pair<int, int>> ShellModel::group_boundary_edges(const std::string& g) const {
  std::vector<char> in(static_cast<std::size_t>(nodes()), 0);
  for (int v : group_nodes(g)) in[static_cast<std::size_t>(v)] = 1;
  std::vector<std::pair<int, int>> edges;
  for (int f = 0; f < faces(); ++f)
    for (int i = 0; i < 3; ++i)
      if (topo_[f].nb[i] < 0 && in[mesh_.tris[f][(i + 1) % 3]] && in[mesh_.tris[f][(i + 2) % 3]])
        edges.emplace_back(f, i);
  return edges;
}

std::vector<int> ShellModel::group_nodes(const std::string& g) const {
  const auto it = mesh_.groups.find(g);
  if (it == mesh_.groups.end()) throw std::invalid_argument("shell: no node group named \"" + g + "\"");
  return it->second;
}

void ShellModel::build_topology() {
  const int nf = faces();
  std::unordered_map<std::uint64_t, std::vector<std::pair<int, int>>> edges;
  edges.reserve(static_cast<std::size_t>(3 * nf));
  for (int f = 0; f < nf; ++f)
    for (int i = 0; i < 3; ++i)
      edges[edge_key(mesh_.tris[f][(i + 1) % 3], mesh_.tris[f][(i + 2) % 3])].push_back({f, i});
  for (const auto& [k, v] : edges)
    if (v.size() > 2) throw std::invalid_argument("shell: non-manifold mesh (an edge shared by three or more faces)");
  // orient consistently: breadth-first over each connected component
  std::vector<char> seen(static_cast<std::size_t>(nf), 0);
  for (int f0 = 0; f0 < nf; ++f0) {
    if (seen[f0]) continue;
    seen[f0] = 1;
    std::deque<int> queue{f0};
    while (!queue.empty()) {
      const int f = queue.front();
      queue.pop_front();
      for (int i = 0; i < 3; ++i) {
        const int a = mesh_.tris[f][(i + 1) % 3], b = mesh_.tris[f][(i + 2) % 3];
        for (const auto& [g, j] : edges[edge_key(a, b)]) {
          if (g == f || seen[g]) continue;
          // consistent: g traverses the edge b -> a
          const int ga = mesh_.tris[g][(j + 1) % 3];
          if (ga == a) {
            std::swap(mesh_.tris[g][1], mesh_.tris[g][2]);
          }
          seen[g] = 1;
          queue.push_back(g);
        }
      }
    }
  }
  // rebuild the map with the final orientation and fill neighbours
  edges.clear();
  for (int f = 0; f < nf; ++f)
    for (int i = 0; i < 3; ++i)
      edges[edge_key(mesh_.tris[f][(i + 1) % 3], mesh_.tris[f][(i + 2) % 3])].push_back({f, i});
  topo_.assign(static_cast<std::size_t>(nf), FaceTopology{});
  for (int f = 0; f < nf; ++f)
    for (int i = 0; i < 3; ++i) {
      const auto& v = edges[edge_key(mesh_.tris[f][(i + 1) % 3], mesh_.tris[f][(i + 2) % 3])];
      for (const auto& [g, j] : v)
        if (g != f) {
          if (mesh_.tris[g][(j + 1) % 3] == mesh_.tris[f][(i + 1) % 3])
            throw std::invalid_argument("shell: the surface is not orientable");
          topo_[f].nb[i] = g;
          topo_[f].opp[i] = mesh_.tris[g][j];
        }
    }
}

void ShellModel::classify_edges() {
  const int nf = faces();
  bc_ref_.assign(static_cast<std::size_t>(nf), {});
  rotation_support_.assign(static_cast<std::size_t>(nf), {-1, -1, -1});
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector3d x0 = mesh_.X.col(mesh_.tris[f][0]), x1 = mesh_.X.col(mesh_.tris[f][1]),
                          x2 = mesh_.X.col(mesh_.tris[f][2]);
    const Eigen::Vector3d n = ((x1 - x0).cross(x2 - x0)).normalized();
    for (int i = 0; i < 3; ++i) {
      EdgeBC& e = bc_ref_[f][i];
      e.rule = topo_[f].nb[i] >= 0 ? EdgeRule::Interior : EdgeRule::Free;
      if (e.rule == EdgeRule::Interior) continue;
      const int a = mesh_.tris[f][(i + 1) % 3], b = mesh_.tris[f][(i + 2) % 3];
      for (std::size_t s = 0; s < supports_.size(); ++s) {
        const Support& sp = supports_[s];
        if (sp.kind != SupportKind::Clamped && sp.kind != SupportKind::Symmetry && sp.kind != SupportKind::Rotation)
          continue;
        const auto& g = mesh_.groups.at(sp.group);
        if (std::find(g.begin(), g.end(), a) == g.end() || std::find(g.begin(), g.end(), b) == g.end()) continue;
        if (sp.kind == SupportKind::Symmetry) {
          e.rule = EdgeRule::Symmetry;
          e.vec = sp.vec.normalized();
        } else {
          e.rule = EdgeRule::Clamped;
          e.vec = n;
          if (sp.kind == SupportKind::Rotation) rotation_support_[f][i] = static_cast<int>(s);
        }
      }
    }
  }
}

void ShellModel::rebuild_reference(int f) {
  const Eigen::VectorXd& X = reference_positions();
  if (wide()) {
    build_wide_stencil(f);
    ref_[f] = make_wide_face_reference(gather_wide(f, X), bc_ref_[f], wide_W_[static_cast<std::size_t>(f)]);
    return;
  }
  ref_[f] = make_face_reference(gather(f, X), bc_ref_[f], params_.bending);
}

// The shared-gradient stencil of face f (fem/bending_shared_gradient.hpp): for each interior edge,
// the least-squares gradient at its midpoint over the edge's point set (sorted by node index, in the
// edge's canonical frame, so that both faces of the edge compute the same one), mapped to the face's
// edge vectors and weighted into W.
void ShellModel::build_wide_stencil(int f) {
  auto& slots = wide_nodes_[static_cast<std::size_t>(f)];
  WideWeights& W = wide_W_[static_cast<std::size_t>(f)];
  const auto& t = mesh_.tris[static_cast<std::size_t>(f)];
  slots.fill(-1);
  W.setZero();
  for (int k = 0; k < 3; ++k) slots[static_cast<std::size_t>(k)] = t[static_cast<std::size_t>(k)];
  auto slot_of = [&](int node) {
    for (int k = 0; k < kWideNodes; ++k) {
      if (slots[static_cast<std::size_t>(k)] == node) return k;
      if (slots[static_cast<std::size_t>(k)] < 0) {
        slots[static_cast<std::size_t>(k)] = node;
        return k;
      }
    }
    throw std::logic_error("shell: a shared-gradient stencil needs more than 12 nodes");
  };
  auto X = [&](int v) -> Eigen::Vector3d { return mesh_.X.col(v); };
  auto normal = [&](int g) {
    const auto& u = mesh_.tris[static_cast<std::size_t>(g)];
    return Eigen::Vector3d((X(u[1]) - X(u[0])).cross(X(u[2]) - X(u[0])).normalized());
  };
  const Eigen::Vector3d E[2] = {X(t[1]) - X(t[0]), X(t[2]) - X(t[0])};
  for (int i = 0; i < 3; ++i) {
    if (bc_ref_[static_cast<std::size_t>(f)][static_cast<std::size_t>(i)].rule != EdgeRule::Interior) continue;
    const int g = topo_[static_cast<std::size_t>(f)].nb[static_cast<std::size_t>(i)];
    const int A = t[static_cast<std::size_t>((i + 1) % 3)], B = t[static_cast<std::size_t>((i + 2) % 3)];
    std::vector<int> S = {A, B, t[static_cast<std::size_t>(i)], topo_[static_cast<std::size_t>(f)].opp[static_cast<std::size_t>(i)]};
    for (int side : {f, g})
      for (int k = 0; k < 3; ++k) {
        const FaceTopology& tp = topo_[static_cast<std::size_t>(side)];
        const int other = tp.nb[static_cast<std::size_t>(k)];
        if (other < 0 || other == f || other == g) continue;
        S.push_back(tp.opp[static_cast<std::size_t>(k)]);
      }
    std::sort(S.begin(), S.end());
    S.erase(std::unique(S.begin(), S.end()), S.end());
    const int lo = std::min(A, B), hi = std::max(A, B);
    const Eigen::Vector3d tau = (X(hi) - X(lo)).normalized();
    const Eigen::Vector3d nu = (normal(f) + normal(g)).normalized();
    const Eigen::Vector3d mu = nu.cross(tau).normalized();
    const Eigen::Vector3d M = 0.5 * (X(A) + X(B));
    std::vector<Eigen::Vector3d> P;
    for (int v : S) P.push_back(X(v));
    std::vector<double> wt, wm;
    edge_gradient_weights(P, M, tau, mu, (X(B) - X(A)).norm(), wt, wm);
    for (std::size_t j = 0; j < S.size(); ++j) {
      const int k = slot_of(S[j]);
      for (int a = 0; a < 2; ++a) {
        const double c = wt[j] * E[a].dot(tau) + wm[j] * E[a].dot(mu);
        for (int r = 0; r < 3; ++r) W(r, k) += shared_gradient_coefficient(r, i, a) * c;
      }
    }
  }
  // A free edge belongs to this face alone: its mid-side gradient is the least-squares quadratic's
  // over the nodes the face reads already (consistent at the boundary too; the zero-moment
  // condition then holds weakly). Where that fit is not possible (fewer than six nodes, or badly
  // conditioned), the edge adds nothing (the face's own gradient).
  std::vector<int> S;
  for (int v : slots)
    if (v >= 0) S.push_back(v);
  std::sort(S.begin(), S.end());
  for (int i = 0; i < 3; ++i) {
    if (bc_ref_[static_cast<std::size_t>(f)][static_cast<std::size_t>(i)].rule != EdgeRule::Free) continue;
    const int A = t[static_cast<std::size_t>((i + 1) % 3)], B = t[static_cast<std::size_t>((i + 2) % 3)];
    const Eigen::Vector3d tau = (X(B) - X(A)).normalized();
    const Eigen::Vector3d mu = normal(f).cross(tau).normalized();
    std::vector<Eigen::Vector3d> P;
    for (int v : S) P.push_back(X(v));
    std::vector<double> wt, wm;
    if (!edge_gradient_weights(P, 0.5 * (X(A) + X(B)), tau, mu, (X(B) - X(A)).norm(), wt, wm)) continue;
    for (std::size_t j = 0; j < S.size(); ++j) {
      const int k = slot_of(S[j]);
      for (int a = 0; a < 2; ++a) {
        const double c = wt[j] * E[a].dot(tau) + wm[j] * E[a].dot(mu);
        for (int r = 0; r < 3; ++r) W(r, k) += shared_gradient_coefficient(r, i, a) * c;
      }
    }
  }
}

WidePositions ShellModel::gather_wide(int f, const Eigen::VectorXd& x) const {
  const auto& s = wide_nodes_[static_cast<std::size_t>(f)];
  WidePositions p;
  for (int k = 0; k < kWideNodes; ++k)
    p[static_cast<std::size_t>(k)] = x.segment<3>(3 * (s[static_cast<std::size_t>(k)] >= 0 ? s[static_cast<std::size_t>(k)] : s[0]));
  return p;
}

FaceValue ShellModel::face_value(int f, const Eigen::VectorXd& x, double lambda, const J2Material& material,
                                 bool need_states) const {
  FaceValue v;
  if (wide()) {
    WideElementResult r = wide_shell_element(ref_[static_cast<std::size_t>(f)], wide_W_[static_cast<std::size_t>(f)],
                                             material, quad_, gather_wide(f, x), edge_bc(f, lambda),
                                             state_[static_cast<std::size_t>(f)], EvalLevel::Value, need_states);
    v = {r.U, r.elastic, r.dissipation, r.eps_m, r.kappa, std::move(r.updated)};
  } else {
    ElementResult r = shell_element(ref_[static_cast<std::size_t>(f)], material, quad_, gather(f, x), edge_bc(f, lambda),
                                    state_[static_cast<std::size_t>(f)], EvalLevel::Value, need_states);
    v = {r.U, r.elastic, r.dissipation, r.eps_m, r.kappa, std::move(r.updated)};
  }
  return v;
}

int ShellModel::alive_faces() const {
  return static_cast<int>(std::count(alive_.begin(), alive_.end(), 1));
}

std::array<EdgeBC, 3> ShellModel::edge_bc(int f, double lambda) const {
  std::array<EdgeBC, 3> bc = bc_ref_[f];
  for (int i = 0; i < 3; ++i) {
    const int s = rotation_support_[f][i];
    if (s < 0) continue;
    const Support& sp = supports_[static_cast<std::size_t>(s)];
    bc[i].vec = Eigen::AngleAxisd(lambda * sp.angle, sp.vec.normalized()) * bc[i].vec;
  }
  return bc;
}

std::array<int, 6> ShellModel::stencil_nodes(int f) const {
  const auto& t = mesh_.tris[f];
  std::array<int, 6> s{t[0], t[1], t[2], -1, -1, -1};
  for (int i = 0; i < 3; ++i)
    if (bc_ref_[f][i].rule == EdgeRule::Interior) s[3 + i] = topo_[f].opp[i];
  return s;
}

StencilPositions ShellModel::gather(int f, const Eigen::VectorXd& x) const {
  const std::array<int, 6> s = stencil_nodes(f);
  StencilPositions p;
  for (int k = 0; k < 6; ++k) p[k] = x.segment<3>(3 * (s[k] >= 0 ? s[k] : s[0]));
  return p;
}

std::vector<char> ShellModel::constrained_mask() const {
  std::vector<char> m = fixed_mask_;
  for (int v = 0; v < nodes(); ++v)
    if (orphan_[v])
      for (int c = 0; c < 3; ++c) m[3 * v + c] = 1;
  return m;
}

void ShellModel::apply_dirichlet(double lambda, Eigen::VectorXd& x) const {
  for (int d = 0; d < dofs(); ++d)
    if (fixed_mask_[d]) x[d] = fixed_value0_[d] + lambda * fixed_dir_[d];
  for (int v = 0; v < nodes(); ++v)
    if (orphan_[v]) x.segment<3>(3 * v) = frozen_.segment<3>(3 * v);
}


bool ShellModel::delete_face(int f, const Eigen::VectorXd& x) {
  if (!alive_[f]) return false;
  alive_[f] = 0;
  const std::array<int, 3> former_nb = topo_[f].nb;
  for (int i = 0; i < 3; ++i) {
    const int g = topo_[f].nb[i];
    if (g < 0) continue;
    for (int j = 0; j < 3; ++j)
      if (topo_[g].nb[j] == f) {
        topo_[g].nb[j] = -1;
        topo_[g].opp[j] = -1;
        bc_ref_[g][j].rule = EdgeRule::Free;
        rotation_support_[g][j] = -1;
      }
    if (!wide()) rebuild_reference(g);
    topo_[f].nb[i] = -1;
    topo_[f].opp[i] = -1;
  }
  if (wide()) {
    // the shared gradients of the edges of f's neighbours read f's nodes: rebuild every alive face
    // within two face steps of f (its neighbours and theirs)
    std::vector<int> near;
    for (int k = 0; k < 3; ++k) {
      const int g = former_nb[static_cast<std::size_t>(k)];
      if (g < 0) continue;
      near.push_back(g);
      for (int h : topo_[static_cast<std::size_t>(g)].nb)
        if (h >= 0) near.push_back(h);
    }
    std::sort(near.begin(), near.end());
    near.erase(std::unique(near.begin(), near.end()), near.end());
    for (int g : near)
      if (alive_[static_cast<std::size_t>(g)]) rebuild_reference(g);
  }
  for (int v : mesh_.tris[f]) {
    if (--node_faces_[v] == 0) {
      orphan_[v] = 1;
      frozen_.segment<3>(3 * v) = x.segment<3>(3 * v);
    }
  }
  return true;
}

Eigen::VectorXd ShellModel::lumped_mass(double density) const {
  Eigen::VectorXd m = Eigen::VectorXd::Zero(nodes());
  for (int f = 0; f < faces(); ++f)
    if (alive_[f])
      for (int v : mesh_.tris[f]) m[v] += density * params_.thickness * ref_[f].area / 3.0;
  return m;
}

ShellModel::RunState ShellModel::run_state() const {
  RunState s;
  s.alive = alive_;
  s.frozen = frozen_;
  s.points.reserve(state_.size() * quad_.z.size());
  for (const auto& pts : state_) s.points.insert(s.points.end(), pts.begin(), pts.end());
  return s;
}

void ShellModel::restore_run_state(const RunState& s) {
  const std::size_t np = quad_.z.size();
  if (s.alive.size() != alive_.size() || s.frozen.size() != frozen_.size() || s.points.size() != state_.size() * np)
    throw std::invalid_argument("shell: the run state is for another mesh or thickness rule");
  if (alive_faces() != faces()) throw std::invalid_argument("shell: a run state restores into an intact model only");
  for (int f = 0; f < faces(); ++f)
    if (!s.alive[static_cast<std::size_t>(f)]) delete_face(f, s.frozen);
  frozen_ = s.frozen;
  for (std::size_t f = 0; f < state_.size(); ++f)
    std::copy(s.points.begin() + static_cast<std::ptrdiff_t>(f * np),
              s.points.begin() + static_cast<std::ptrdiff_t>((f + 1) * np), state_[f].begin());
}

}  // namespace tearlab::fem
