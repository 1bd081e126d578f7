#pragma once
// tearlab::fem — the chain rule from the fundamental forms to a face's stencil DOFs, shared by the
// 6-node (fem/shell_element.hpp) and 12-node (shared-gradient) faces:
//   eps_m = T 1/2 (a - abar),  kappa = T (b - bbar),  U = A0 W_section(eps_m, kappa),
//   dU/dx = J_q^T dU/dq,  d2U/dx2 = J_q^T d2U/dq2 J_q + sum_k dU/dq_k d2q_k/dx2,  q = (a, b).

#include <vector>

#include <Eigen/Core>

#include "fem/material.hpp"
#include "fem/shell_geometry.hpp"

namespace tearlab::fem::detail {

/// The derivatives of a face's energy with respect to its forms q = (a, b).
struct FormDerivatives {
  Eigen::Matrix<double, 6, 1> dUdq;
  Eigen::Matrix<double, 6, 6> Hq;  ///< with `tangent` only
};

/// The section law at the forms (a, b): fills r's U, elastic, dissipation, eps_m, kappa (and updated
/// with need_states) and returns dU/dq (and d2U/dq2 with `tangent`).
template <class R, class Ref>
FormDerivatives section_at_forms(const Ref& ref, const J2Material& m, const ThicknessQuadrature& q,
                                 const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 const std::vector<PointState>& states, bool tangent, bool need_states, R& r) {
  r.eps_m = ref.T * (0.5 * (a - ref.abar));
  r.kappa = ref.T * (b - ref.bbar);
  const SectionResponse s = section_response(m, q, r.eps_m, r.kappa, states, tangent, need_states);
  r.U = ref.area * s.W;
  r.elastic = ref.area * s.elastic;
  r.dissipation = ref.area * s.dissipation;
  if (need_states) r.updated = s.updated;
  // d(eps_m, kappa)/dq = blockdiag(T/2, T)
  Eigen::Matrix<double, 6, 6> D = Eigen::Matrix<double, 6, 6>::Zero();
  D.block<3, 3>(0, 0) = 0.5 * ref.T;
  D.block<3, 3>(3, 3) = ref.T;
  FormDerivatives d;
  d.dUdq = ref.area * (D.transpose() * s.grad);
  if (tangent) d.Hq = ref.area * (D.transpose() * s.tangent * D);
  return d;
}

/// H = (H + H^T)/2, entry by entry.
template <class M>
void symmetrise(M& H) {
  for (int i = 0; i < H.rows(); ++i)
    for (int j = i + 1; j < H.cols(); ++j) H(i, j) = H(j, i) = 0.5 * (H(i, j) + H(j, i));
}

/// The chain rule's terms through the forms' gradients J_q (6 x N): r.grad = J_q^T dU/dq and, with
/// `tangent`, r.hess = J_q^T d2U/dq2 J_q (the forms' own second derivatives are the caller's).
template <int N, class R>
void first_order_terms(const Eigen::Matrix<double, 6, N>& Jq, const FormDerivatives& d, bool tangent, R& r) {
  r.grad = Jq.transpose() * d.dUdq;
  if (!tangent) return;
  const Eigen::Matrix<double, 6, N> HJ = d.Hq * Jq;
  r.hess.noalias() = Jq.transpose().lazyProduct(HJ);
}

/// R: a result with U, elastic, dissipation, eps_m, kappa, updated, grad (N) and hess (N x N).
template <int Order, int N, class R, class Ref>
void chain_rule(const Ref& ref, const J2Material& m, const ThicknessQuadrature& q,
                const FundamentalFormsJetOf<Order, N>& f, const std::vector<PointState>& states, bool need_states,
                R& r) {
  const Eigen::Vector3d a(f.a[0].v, f.a[1].v, f.a[2].v), b(f.b[0].v, f.b[1].v, f.b[2].v);
  const FormDerivatives d = section_at_forms(ref, m, q, a, b, states, Order == 2, need_states, r);
  Eigen::Matrix<double, 6, N> Jq;
  for (int k = 0; k < 3; ++k) {
    Jq.row(k) = f.a[k].g.transpose();
    Jq.row(3 + k) = f.b[k].g.transpose();
  }
  first_order_terms(Jq, d, Order == 2, r);
  if constexpr (Order == 2) {
    for (int k = 0; k < 3; ++k) {
      r.hess += d.dUdq[k] * f.a[k].H;
      r.hess += d.dUdq[3 + k] * f.b[k].H;
    }
    symmetrise(r.hess);
  }
}

}  // namespace tearlab::fem::detail
