#pragma once
// tearlab::fem — the mid-edge forms of fem/shell_geometry.hpp with their gradients, and their
// second derivatives contracted with a weight, in closed form.
//
// A face's Hessian (fem/element_chain_rule.hpp) is
//   d2U/dx2 = J_q^T d2U/dq2 J_q + H_w,   H_w = d2(w . q)/dx2,   w = dU/dq,   q = (a, b),
// so only the contraction H_w is needed, never the six Hessians d2q_k/dx2 one by one. The
// second-order jets (fem/jet.hpp) carry those six, and three N x N Hessians for every vector they
// pass through; on a tearing run they were a third of the run (docs/fem.md). Here H_w is built
// backwards through the forms, one 3-vector weight per intermediate vector.
//
// The contraction (c1 = (-1, 1, 0), c2 = (-1, 0, 1): the node coefficients of e1 = x1 - x0 and
// e2 = x2 - x0 over the face's nodes):
//   w . q = sum_k wa_k a_k + sum_i n_i . v_i,   v_i = alpha_i e1 + beta_i e2, from
//     b11 = 2 (n0 - n1).e1,  b12 = (n0 - n1).e2 + (n0 - n2).e1,  b22 = 2 (n0 - n2).e2:
//     alpha = (2 wb11 + wb12, -2 wb11, -wb12),  beta = (wb12 + 2 wb22, -wb12, -2 wb22);
//   d2(wa . a)/dx2 = C (x) I_3 on the face's nodes,
//     C = 2 wa11 c1 c1^T + wa12 (c1 c2^T + c2 c1^T) + 2 wa22 c2 c2^T;
//   d2(n . v)/dx2 = J_n^T J_v + J_v^T J_n + H(n; v),
// with H(y; u) = d2(u . y)/dx2 for a fixed u, the weighted Hessian of a vector y(x):
//   normalise y = s/|s|:   H(y; u) = J_s^T N(u; y, |s|) J_s + H(s; P u/|s|),   P = I - y y^T,
//                          N(u; y, r) = -(u y^T + y u^T + (u . y)(I - 3 y y^T))/r^2
//                          (the second derivative of u . s/|s| in s);
//   sum y = s + t:         H(y; u) = H(s; u) + H(t; u);
//   linear map y = L s:    H(y; u) = H(s; L^T u);
//   cross y = p x q, p and q affine in x with node coefficients cp, cq:
//                          H(y; u) = J_p^T A J_q + J_q^T A^T J_p,   A = -[u]x   (u . (p x q) =
//                          -p^T [u]x q), i.e. the node block (r, s) is cp_r cq_s A + cq_r cp_s A^T;
//   constant or affine y:  H(y; u) = 0.
// The mid-edge normal n_i by its edge's rule: interior normalise(n_f + n_g), free n_f, clamped c,
// symmetry normalise((I - p p^T) n_f); n_f = normalise(e1 x e2) and
// n_g = normalise((x_a - x_b) x (q_i - x_b)) with (a, b) = (v_{i+1}, v_{i+2}). H is linear in u,
// so the weights that reach n_f from the three edges are summed and n_f's chain is walked once.
// Cost: at most seven products J^T M J of 3 x 18 Jacobians (two per interior edge, one per
// symmetry edge, one for n_f), each formed only on the blocks where J is nonzero (the face's 9
// DOFs and the node across the edge), and three J_n^T J_v; the jets carry N x N Hessians through
// every cross product, normalisation, sum and dot product of the forms. Checked against the jets
// and finite differences
// (tests/fem/test_kernels.cpp, FemMidEdgeHessian.*).

#include <array>

#include <Eigen/Core>

#include "fem/shell_geometry.hpp"

namespace tearlab::fem {

using StencilJacobian = Eigen::Matrix<double, 3, kStencilDofs>;

/// The mid-edge average forms of one face (fem/shell_geometry.hpp), their gradients and the
/// intermediates of contracted_hessian.
class MidEdgeFormsDerivatives {
 public:
  MidEdgeFormsDerivatives(const StencilPositions& x, const std::array<EdgeBC, 3>& bc);

  Eigen::Vector3d a, b;  ///< the forms, Voigt (11, 12, 22)
  StencilJacobian Ja, Jb;  ///< row k: d a_k/dx, d b_k/dx over the 18 stencil DOFs

  /// d2(wa . a + wb . b)/dx2 (symmetric to rounding).
  StencilMatrix contracted_hessian(const Eigen::Vector3d& wa, const Eigen::Vector3d& wb) const;

 private:
  std::array<EdgeBC, 3> bc_;
  Eigen::Vector3d e1_, e2_;
  // face normal n_f = c/|c|, c = e1 x e2
  Eigen::Vector3d nf_;
  double rc_ = 0;
  StencilJacobian Jc_;
  struct Edge {
    Eigen::Vector3d n = Eigen::Vector3d::Zero();  ///< the mid-edge normal n_i
    StencilJacobian Jn = StencilJacobian::Zero();
    // interior: n_g = g/|g|, g = p x q; n_i = m/|m|, m = n_f + n_g
    Eigen::Vector3d ng = Eigen::Vector3d::Zero();
    double rg = 0, rm = 0;
    StencilJacobian Jg = StencilJacobian::Zero(), Jm = StencilJacobian::Zero();
    std::array<int, 3> nodes{};  ///< (a, b, q_i) stencil slots
    // symmetry: n_i = s/|s|, s = (I - p p^T) n_f
    double rs = 0;
    StencilJacobian Js = StencilJacobian::Zero();
  };
  std::array<Edge, 3> edge_;
};

}  // namespace tearlab::fem
