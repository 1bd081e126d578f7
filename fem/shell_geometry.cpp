#include "fem/shell_geometry.hpp"

#include <cmath>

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

template <int O>
VecJet<N, O> midedge_normal_jet(const std::array<VecJet<N, O>, 6>& X, const VecJet<N, O>& nf, int i,
                                const EdgeBC& bc) {
  switch (bc.rule) {
    case EdgeRule::Interior: {
      const VecJet<N, O>& xa = X[edge_a(i)];
      const VecJet<N, O>& xb = X[edge_b(i)];
      const VecJet<N, O> ng = normalise(cross(xa - xb, X[3 + i] - xb));
      return normalise(nf + ng);
    }
    case EdgeRule::Free:
      return nf;
    case EdgeRule::Clamped:
      return constant_jet<N, O>(bc.vec);
    case EdgeRule::Symmetry: {
      // n_f - (n_f.p) p: linear in n_f, so J = (I - p p^T) J_nf, H likewise
      const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - bc.vec * bc.vec.transpose();
      VecJet<N, O> s;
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
  }
  return nf;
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

template <int O>
FundamentalFormsJetOf<O> forms_jet(const StencilPositions& x, const std::array<EdgeBC, 3>& bc) {
  const std::array<VecJet<N, O>, 6> X = {node_jet<N, O>(x[0], 0), node_jet<N, O>(x[1], 1), node_jet<N, O>(x[2], 2),
                                         node_jet<N, O>(x[3], 3), node_jet<N, O>(x[4], 4), node_jet<N, O>(x[5], 5)};
  const VecJet<N, O> e1 = X[1] - X[0], e2 = X[2] - X[0];
  const VecJet<N, O> nf = normalise(cross(e1, e2));
  const VecJet<N, O> n0 = midedge_normal_jet(X, nf, 0, bc[0]);
  const VecJet<N, O> n1 = midedge_normal_jet(X, nf, 1, bc[1]);
  const VecJet<N, O> n2 = midedge_normal_jet(X, nf, 2, bc[2]);
  const VecJet<N, O> d1 = n0 - n1, d2 = n0 - n2;
  return FundamentalFormsJetOf<O>{{dot(e1, e1), dot(e1, e2), dot(e2, e2)},
                                  {2.0 * dot(d1, e1), dot(d1, e2) + dot(d2, e1), 2.0 * dot(d2, e2)}};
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
