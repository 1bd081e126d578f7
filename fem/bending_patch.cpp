#include "fem/bending_patch.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/LU>

namespace tearlab::fem {

namespace {

constexpr int N = kStencilDofs;

inline int edge_a(int i) { return (i + 1) % 3; }
inline int edge_b(int i) { return (i + 2) % 3; }

Eigen::Vector3d ghost(const StencilPositions& x, int i, const EdgeBC& bc) {
  const Eigen::Vector3d &v = x[i], &a = x[edge_a(i)], &b = x[edge_b(i)];
  switch (bc.rule) {
    case EdgeRule::Interior:
      return x[3 + i];
    case EdgeRule::Free:
      return a + b - v;
    case EdgeRule::Symmetry:
      return v - 2.0 * (v - a).dot(bc.vec) * bc.vec;
    case EdgeRule::Clamped: {
      const Eigen::Vector3d m = bc.vec.cross(b - a).normalized();
      return v - 2.0 * (v - a).dot(m) * m;
    }
  }
  return x[3 + i];
}

template <int O>
VecJet<N, O> ghost_jet(const std::array<VecJet<N, O>, 6>& X, int i, const EdgeBC& bc) {
  const VecJet<N, O>&v = X[i], &a = X[edge_a(i)], &b = X[edge_b(i)];
  switch (bc.rule) {
    case EdgeRule::Interior:
      return X[3 + i];
    case EdgeRule::Free:
      return a + b - v;
    case EdgeRule::Symmetry: {
      const VecJet<N, O> p = constant_jet<N, O>(bc.vec);
      return v - scaled(dot(v - a, p) * p, 2.0);
    }
    case EdgeRule::Clamped: {
      const VecJet<N, O> m = normalise(cross(constant_jet<N, O>(bc.vec), b - a));
      return v - scaled(dot(v - a, m) * m, 2.0);
    }
  }
  return X[3 + i];
}

// M_jk = B_k(xi_j) and the barycentric coordinates L_i(xi_j) of the three q points.
struct PatchFit {
  Eigen::Matrix3d M, L;  // L(j, i) = L_i(xi_j)
};

PatchFit patch_fit(const StencilPositions& X, const std::array<EdgeBC, 3>& bc) {
  const StencilPositions P = patch_points(X, bc);
  const Eigen::Vector3d e1 = P[1] - P[0], e2 = P[2] - P[0];
  if (!(e1.cross(e2).norm() > 1e-10 * (e1.squaredNorm() + e2.squaredNorm())))
    throw std::invalid_argument("shell element: degenerate reference face");
  Eigen::Matrix2d A;
  A << e1.dot(e1), e1.dot(e2), e1.dot(e2), e2.dot(e2);
  const Eigen::Matrix2d Ai = A.inverse();
  PatchFit f;
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d d = P[3 + j] - P[0];
    const Eigen::Vector2d xi = Ai * Eigen::Vector2d(e1.dot(d), e2.dot(d));
    const Eigen::Vector3d L(1.0 - xi[0] - xi[1], xi[0], xi[1]);
    f.L.row(j) = L.transpose();
    for (int k = 0; k < 3; ++k) f.M(j, k) = 4.0 * L[(k + 1) % 3] * L[(k + 2) % 3];
  }
  return f;
}

}  // namespace

StencilPositions patch_points(const StencilPositions& x, const std::array<EdgeBC, 3>& bc) {
  StencilPositions p = x;
  for (int i = 0; i < 3; ++i) p[3 + i] = ghost(x, i, bc[i]);
  return p;
}

double patch_conditioning(const StencilPositions& X, const std::array<EdgeBC, 3>& bc) {
  const PatchFit f = patch_fit(X, bc);
  const double n = f.M.norm();
  return std::abs(f.M.determinant()) / (n * n * n);
}

PatchWeights make_patch_weights(const StencilPositions& X, const std::array<EdgeBC, 3>& bc) {
  const PatchFit f = patch_fit(X, bc);
  const double n = f.M.norm();
  if (!(std::abs(f.M.determinant()) > 1e-6 * n * n * n))
    throw std::invalid_argument("shell element: the quadratic patch of a face is singular (its six points lie "
                                "near one conic)");
  // r_j = x_qj - sum_i L_i(xi_j) x_i as weights on the six nodes
  Eigen::Matrix<double, 3, 6> R = Eigen::Matrix<double, 3, 6>::Zero();
  R.leftCols<3>() = -f.L;
  R.rightCols<3>().setIdentity();
  const Eigen::Matrix<double, 3, 6> D = f.M.inverse() * R;  // d_k = D.row(k) . nodes
  PatchWeights W;
  W.row(0) = -8.0 * D.row(2);
  W.row(1) = 4.0 * (D.row(0) - D.row(1) - D.row(2));
  W.row(2) = -8.0 * D.row(1);
  return W;
}

FundamentalForms patch_forms(const StencilPositions& x, const std::array<EdgeBC, 3>& bc, const PatchWeights& W) {
  const StencilPositions P = patch_points(x, bc);
  const Eigen::Vector3d e1 = P[1] - P[0], e2 = P[2] - P[0];
  const Eigen::Vector3d t = e1.cross(e2).normalized();
  FundamentalForms f;
  f.a = Eigen::Vector3d(e1.dot(e1), e1.dot(e2), e2.dot(e2));
  for (int r = 0; r < 3; ++r) {
    Eigen::Vector3d y = Eigen::Vector3d::Zero();
    for (int j = 0; j < 6; ++j) y += W(r, j) * P[j];
    f.b[r] = -t.dot(y);
  }
  return f;
}

template <int O>
FundamentalFormsJetOf<O> patch_forms_jet(const StencilPositions& x, const std::array<EdgeBC, 3>& bc,
                                         const PatchWeights& W) {
  std::array<VecJet<N, O>, 6> X = {node_jet<N, O>(x[0], 0), node_jet<N, O>(x[1], 1), node_jet<N, O>(x[2], 2),
                                   node_jet<N, O>(x[3], 3), node_jet<N, O>(x[4], 4), node_jet<N, O>(x[5], 5)};
  for (int i = 0; i < 3; ++i)
    if (bc[i].rule != EdgeRule::Interior) X[3 + i] = ghost_jet(X, i, bc[i]);
  const VecJet<N, O> e1 = X[1] - X[0], e2 = X[2] - X[0];
  const VecJet<N, O> t = normalise(cross(e1, e2));
  FundamentalFormsJetOf<O> f;
  f.a = {dot(e1, e1), dot(e1, e2), dot(e2, e2)};
  for (int r = 0; r < 3; ++r) {
    // y = sum_j W(r, j) X_j, accumulated in place (the node jets are linear: only a clamped
    // edge's ghost carries a Hessian)
    VecJet<N, O> y{JetNoInit{}};
    y.v.setZero();
    y.J.setZero();
    y.linear = true;
    for (int j = 0; j < 6; ++j) {
      y.v += W(r, j) * X[j].v;
      y.J += W(r, j) * X[j].J;
      if constexpr (O == 2)
        if (!X[j].linear) {
          if (y.linear)
            for (auto& h : y.H) h.setZero();
          y.linear = false;
          for (int c = 0; c < 3; ++c) y.H[c] += W(r, j) * X[j].H[c];
        }
      if constexpr (O == 1) y.linear = y.linear && X[j].linear;
    }
    f.b[r] = -1.0 * dot(t, y);
  }
  return f;
}

template FundamentalFormsJetOf<1> patch_forms_jet<1>(const StencilPositions&, const std::array<EdgeBC, 3>&,
                                                     const PatchWeights&);
template FundamentalFormsJetOf<2> patch_forms_jet<2>(const StencilPositions&, const std::array<EdgeBC, 3>&,
                                                     const PatchWeights&);

}  // namespace tearlab::fem
