#include "fem/shell_element.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/LU>

#include "fem/element_chain_rule.hpp"
#include "fem/midedge_hessian.hpp"

namespace tearlab::fem {

namespace {

FundamentalForms forms_of(const FaceReference& ref, const StencilPositions& x, const std::array<EdgeBC, 3>& bc) {
  return ref.bending == Bending::QuadraticPatch ? patch_forms(x, bc, ref.W) : fundamental_forms(x, bc);
}

}  // namespace

namespace {

// Area, normal, size and the covariant-to-Cartesian map T of the reference face (X0, X1, X2).
void face_frame(const Eigen::Vector3d& X0, const Eigen::Vector3d& X1, const Eigen::Vector3d& X2, FaceReference& r);

}  // namespace

FaceReference make_face_reference(const StencilPositions& X, const std::array<EdgeBC, 3>& bc, Bending bending) {
  FaceReference r;
  r.bending = bending;
  if (bending == Bending::QuadraticPatch) {
    r.W = make_patch_weights(X, bc);  // throws for a degenerate face or patch
  } else if (stencil_degenerate(X, bc)) {
    throw std::invalid_argument("shell element: degenerate reference face or neighbour");
  }
  const FundamentalForms f = forms_of(r, X, bc);
  r.abar = f.a;
  r.bbar = f.b;
  face_frame(X[0], X[1], X[2], r);
  return r;
}

FaceReference make_wide_face_reference(const WidePositions& X, const std::array<EdgeBC, 3>& bc, const WideWeights& W) {
  const Eigen::Vector3d e1 = X[1] - X[0], e2 = X[2] - X[0];
  if (!(e1.cross(e2).norm() > 1e-10 * (e1.squaredNorm() + e2.squaredNorm())))
    throw std::invalid_argument("shell element: degenerate reference face");
  FaceReference r;
  r.bending = Bending::SharedGradient;
  const FundamentalForms f = shared_gradient_forms(X, bc, W);
  r.abar = f.a;
  r.bbar = f.b;
  face_frame(X[0], X[1], X[2], r);
  return r;
}

namespace {

// The chain rule of fem/element_chain_rule.hpp for a shared-gradient face, through the sparsity of
// the forms' Hessians (fem/bending_shared_gradient.hpp, SharedGradientFormsHessian):
//   H = J_q^T H_q J_q  +  [face x face]  sum_k (dU/da_k Ha_k + dU/db_k Hb_k)
//                      +  [slot j x face and its transpose]  c_j J_t,   c_j = sum_r dU/db_r W(r, j).
// Profiled on the pinched hemisphere: the dense 36 x 36 Hessians of the six forms, zeroed, summed
// and copied, took more time than the arithmetic.
void wide_hessian(const FaceReference& ref, const WideWeights& W, const J2Material& m, const ThicknessQuadrature& q,
                  const SharedGradientFormsHessian& f, const std::vector<PointState>& states, bool need_states,
                  WideElementResult& r) {
  constexpr int F = 9;
  const detail::FormDerivatives d = detail::section_at_forms(ref, m, q, f.a, f.b, states, true, need_states, r);
  const Eigen::Matrix<double, 6, 1>& dUdq = d.dUdq;
  Eigen::Matrix<double, 6, kWideDofs> Jq;
  for (int k = 0; k < 3; ++k) {
    Jq.row(k).setZero();
    Jq.row(k).head<F>() = f.ga[k].transpose();
    Jq.row(3 + k) = f.gb[k].transpose();
  }
  detail::first_order_terms(Jq, d, true, r);
  Eigen::Matrix<double, F, F> hff = Eigen::Matrix<double, F, F>::Zero();
  for (int k = 0; k < 3; ++k) hff += dUdq[k] * f.Ha[k] + dUdq[3 + k] * f.Hb[k];
  r.hess.topLeftCorner<F, F>() += hff;
  for (int j = 0; j < kWideNodes; ++j) {
    const double c = dUdq[3] * W(0, j) + dUdq[4] * W(1, j) + dUdq[5] * W(2, j);
    if (c == 0.0) continue;
    const Eigen::Matrix<double, 3, F> blk = c * f.Jt;
    r.hess.block<3, F>(3 * j, 0) += blk;
    r.hess.block<F, 3>(0, 3 * j) += blk.transpose();
  }
  detail::symmetrise(r.hess);
}

}  // namespace

WideElementResult wide_shell_element(const FaceReference& ref, const WideWeights& W, const J2Material& m,
                                     const ThicknessQuadrature& q, const WidePositions& x,
                                     const std::array<EdgeBC, 3>& bc, const std::vector<PointState>& states,
                                     EvalLevel level, bool need_states) {
  WideElementResult r;
  if (level == EvalLevel::Value) {
    const FundamentalForms f = shared_gradient_forms(x, bc, W);
    detail::section_at_forms(ref, m, q, f.a, f.b, states, false, need_states, r);
    return r;
  }
  if (level == EvalLevel::Gradient)
    detail::chain_rule<1, kWideDofs>(ref, m, q, shared_gradient_forms_jet<1>(x, bc, W), states, need_states, r);
  else
    wide_hessian(ref, W, m, q, shared_gradient_forms_hessian(x, bc, W), states, need_states, r);
  return r;
}

namespace {

void face_frame(const Eigen::Vector3d& X0, const Eigen::Vector3d& X1, const Eigen::Vector3d& X2, FaceReference& r) {
  const Eigen::Vector3d e1 = X1 - X0, e2 = X2 - X0;
  const Eigen::Vector3d m = e1.cross(e2);
  r.area = 0.5 * m.norm();
  r.normal = m.normalized();
  r.size = std::sqrt(4.0 * r.area / std::sqrt(3.0));
  Eigen::Vector3d t1 = Eigen::Vector3d::UnitX() - r.normal.x() * r.normal;
  if (t1.norm() < 1e-3) t1 = e1;
  r.t1 = t1.normalized();
  r.t2 = r.normal.cross(r.t1);
  Eigen::Matrix2d G;
  G << r.t1.dot(e1), r.t1.dot(e2), r.t2.dot(e1), r.t2.dot(e2);
  const Eigen::Matrix2d Gi = G.inverse();
  // columns: images of the covariant unit tensors (E_11, E_12 (symmetric pair), E_22)
  const std::array<Eigen::Matrix2d, 3> basis = {(Eigen::Matrix2d() << 1, 0, 0, 0).finished(),
                                                (Eigen::Matrix2d() << 0, 1, 1, 0).finished(),
                                                (Eigen::Matrix2d() << 0, 0, 0, 1).finished()};
  for (int c = 0; c < 3; ++c) {
    const Eigen::Matrix2d Ec = Gi.transpose() * basis[c] * Gi;
    r.T.col(c) = Eigen::Vector3d(Ec(0, 0), Ec(1, 1), 2.0 * Ec(0, 1));
  }
}

}  // namespace

std::pair<Voigt, Voigt> face_strains(const FaceReference& ref, const StencilPositions& x,
                                     const std::array<EdgeBC, 3>& bc) {
  const FundamentalForms f = forms_of(ref, x, bc);
  return {ref.T * (0.5 * (f.a - ref.abar)), ref.T * (f.b - ref.bbar)};
}

namespace {

// The mid-edge face's gradient and Hessian by the chain rule of the header, with the forms'
// second derivatives contracted with dU/dq in closed form (fem/midedge_hessian.hpp):
//   H = J_q^T d2U/dq2 J_q + d2(dU/dq . q)/dx2.
void midedge_hessian(const FaceReference& ref, const J2Material& m, const ThicknessQuadrature& q,
                     const StencilPositions& x, const std::array<EdgeBC, 3>& bc,
                     const std::vector<PointState>& states, bool need_states, ElementResult& r) {
  const MidEdgeFormsDerivatives f(x, bc);
  const detail::FormDerivatives d = detail::section_at_forms(ref, m, q, f.a, f.b, states, true, need_states, r);
  Eigen::Matrix<double, 6, kStencilDofs> Jq;
  Jq.topRows<3>() = f.Ja;
  Jq.bottomRows<3>() = f.Jb;
  detail::first_order_terms(Jq, d, true, r);
  r.hess += f.contracted_hessian(d.dUdq.head<3>(), d.dUdq.tail<3>());
  detail::symmetrise(r.hess);
}

// Gradient (Order 1) or gradient and Hessian (Order 2) of the face's energy, by the chain rule of
// the header: through the jets of a and b, except the mid-edge face's Hessian (midedge_hessian).
template <int Order>
void element_derivatives(const FaceReference& ref, const J2Material& m, const ThicknessQuadrature& q,
                         const StencilPositions& x, const std::array<EdgeBC, 3>& bc,
                         const std::vector<PointState>& states, bool need_states, ElementResult& r) {
  if (ref.bending == Bending::QuadraticPatch) {
    detail::chain_rule<Order, kStencilDofs>(ref, m, q, patch_forms_jet<Order>(x, bc, ref.W), states, need_states, r);
  } else if constexpr (Order == 2) {
    midedge_hessian(ref, m, q, x, bc, states, need_states, r);
  } else {
    detail::chain_rule<Order, kStencilDofs>(ref, m, q, fundamental_forms_gradient(x, bc), states, need_states, r);
  }
}

}  // namespace

ElementResult shell_element(const FaceReference& ref, const J2Material& m, const ThicknessQuadrature& q,
                            const StencilPositions& x, const std::array<EdgeBC, 3>& bc,
                            const std::vector<PointState>& states, EvalLevel level, bool need_states) {
  ElementResult r;
  if (level == EvalLevel::Value) {
    const auto [em, k] = face_strains(ref, x, bc);
    const SectionResponse s = section_response(m, q, em, k, states, false, need_states);
    r.U = ref.area * s.W;
    r.elastic = ref.area * s.elastic;
    r.dissipation = ref.area * s.dissipation;
    r.eps_m = em;
    r.kappa = k;
    if (need_states) r.updated = s.updated;
    return r;
  }
  if (level == EvalLevel::Gradient)
    element_derivatives<1>(ref, m, q, x, bc, states, need_states, r);
  else
    element_derivatives<2>(ref, m, q, x, bc, states, need_states, r);
  return r;
}

}  // namespace tearlab::fem
