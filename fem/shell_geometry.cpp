#include "fem/shell_geometry.hpp"

#include <array>
#include <cmath>
#include <cstddef>

namespace tearlab::fem {

namespace {

constexpr int N = kStencilDofs;

// node index of the two ends of edge i (opposite v_i): v_{i+1} -> v_{i+2}
inline int edge_a(int i) { return (i + 1) % 3; }
inline int edge_b(int i) { return (i + 2) % 3; }

// Mid-edge normal of edge i from the face normal (value-only version).
Eigen::Vector3d midedge_normal(const StencilPositions& x, const Eigen::Vector3d& nf, int i, const EdgeBC& bc) {
  switch (bc.rule) {
    case EdgeRule::Interior: {
      const Eigen::Vector3d& xa = x[edge_a(i)];
      const Eigen::Vector3d& xb = x[edge_b(i)];
      const Eigen::Vector3d ng = ((xa - xb).cross(x[3 + i] - xb)).normalized();
      return (nf + ng).normalized();
    }
    case EdgeRule::Free:
      return nf;
    case EdgeRule::Clamped:
      return bc.vec;
    case EdgeRule::Symmetry:
      return (nf - nf.dot(bc.vec) * bc.vec).normalized();
  }
  return nf;
}

// The symmetry rule's mid-edge normal: n_f - (n_f . p) p normalised; linear in n_f, so
// J = (I - p p^T) J_nf, H likewise.
template <int M, int O>
VecJet<M, O> symmetry_normal_jet(const VecJet<M, O>& nf, const Eigen::Vector3d& p) {
  const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - p * p.transpose();
  VecJet<M, O> s;
  s.v = P * nf.v;
  s.J = P * nf.J;
  s.linear = false;
  if constexpr (O == 2)
    for (int r = 0; r < 3; ++r) {
      s.H[r].setZero();
      if (!nf.linear)
        for (int c = 0; c < 3; ++c) s.H[r] += P(r, c) * nf.H[c];
    }
  return normalise(s);
}

}  // namespace

Eigen::Vector3d face_normal(const StencilPositions& x) { return ((x[1] - x[0]).cross(x[2] - x[0])).normalized(); }

ScalarJet<9> edge_rotation_jet(const std::array<Eigen::Vector3d, 3>& x, const Eigen::Vector3d& n_c, double theta_c) {
  const VecJet<9> a = node_jet<9>(x[0], 0), b = node_jet<9>(x[1], 1), c = node_jet<9>(x[2], 2);
  const VecJet<9> e = b - a;
  const VecJet<9> t = normalise(e), n = normalise(cross(e, c - a));
  const VecJet<9> nc = constant_jet<9>(n_c);
  ScalarJet<9> r = atan2(dot(cross(n, nc), t), dot(n, nc));
  r.v += theta_c;
  return r;
}

double edge_rotation(const std::array<Eigen::Vector3d, 3>& x, const Eigen::Vector3d& n_c, double theta_c) {
  const Eigen::Vector3d e = x[1] - x[0];
  const Eigen::Vector3d t = e.normalized(), n = e.cross(x[2] - x[0]).normalized();
  return theta_c + std::atan2(n.cross(n_c).dot(t), n.dot(n_c));
}

FundamentalForms fundamental_forms(const StencilPositions& x, const std::array<EdgeBC, 3>& bc) {
  FundamentalForms f;
  const Eigen::Vector3d e1 = x[1] - x[0], e2 = x[2] - x[0];
  f.a = Eigen::Vector3d(e1.dot(e1), e1.dot(e2), e2.dot(e2));
  const Eigen::Vector3d nf = e1.cross(e2).normalized();
  const Eigen::Vector3d n0 = midedge_normal(x, nf, 0, bc[0]);
  const Eigen::Vector3d n1 = midedge_normal(x, nf, 1, bc[1]);
  const Eigen::Vector3d n2 = midedge_normal(x, nf, 2, bc[2]);
  f.b = Eigen::Vector3d(2.0 * (n0 - n1).dot(e1), (n0 - n1).dot(e2) + (n0 - n2).dot(e1), 2.0 * (n0 - n2).dot(e2));
  return f;
}

namespace {

// A jet over NS DOFs as one over NB >= NS DOFs: small DOF k is big DOF map[k].
template <int NB, int NS, int O, std::size_t K>
VecJet<NB, O> widen(const VecJet<NS, O>& a, const std::array<int, K>& map) {
  static_assert(K == NS, "one big DOF per small DOF");
  VecJet<NB, O> r{JetNoInit{}};
  r.v = a.v;
  r.J.setZero();
  for (int k = 0; k < NS; ++k) r.J.col(map[k]) = a.J.col(k);
  r.linear = a.linear;
  if constexpr (O == 2) {
    if (!a.linear)
      for (int c = 0; c < 3; ++c) {
        r.H[c].setZero();
        for (int j = 0; j < NS; ++j)
          for (int i = 0; i < NS; ++i) r.H[c](map[i], map[j]) = a.H[c](i, j);
      }
  }
  return r;
}

template <int NB, int NS, int O, std::size_t K>
ScalarJet<NB, O> widen(const ScalarJet<NS, O>& a, const std::array<int, K>& map) {
  static_assert(K == NS, "one big DOF per small DOF");
  ScalarJet<NB, O> r;
  r.v = a.v;
  for (int k = 0; k < NS; ++k) r.g[map[k]] = a.g[k];
  if constexpr (O == 2)
    for (int j = 0; j < NS; ++j)
      for (int i = 0; i < NS; ++i) r.H(map[i], map[j]) = a.H(i, j);
  return r;
}

// r += w a, a over NS DOFs, small DOF k being r's DOF map[k].
template <int NB, int NS, int O, std::size_t K>
void add_widened(ScalarJet<NB, O>& r, const ScalarJet<NS, O>& a, double w, const std::array<int, K>& map) {
  static_assert(K == NS, "one big DOF per small DOF");
  r.v += w * a.v;
  for (int k = 0; k < NS; ++k) r.g[map[k]] += w * a.g[k];
  if constexpr (O == 2)
    for (int j = 0; j < NS; ++j)
      for (int i = 0; i < NS; ++i) r.H(map[i], map[j]) += w * a.H(i, j);
}

template <std::size_t K>
std::array<int, K> first_dofs() {
  std::array<int, K> m{};
  for (std::size_t k = 0; k < K; ++k) m[k] = static_cast<int>(k);
  return m;
}

// The forms through the sparsity of their parts (profiled on a tearing run: the jets over all 18
// DOFs, zeroed, multiplied and copied, were about half of its time): the metric and the face
// normal read the face's 9 DOFs, the mid-edge normal of edge i those 9 and the 3 of the node
// across the edge (DOFs 9-11 of its 12-DOF jet, 9 + 3i.. of the stencil's). b is a sum of the six
// products n_i . e_k, each over the 12 DOFs of n_i, added into the stencil's 18 (a second profile:
// 18-DOF vector jets of the normals, zeroed and widened for the dot products, were still ~15 % of
// a tearing run):
//   b_11 = 2 (n_0 - n_1).e_1, b_12 = (n_0 - n_1).e_2 + (n_0 - n_2).e_1, b_22 = 2 (n_0 - n_2).e_2.
template <int O>
FundamentalFormsJetOf<O> forms_jet(const StencilPositions& x, const std::array<EdgeBC, 3>& bc) {
  constexpr int F = 9, E = 12;
  const std::array<VecJet<F, O>, 3> X = {node_jet<F, O>(x[0], 0), node_jet<F, O>(x[1], 1), node_jet<F, O>(x[2], 2)};
  const VecJet<F, O> e1 = X[1] - X[0], e2 = X[2] - X[0];
  const VecJet<F, O> nf = normalise(cross(e1, e2));
  const std::array<int, F> face = first_dofs<F>();
  const VecJet<E, O> nf12 = widen<E>(nf, face);
  const VecJet<E, O> e1_12 = widen<E>(e1, face), e2_12 = widen<E>(e2, face);
  FundamentalFormsJetOf<O> f{{widen<N>(dot(e1, e1), face), widen<N>(dot(e1, e2), face), widen<N>(dot(e2, e2), face)},
                             {ScalarJet<N, O>{}, ScalarJet<N, O>{}, ScalarJet<N, O>{}}};
  // weights of n_i . e_1 and n_i . e_2 in b_11, b_12, b_22
  constexpr double w1[3][3] = {{2, 1, 0}, {-2, 0, 0}, {0, -1, 0}};
  constexpr double w2[3][3] = {{0, 1, 2}, {0, -1, 0}, {0, 0, -2}};
  for (int i = 0; i < 3; ++i) {
    std::array<int, E> to_stencil = first_dofs<E>();
    for (int c = 0; c < 3; ++c) to_stencil[F + c] = 9 + 3 * i + c;
    VecJet<E, O> m;
    switch (bc[i].rule) {
      case EdgeRule::Interior: {
        const VecJet<E, O> xa = node_jet<E, O>(x[edge_a(i)], edge_a(i));
        const VecJet<E, O> xb = node_jet<E, O>(x[edge_b(i)], edge_b(i));
        const VecJet<E, O> xo = node_jet<E, O>(x[3 + i], 3);
        m = normalise(nf12 + normalise(cross(xa - xb, xo - xb)));
        break;
      }
      case EdgeRule::Free: m = nf12; break;
      case EdgeRule::Clamped: m = constant_jet<E, O>(bc[i].vec); break;
      case EdgeRule::Symmetry: m = symmetry_normal_jet(nf12, bc[i].vec); break;
    }
    const ScalarJet<E, O> p1 = dot(m, e1_12), p2 = dot(m, e2_12);
    for (int k = 0; k < 3; ++k) {
      if (w1[i][k] != 0) add_widened(f.b[k], p1, w1[i][k], to_stencil);
      if (w2[i][k] != 0) add_widened(f.b[k], p2, w2[i][k], to_stencil);
    }
  }
  return f;
}

}  // namespace

FundamentalFormsJet fundamental_forms_jet(const StencilPositions& x, const std::array<EdgeBC, 3>& bc) {
  return forms_jet<2>(x, bc);
}

FundamentalFormsGradient fundamental_forms_gradient(const StencilPositions& x, const std::array<EdgeBC, 3>& bc) {
  return forms_jet<1>(x, bc);
}

bool stencil_degenerate(const StencilPositions& x, const std::array<EdgeBC, 3>& bc, double rel_tol) {
  const Eigen::Vector3d e1 = x[1] - x[0], e2 = x[2] - x[0];
  const Eigen::Vector3d m = e1.cross(e2);
  if (!(m.norm() > rel_tol * (e1.squaredNorm() + e2.squaredNorm()))) return true;
  const Eigen::Vector3d nf = m.normalized();
  for (int i = 0; i < 3; ++i) {
    if (bc[i].rule == EdgeRule::Interior) {
      const Eigen::Vector3d& xa = x[edge_a(i)];
      const Eigen::Vector3d& xb = x[edge_b(i)];
      const Eigen::Vector3d mg = (xa - xb).cross(x[3 + i] - xb);
      if (!(mg.norm() > rel_tol * ((xa - xb).squaredNorm() + (x[3 + i] - xb).squaredNorm()))) return true;
      if (!((nf + mg.normalized()).norm() > rel_tol)) return true;
    } else if (bc[i].rule == EdgeRule::Symmetry) {
      if (!((nf - nf.dot(bc[i].vec) * bc[i].vec).norm() > rel_tol)) return true;
    }
  }
  return false;
}

}  // namespace tearlab::fem
