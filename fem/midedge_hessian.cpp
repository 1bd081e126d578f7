// tearlab::fem — the mid-edge forms' gradients and contracted Hessian (formulas in
// fem/midedge_hessian.hpp).
#include "fem/midedge_hessian.hpp"

#include <Eigen/Geometry>

namespace tearlab::fem {

namespace {

// node slots of the two ends of edge i (opposite v_i): v_{i+1} -> v_{i+2}
inline int edge_a(int i) { return (i + 1) % 3; }
inline int edge_b(int i) { return (i + 2) % 3; }

// [v]x, the matrix of v x .
Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// N(u; y, r): the second derivative of u . s/|s| in s at s = r y, |y| = 1.
Eigen::Matrix3d normalise_curvature(const Eigen::Vector3d& u, const Eigen::Vector3d& y, double r) {
  const double uy = u.dot(y);
  Eigen::Matrix3d N = u * y.transpose() + y * u.transpose() - (3.0 * uy) * (y * y.transpose());
  N.diagonal().array() += uy;
  return N * (-1.0 / (r * r));
}

// (I - y y^T) u / r: the weight that u on s/|s| puts on s.
Eigen::Vector3d pull_back(const Eigen::Vector3d& u, const Eigen::Vector3d& y, double r) {
  return (u - y.dot(u) * y) / r;
}

// The Jacobian of s/|s| from that of s, at s = r y.
StencilJacobian normalise_jacobian(const Eigen::Vector3d& y, double r, const StencilJacobian& Js) {
  const Eigen::Matrix3d P = (Eigen::Matrix3d::Identity() - y * y.transpose()) / r;
  return P * Js;
}

// H += J^T M J for M symmetric, J nonzero on the face's 9 DOFs and, with q >= 0, on the 3 of
// stencil node q (the node across an edge): only those blocks are formed.
void add_jtmj(StencilMatrix& H, const StencilJacobian& J, const Eigen::Matrix3d& M, int q = -1) {
  constexpr int F = 9;
  const StencilJacobian MJ = M * J;
  H.topLeftCorner<F, F>().noalias() += J.leftCols<F>().transpose().lazyProduct(MJ.leftCols<F>());
  if (q < 0) return;
  const int c = 3 * q;
  const Eigen::Matrix<double, F, 3> B = J.leftCols<F>().transpose().lazyProduct(MJ.middleCols<3>(c));
  H.block<F, 3>(0, c) += B;
  H.block<3, F>(c, 0) += B.transpose();
  H.block<3, 3>(c, c).noalias() += J.middleCols<3>(c).transpose().lazyProduct(MJ.middleCols<3>(c));
}

// H += J_n^T J_v + J_v^T J_n, J_v = [k0 I, k1 I, k2 I, 0, 0, 0] (v affine in the face's nodes).
void add_v_product(StencilMatrix& H, const StencilJacobian& Jn, const double (&k)[3]) {
  constexpr int F = 9;
  Eigen::Matrix<double, kStencilDofs, F> P;
  for (int n = 0; n < 3; ++n) P.middleCols<3>(3 * n) = k[n] * Jn.transpose();
  H.leftCols<F>() += P;
  H.topRows<F>() += P.transpose();
}

// H += H(p x q; u), p = sum_r cp_r x_r and q = sum_s cq_s x_s over the six stencil nodes.
void add_cross(StencilMatrix& H, const std::array<double, 6>& cp, const std::array<double, 6>& cq,
               const Eigen::Vector3d& u) {
  const Eigen::Matrix3d A = -skew(u);
  for (int r = 0; r < 6; ++r)
    for (int s = 0; s < 6; ++s) {
      const double k1 = cp[r] * cq[s], k2 = cq[r] * cp[s];
      if (k1 != 0.0 || k2 != 0.0) H.block<3, 3>(3 * r, 3 * s) += k1 * A + k2 * A.transpose();
    }
}

// weights of n_i . e1 and n_i . e2 in b_11, b_12, b_22 (fem/shell_geometry.hpp)
constexpr double kW1[3][3] = {{2, 1, 0}, {-2, 0, 0}, {0, -1, 0}};
constexpr double kW2[3][3] = {{0, 1, 2}, {0, -1, 0}, {0, 0, -2}};
constexpr std::array<double, 6> kC1 = {-1, 1, 0, 0, 0, 0};  // e1 = x1 - x0
constexpr std::array<double, 6> kC2 = {-1, 0, 1, 0, 0, 0};  // e2 = x2 - x0

}  // namespace

MidEdgeFormsDerivatives::MidEdgeFormsDerivatives(const StencilPositions& x, const std::array<EdgeBC, 3>& bc)
    : bc_(bc) {
  e1_ = x[1] - x[0];
  e2_ = x[2] - x[0];
  a = Eigen::Vector3d(e1_.dot(e1_), e1_.dot(e2_), e2_.dot(e2_));
  Ja.setZero();
  Ja.block<1, 3>(0, 0) = -2.0 * e1_.transpose();
  Ja.block<1, 3>(0, 3) = 2.0 * e1_.transpose();
  Ja.block<1, 3>(1, 0) = -(e1_ + e2_).transpose();
  Ja.block<1, 3>(1, 3) = e2_.transpose();
  Ja.block<1, 3>(1, 6) = e1_.transpose();
  Ja.block<1, 3>(2, 0) = -2.0 * e2_.transpose();
  Ja.block<1, 3>(2, 6) = 2.0 * e2_.transpose();

  // n_f = c/|c|, c = e1 x e2: dc = -[e2]x de1 + [e1]x de2
  const Eigen::Vector3d c = e1_.cross(e2_);
  rc_ = c.norm();
  nf_ = c / rc_;
  const Eigen::Matrix3d S1 = skew(e1_), S2 = skew(e2_);
  Jc_.setZero();
  Jc_.block<3, 3>(0, 0) = S2 - S1;
  Jc_.block<3, 3>(0, 3) = -S2;
  Jc_.block<3, 3>(0, 6) = S1;
  const StencilJacobian Jnf = normalise_jacobian(nf_, rc_, Jc_);

  for (int i = 0; i < 3; ++i) {
    Edge& E = edge_[static_cast<std::size_t>(i)];
    switch (bc[i].rule) {
      case EdgeRule::Interior: {
        const int ia = edge_a(i), ib = edge_b(i), io = 3 + i;
        E.nodes = {ia, ib, io};
        // g = p x q, p = x_a - x_b, q = q_i - x_b: dg = -[q]x dp + [p]x dq
        const Eigen::Vector3d p = x[ia] - x[ib], q = x[io] - x[ib];
        const Eigen::Vector3d g = p.cross(q);
        E.rg = g.norm();
        E.ng = g / E.rg;
        const Eigen::Matrix3d Sp = skew(p), Sq = skew(q);
        E.Jg.block<3, 3>(0, 3 * ia) = -Sq;
        E.Jg.block<3, 3>(0, 3 * io) = Sp;
        E.Jg.block<3, 3>(0, 3 * ib) = Sq - Sp;
        const Eigen::Vector3d m = nf_ + E.ng;
        E.rm = m.norm();
        E.n = m / E.rm;
        E.Jm = Jnf + normalise_jacobian(E.ng, E.rg, E.Jg);
        E.Jn = normalise_jacobian(E.n, E.rm, E.Jm);
        break;
      }
      case EdgeRule::Free:
        E.n = nf_;
        E.Jn = Jnf;
        break;
      case EdgeRule::Clamped:
        E.n = bc[i].vec;
        break;
      case EdgeRule::Symmetry: {
        const Eigen::Vector3d& pv = bc[i].vec;
        const Eigen::Vector3d s = nf_ - nf_.dot(pv) * pv;
        E.rs = s.norm();
        E.n = s / E.rs;
        E.Js = (Eigen::Matrix3d::Identity() - pv * pv.transpose()) * Jnf;
        E.Jn = normalise_jacobian(E.n, E.rs, E.Js);
        break;
      }
    }
  }

  // b_k = sum_i kW1[i][k] n_i . e1 + kW2[i][k] n_i . e2;  d(n . e) = e^T J_n + n^T J_e
  b.setZero();
  Jb.setZero();
  for (int i = 0; i < 3; ++i) {
    const Edge& E = edge_[static_cast<std::size_t>(i)];
    const Eigen::RowVector3d nt = E.n.transpose();
    const Eigen::Matrix<double, 1, kStencilDofs> g1 = e1_.transpose() * E.Jn, g2 = e2_.transpose() * E.Jn;
    const double p1 = E.n.dot(e1_), p2 = E.n.dot(e2_);
    for (int k = 0; k < 3; ++k) {
      if (const double w = kW1[i][k]; w != 0.0) {
        b[k] += w * p1;
        Jb.row(k) += w * g1;
        Jb.block<1, 3>(k, 0) -= w * nt;
        Jb.block<1, 3>(k, 3) += w * nt;
      }
      if (const double w = kW2[i][k]; w != 0.0) {
        b[k] += w * p2;
        Jb.row(k) += w * g2;
        Jb.block<1, 3>(k, 0) -= w * nt;
        Jb.block<1, 3>(k, 6) += w * nt;
      }
    }
  }
}

StencilMatrix MidEdgeFormsDerivatives::contracted_hessian(const Eigen::Vector3d& wa, const Eigen::Vector3d& wb) const {
  StencilMatrix H = StencilMatrix::Zero();
  // the metric: C (x) I_3 over the face's nodes
  for (int r = 0; r < 3; ++r)
    for (int s = 0; s < 3; ++s) {
      const double C = 2.0 * wa[0] * kC1[r] * kC1[s] + wa[1] * (kC1[r] * kC2[s] + kC2[r] * kC1[s]) +
                       2.0 * wa[2] * kC2[r] * kC2[s];
      if (C != 0.0) H.block<3, 3>(3 * r, 3 * s).diagonal().array() += C;
    }
  // the curvature: sum_i n_i . v_i
  const double alpha[3] = {2.0 * wb[0] + wb[1], -2.0 * wb[0], -wb[1]};
  const double beta[3] = {wb[1] + 2.0 * wb[2], -wb[1], -2.0 * wb[2]};
  Eigen::Vector3d uf = Eigen::Vector3d::Zero();  // the weight on n_f, summed over the edges
  for (int i = 0; i < 3; ++i) {
    if (bc_[i].rule == EdgeRule::Clamped) continue;  // n_i constant: v_i's Hessian is zero too
    const Edge& E = edge_[static_cast<std::size_t>(i)];
    const Eigen::Vector3d v = alpha[i] * e1_ + beta[i] * e2_;
    const double kv[3] = {-(alpha[i] + beta[i]), alpha[i], beta[i]};  // J_v's node blocks
    add_v_product(H, E.Jn, kv);
    switch (bc_[i].rule) {
      case EdgeRule::Interior: {
        add_jtmj(H, E.Jm, normalise_curvature(v, E.n, E.rm), E.nodes[2]);
        const Eigen::Vector3d u = pull_back(v, E.n, E.rm);  // on m = n_f + n_g
        uf += u;
        add_jtmj(H, E.Jg, normalise_curvature(u, E.ng, E.rg), E.nodes[2]);
        std::array<double, 6> cp{}, cq{};
        cp[E.nodes[0]] = 1;
        cp[E.nodes[1]] = -1;
        cq[E.nodes[2]] = 1;
        cq[E.nodes[1]] = -1;
        add_cross(H, cp, cq, pull_back(u, E.ng, E.rg));
        break;
      }
      case EdgeRule::Free:
        uf += v;
        break;
      case EdgeRule::Symmetry: {
        add_jtmj(H, E.Js, normalise_curvature(v, E.n, E.rs));
        const Eigen::Vector3d u = pull_back(v, E.n, E.rs);  // on s = (I - p p^T) n_f
        const Eigen::Vector3d& pv = bc_[i].vec;
        uf += u - pv.dot(u) * pv;
        break;
      }
      case EdgeRule::Clamped:
        break;
    }
  }
  add_jtmj(H, Jc_, normalise_curvature(uf, nf_, rc_));
  add_cross(H, kC1, kC2, pull_back(uf, nf_, rc_));
  return H;
}

}  // namespace tearlab::fem
