#include "fem/bending_shared_gradient.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/SVD>

namespace tearlab::fem {

namespace {

constexpr int N = kWideDofs;
constexpr double kD1L[3] = {-1.0, 1.0, 0.0}, kD2L[3] = {-1.0, 0.0, 1.0};

// Pseudo-inverse rows 1 and 2 (the linear coefficients) of the design matrix V (m x k), or false
// when V is rank-deficient or its condition number exceeds 1e6.
bool gradient_rows(const Eigen::MatrixXd& V, std::vector<double>& g1, std::vector<double>& g2) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(V, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  if (!(s[s.size() - 1] > 1e-6 * s[0])) return false;
  const Eigen::MatrixXd pinv = svd.matrixV() * s.cwiseInverse().asDiagonal() * svd.matrixU().transpose();
  g1.assign(static_cast<std::size_t>(V.rows()), 0.0);
  g2.assign(static_cast<std::size_t>(V.rows()), 0.0);
  for (Eigen::Index j = 0; j < V.rows(); ++j) {
    g1[static_cast<std::size_t>(j)] = pinv(1, j);
    g2[static_cast<std::size_t>(j)] = pinv(2, j);
  }
  return true;
}

}  // namespace

double shared_gradient_coefficient(int r, int i, int a) {
  switch (r) {
    case 0: return a == 0 ? 2.0 * kD1L[i] : 0.0;
    case 1: return a == 0 ? kD2L[i] : kD1L[i];
    default: return a == 1 ? 2.0 * kD2L[i] : 0.0;
  }
}

bool edge_gradient_weights(const std::vector<Eigen::Vector3d>& P, const Eigen::Vector3d& M,
                           const Eigen::Vector3d& tau, const Eigen::Vector3d& mu, double len,
                           std::vector<double>& wt, std::vector<double>& wm) {
  const Eigen::Index m = static_cast<Eigen::Index>(P.size());
  Eigen::MatrixXd V(m, 6);
  for (Eigen::Index j = 0; j < m; ++j) {
    const Eigen::Vector3d d = (P[static_cast<std::size_t>(j)] - M) / len;
    const double s1 = d.dot(tau), s2 = d.dot(mu);
    V.row(j) << 1.0, s1, s2, s1 * s1, s1 * s2, s2 * s2;
  }
  bool quadratic = m >= 6 && gradient_rows(V, wt, wm);
  if (!quadratic && !(m >= 3 && gradient_rows(V.leftCols(3), wt, wm)))
    throw std::invalid_argument("shell element: an edge's point set has no least-squares plane (fewer than three "
                                "points or collinear)");
  for (auto& w : wt) w /= len;
  for (auto& w : wm) w /= len;
  return quadratic;
}

FundamentalForms shared_gradient_forms(const WidePositions& x, const std::array<EdgeBC, 3>& bc, const WideWeights& W) {
  const Eigen::Vector3d e[2] = {x[1] - x[0], x[2] - x[0]};
  const Eigen::Vector3d t = e[0].cross(e[1]).normalized();
  FundamentalForms f;
  f.a = Eigen::Vector3d(e[0].dot(e[0]), e[0].dot(e[1]), e[1].dot(e[1]));
  for (int r = 0; r < 3; ++r) {
    Eigen::Vector3d y = Eigen::Vector3d::Zero();
    for (int j = 0; j < kWideNodes; ++j) y += W(r, j) * x[static_cast<std::size_t>(j)];
    f.b[r] = t.dot(y);
  }
  for (int i = 0; i < 3; ++i) {
    if (bc[i].rule != EdgeRule::Clamped && bc[i].rule != EdgeRule::Symmetry) continue;
    const Eigen::Vector3d n = bc[i].rule == EdgeRule::Clamped
                                  ? bc[i].vec
                                  : Eigen::Vector3d((x[(i + 2) % 3] - x[(i + 1) % 3]).cross(bc[i].vec).normalized());
    for (int a = 0; a < 2; ++a) {
      const double s = -e[a].dot(n) * n.dot(t);
      for (int r = 0; r < 3; ++r) f.b[r] += shared_gradient_coefficient(r, i, a) * s;
    }
  }
  return f;
}

namespace {

constexpr int F = 9;  // the face's own DOFs (slots 0-2), the only ones t and the closed forms read

// A 9-DOF jet of the face's own nodes placed in the first 9 of the 36 DOFs.
template <int O>
ScalarJet<N, O> widen_jet(const ScalarJet<F, O>& a) {
  ScalarJet<N, O> r;
  r.v = a.v;
  r.g.template head<F>() = a.g;
  if constexpr (O == 2) r.H.template topLeftCorner<F, F>() = a.H;
  return r;
}

}  // namespace

// The face normal t and the closed forms depend on the face's 9 DOFs only; the interior edges'
// part b_r = t . y_r, y_r = sum_j W(r, j) x_j linear in all 36, is differentiated in closed form:
//   db_r/dx_j = W(r, j) t (+ J_t^T y_r on the face's DOFs),
//   d2b_r = sum_c y_c H_t[c] (face x face) + W(r, j) J_t (slot j x face, and its transpose).
template <int O>
FundamentalFormsJetOf<O, N> shared_gradient_forms_jet(const WidePositions& x, const std::array<EdgeBC, 3>& bc,
                                                     const WideWeights& W) {
  const std::array<VecJet<F, O>, 3> X = {node_jet<F, O>(x[0], 0), node_jet<F, O>(x[1], 1), node_jet<F, O>(x[2], 2)};
  const VecJet<F, O> e[2] = {X[1] - X[0], X[2] - X[0]};
  const VecJet<F, O> t = normalise(cross(e[0], e[1]));
  FundamentalFormsJetOf<O, N> f;
  f.a = {widen_jet(dot(e[0], e[0])), widen_jet(dot(e[0], e[1])), widen_jet(dot(e[1], e[1]))};
  for (int r = 0; r < 3; ++r) {
    Eigen::Vector3d y = Eigen::Vector3d::Zero();
    for (int j = 0; j < kWideNodes; ++j) y += W(r, j) * x[static_cast<std::size_t>(j)];
    ScalarJet<N, O> b;
    b.v = t.v.dot(y);
    for (int j = 0; j < kWideNodes; ++j) b.g.template segment<3>(3 * j) = W(r, j) * t.v;
    b.g.template head<F>() += t.J.transpose() * y;
    if constexpr (O == 2) {
      Eigen::Matrix<double, F, F> hff = Eigen::Matrix<double, F, F>::Zero();
      for (int c = 0; c < 3; ++c) hff += y[c] * t.H[c];
      b.H.template topLeftCorner<F, F>() = hff;
      for (int j = 0; j < kWideNodes; ++j) {
        if (W(r, j) == 0.0) continue;
        const Eigen::Matrix<double, 3, F> blk = W(r, j) * t.J;  // d2 b / dx_j dx_face
        b.H.template block<3, F>(3 * j, 0) += blk;
        b.H.template block<F, 3>(0, 3 * j) += blk.transpose();
      }
    }
    f.b[r] = b;
  }
  for (int i = 0; i < 3; ++i) {
    if (bc[i].rule != EdgeRule::Clamped && bc[i].rule != EdgeRule::Symmetry) continue;
    const VecJet<F, O> n = bc[i].rule == EdgeRule::Clamped
                               ? constant_jet<F, O>(bc[i].vec)
                               : normalise(cross(X[(i + 2) % 3] - X[(i + 1) % 3], constant_jet<F, O>(bc[i].vec)));
    const ScalarJet<F, O> nt = dot(n, t);
    for (int a = 0; a < 2; ++a) {
      const ScalarJet<N, O> s = widen_jet(-1.0 * (dot(e[a], n) * nt));
      for (int r = 0; r < 3; ++r) {
        const double k = shared_gradient_coefficient(r, i, a);
        if (k != 0.0) f.b[r] = f.b[r] + k * s;
      }
    }
  }
  return f;
}

SharedGradientFormsHessian shared_gradient_forms_hessian(const WidePositions& x, const std::array<EdgeBC, 3>& bc,
                                                         const WideWeights& W) {
  const std::array<VecJet<F, 2>, 3> X = {node_jet<F, 2>(x[0], 0), node_jet<F, 2>(x[1], 1), node_jet<F, 2>(x[2], 2)};
  const VecJet<F, 2> e[2] = {X[1] - X[0], X[2] - X[0]};
  const VecJet<F, 2> t = normalise(cross(e[0], e[1]));
  SharedGradientFormsHessian f;
  const ScalarJet<F, 2> a[3] = {dot(e[0], e[0]), dot(e[0], e[1]), dot(e[1], e[1])};
  for (int k = 0; k < 3; ++k) {
    f.a[k] = a[k].v;
    f.ga[k] = a[k].g;
    f.Ha[k] = a[k].H;
  }
  f.Jt = t.J;
  for (int r = 0; r < 3; ++r) {
    Eigen::Vector3d y = Eigen::Vector3d::Zero();
    for (int j = 0; j < kWideNodes; ++j) y += W(r, j) * x[static_cast<std::size_t>(j)];
    f.b[r] = t.v.dot(y);
    for (int j = 0; j < kWideNodes; ++j) f.gb[r].segment<3>(3 * j) = W(r, j) * t.v;
    f.gb[r].head<F>() += t.J.transpose() * y;
    f.Hb[r] = y[0] * t.H[0] + y[1] * t.H[1] + y[2] * t.H[2];
  }
  for (int i = 0; i < 3; ++i) {
    if (bc[i].rule != EdgeRule::Clamped && bc[i].rule != EdgeRule::Symmetry) continue;
    const VecJet<F, 2> n = bc[i].rule == EdgeRule::Clamped
                               ? constant_jet<F, 2>(bc[i].vec)
                               : normalise(cross(X[(i + 2) % 3] - X[(i + 1) % 3], constant_jet<F, 2>(bc[i].vec)));
    const ScalarJet<F, 2> nt = dot(n, t);
    for (int a2 = 0; a2 < 2; ++a2) {
      const ScalarJet<F, 2> s = -1.0 * (dot(e[a2], n) * nt);
      for (int r = 0; r < 3; ++r) {
        const double k = shared_gradient_coefficient(r, i, a2);
        if (k == 0.0) continue;
        f.b[r] += k * s.v;
        f.gb[r].head<F>() += k * s.g;
        f.Hb[r] += k * s.H;
      }
    }
  }
  return f;
}

template FundamentalFormsJetOf<1, N> shared_gradient_forms_jet<1>(const WidePositions&, const std::array<EdgeBC, 3>&,
                                                                 const WideWeights&);
template FundamentalFormsJetOf<2, N> shared_gradient_forms_jet<2>(const WidePositions&, const std::array<EdgeBC, 3>&,
                                                                 const WideWeights&);

}  // namespace tearlab::fem
