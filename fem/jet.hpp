#pragma once
// tearlab::fem — second-order jets: a quantity together with its exact gradient and Hessian with
// respect to N degrees of freedom (the 18 DOFs of a shell stencil).
//
// The shell's geometric maps (metric, unit normals, mid-edge normals, second fundamental form;
// fem/shell_geometry.hpp) are built from a handful of vector operations: difference of nodal
// positions (linear), cross product, normalisation, sum and dot product. Each operation below
// propagates value, Jacobian and Hessian by its exact chain rule, so every derivative is exact to
// rounding (forward-mode differentiation written out per operation, no finite differences).
//
//   ScalarJet: f (1), g = df/dx (N), H = d2f/dx2 (N x N, symmetric).
//   VecJet:    v (3), J = dv/dx (3 x N), H[i] = d2 v_i / dx2 (N x N), i = 0..2.
//
// Rules (u, v vector jets, s scalar jet; [a]x the cross-product matrix of a):
//   dot:       (u.v)'  = J_u^T v + J_v^T u,
//              (u.v)'' = sum_i (v_i H_u[i] + u_i H_v[i]) + J_u^T J_v + J_v^T J_u
//   cross:     c = u x v, J_c = [u]x J_v - [v]x J_u,
//              H_c[i] = sum_jk eps_ijk (u_j H_v[k] + v_k H_u[j] + J_u[j]^T J_v[k] + J_v[k]^T J_u[j])
//   normalise: n = s/|s|, P = (I - n n^T)/|s|, J_n = P J_s,
//              H_n[i] = sum_j P_ij H_s[j] + J_s^T T_i J_s with
//              T_i[j][k] = d2 n_i/ds_j ds_k = -(d_ij n_k + d_ik n_j + d_jk n_i - 3 n_i n_j n_k)/|s|^2
//   products:  (a b)' = b a' + a b', (a b)'' = b a'' + a b'' + a' b'^T + b' a'^T (two scalars);
//              w = s u, J_w = u g^T + s J_u,
//              H_w[i] = u_i H_s + s H_u[i] + g J_u[i]^T + J_u[i] g^T  (J_u[i]: row i as a column)
//   atan2:     f = atan2(p, q), r2 = p^2 + q^2: f_p = q/r2, f_q = -p/r2,
//              f_pp = -2pq/r2^2 = -f_qq, f_pq = (p^2 - q^2)/r2^2;
//              f' = f_p p' + f_q q', f'' = f_p p'' + f_q q'' + f_pp p'p'^T + f_qq q'q'^T + f_pq (p'q'^T + q'p'^T)
// Each rule is checked against finite differences in tests/fem/test_kernels.cpp (FemJet.*).
//
// Order: 2 (default) carries the Hessians; 1 carries value and gradient only (H is an empty
// 0 x 0 matrix and every Hessian rule is skipped at compile time), for the residual evaluations of
// Newton's method, which need no second derivatives.

#include <array>
#include <cmath>
#include <type_traits>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tearlab::fem {

/// Tag of the constructors that leave a jet's storage uninitialised.
struct JetNoInit {};

template <int N, int Order>
using JetHess = std::conditional_t<Order == 2, Eigen::Matrix<double, N, N>, Eigen::Matrix<double, 0, 0>>;

template <int N, int Order = 2>
struct ScalarJet {
  static_assert(Order == 1 || Order == 2, "jets of order 1 or 2");
  using Grad = Eigen::Matrix<double, N, 1>;
  using Hess = JetHess<N, Order>;
  double v = 0.0;
  Grad g = Grad::Zero();
  Hess H = Hess::Zero();
  ScalarJet() = default;
  /// Storage left uninitialised, for the rules below that assign every entry.
  explicit ScalarJet(JetNoInit) : g(), H() {}
};

template <int N, int Order = 2>
struct VecJet {
  static_assert(Order == 1 || Order == 2, "jets of order 1 or 2");
  using Jac = Eigen::Matrix<double, 3, N>;
  using Hess = JetHess<N, Order>;
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Jac J = Jac::Zero();
  std::array<Hess, 3> H{Hess::Zero(), Hess::Zero(), Hess::Zero()};
  // Affine in the DOFs (H == 0). H is read only when false: the rules below leave a linear result's
  // H unassigned, and skip the terms of linear operands.
  bool linear = true;
  VecJet() = default;
  /// v, J and H left uninitialised (linear = false), for the rules below that assign them.
  explicit VecJet(JetNoInit) : v(), J(), H(), linear(false) {}
};

/// The position of node `slot` of the stencil: v = x, J = [0 .. I_3 .. 0] at columns 3 slot..
template <int N, int O = 2>
VecJet<N, O> node_jet(const Eigen::Vector3d& x, int slot) {
  VecJet<N, O> r{JetNoInit{}};  // H is not read while linear
  r.v = x;
  r.J.setZero();
  r.J.template block<3, 3>(0, 3 * slot).setIdentity();
  r.linear = true;
  return r;
}

/// A constant vector (no dependence on the DOFs).
template <int N, int O = 2>
VecJet<N, O> constant_jet(const Eigen::Vector3d& x) {
  VecJet<N, O> r{JetNoInit{}};  // H is not read while linear
  r.v = x;
  r.J.setZero();
  r.linear = true;
  return r;
}

template <int N, int O>
VecJet<N, O> operator-(const VecJet<N, O>& a, const VecJet<N, O>& b) {
  VecJet<N, O> r{JetNoInit{}};
  r.v = a.v - b.v;
  r.J = a.J - b.J;
  r.linear = a.linear && b.linear;
  if constexpr (O == 2) {
    for (int i = 0; i < 3 && !r.linear; ++i) {  // H of a linear jet is never read
      if (a.linear)
        r.H[i] = -b.H[i];
      else if (b.linear)
        r.H[i] = a.H[i];
      else
        r.H[i] = a.H[i] - b.H[i];
    }
  }
  return r;
}

template <int N, int O>
VecJet<N, O> operator+(const VecJet<N, O>& a, const VecJet<N, O>& b) {
  VecJet<N, O> r{JetNoInit{}};
  r.v = a.v + b.v;
  r.J = a.J + b.J;
  r.linear = a.linear && b.linear;
  if constexpr (O == 2) {
    for (int i = 0; i < 3 && !r.linear; ++i) {  // H of a linear jet is never read
      if (a.linear)
        r.H[i] = b.H[i];
      else if (b.linear)
        r.H[i] = a.H[i];
      else
        r.H[i] = a.H[i] + b.H[i];
    }
  }
  return r;
}

template <int N, int O>
ScalarJet<N, O> dot(const VecJet<N, O>& a, const VecJet<N, O>& b) {
  ScalarJet<N, O> r{JetNoInit{}};
  r.v = a.v.dot(b.v);
  r.g = a.J.transpose() * b.v + b.J.transpose() * a.v;
  if constexpr (O == 2) {
    const Eigen::Matrix<double, N, N> m = a.J.transpose() * b.J;
    r.H = m + m.transpose();
    for (int i = 0; i < 3; ++i) {
      if (!a.linear) r.H += b.v[i] * a.H[i];
      if (!b.linear) r.H += a.v[i] * b.H[i];
    }
  }
  return r;
}

template <int N, int O>
VecJet<N, O> cross(const VecJet<N, O>& a, const VecJet<N, O>& b) {
  VecJet<N, O> r{JetNoInit{}};
  r.v = a.v.cross(b.v);
  Eigen::Matrix3d ax, bx;
  ax << 0, -a.v.z(), a.v.y(), a.v.z(), 0, -a.v.x(), -a.v.y(), a.v.x(), 0;
  bx << 0, -b.v.z(), b.v.y(), b.v.z(), 0, -b.v.x(), -b.v.y(), b.v.x(), 0;
  r.J = ax * b.J - bx * a.J;
  if constexpr (O == 2) {
    // c_i = eps_ijk a_j b_k: (i, j, k) cyclic with sign +, anticyclic with sign -
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3, k = (i + 2) % 3;
      const Eigen::Matrix<double, N, N> m =
          a.J.row(j).transpose() * b.J.row(k) - a.J.row(k).transpose() * b.J.row(j);
      r.H[i] = m + m.transpose();
      if (!b.linear) r.H[i] += a.v[j] * b.H[k] - a.v[k] * b.H[j];
      if (!a.linear) r.H[i] += b.v[k] * a.H[j] - b.v[j] * a.H[k];
    }
  }
  return r;
}

/// n = s / |s| (|s| > 0 required; the caller guards degenerate geometry).
template <int N, int O>
VecJet<N, O> normalise(const VecJet<N, O>& s) {
  VecJet<N, O> r{JetNoInit{}};
  const double len = s.v.norm();
  const Eigen::Vector3d n = s.v / len;
  const Eigen::Matrix3d P = (Eigen::Matrix3d::Identity() - n * n.transpose()) / len;
  r.v = n;
  r.J = P * s.J;
  if constexpr (O == 2) {
    const double il2 = 1.0 / (len * len);
    for (int i = 0; i < 3; ++i) {
      Eigen::Matrix3d T;
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k)
          T(j, k) = -((i == j) * n[k] + (i == k) * n[j] + (j == k) * n[i] - 3.0 * n[i] * n[j] * n[k]) * il2;
      r.H[i] = s.J.transpose() * T * s.J;
      if (!s.linear)
        for (int j = 0; j < 3; ++j) r.H[i] += P(i, j) * s.H[j];
    }
  }
  return r;
}

template <int N, int O>
VecJet<N, O> scaled(const VecJet<N, O>& a, double c) {
  VecJet<N, O> r;
  r.v = c * a.v;
  r.J = c * a.J;
  r.linear = a.linear;
  if constexpr (O == 2)
    if (!r.linear)
      for (int i = 0; i < 3; ++i) r.H[i] = c * a.H[i];
  return r;
}

/// The product s u of a scalar jet and a vector jet.
template <int N, int O>
VecJet<N, O> operator*(const ScalarJet<N, O>& s, const VecJet<N, O>& u) {
  VecJet<N, O> r{JetNoInit{}};
  r.v = s.v * u.v;
  r.J = u.v * s.g.transpose() + s.v * u.J;
  r.linear = false;
  if constexpr (O == 2)
    for (int i = 0; i < 3; ++i) {
      const Eigen::Matrix<double, N, N> m = s.g * u.J.row(i);
      r.H[i] = u.v[i] * s.H + m + m.transpose();
      if (!u.linear) r.H[i] += s.v * u.H[i];
    }
  return r;
}

/// The product a b of two scalar jets: (ab)' = b a' + a b', (ab)'' = b a'' + a b'' + a' b'^T + b' a'^T.
template <int N, int O>
ScalarJet<N, O> operator*(const ScalarJet<N, O>& a, const ScalarJet<N, O>& b) {
  ScalarJet<N, O> r{JetNoInit{}};
  r.v = a.v * b.v;
  r.g = b.v * a.g + a.v * b.g;
  if constexpr (O == 2) {
    const Eigen::Matrix<double, N, N> m = a.g * b.g.transpose();
    r.H = b.v * a.H + a.v * b.H + m + m.transpose();
  }
  return r;
}

template <int N, int O>
ScalarJet<N, O> operator-(const ScalarJet<N, O>& a, const ScalarJet<N, O>& b) {
  ScalarJet<N, O> r{JetNoInit{}};
  r.v = a.v - b.v;
  r.g = a.g - b.g;
  if constexpr (O == 2) r.H = a.H - b.H;
  return r;
}

template <int N, int O>
ScalarJet<N, O> operator+(const ScalarJet<N, O>& a, const ScalarJet<N, O>& b) {
  ScalarJet<N, O> r{JetNoInit{}};
  r.v = a.v + b.v;
  r.g = a.g + b.g;
  if constexpr (O == 2) r.H = a.H + b.H;
  return r;
}

template <int N, int O>
ScalarJet<N, O> operator*(double c, const ScalarJet<N, O>& a) {
  ScalarJet<N, O> r{JetNoInit{}};
  r.v = c * a.v;
  r.g = c * a.g;
  if constexpr (O == 2) r.H = c * a.H;
  return r;
}

/// atan2(p, q) (p^2 + q^2 > 0 required), in (-pi, pi].
template <int N, int O>
ScalarJet<N, O> atan2(const ScalarJet<N, O>& p, const ScalarJet<N, O>& q) {
  ScalarJet<N, O> r{JetNoInit{}};
  const double r2 = p.v * p.v + q.v * q.v, ir4 = 1.0 / (r2 * r2);
  const double fp = q.v / r2, fq = -p.v / r2, fpp = -2.0 * p.v * q.v * ir4, fpq = (p.v * p.v - q.v * q.v) * ir4;
  r.v = std::atan2(p.v, q.v);
  r.g = fp * p.g + fq * q.g;
  if constexpr (O == 2) {
    const Eigen::Matrix<double, N, N> m = p.g * q.g.transpose();
    r.H = fp * p.H + fq * q.H + fpp * (p.g * p.g.transpose() - q.g * q.g.transpose()) + fpq * (m + m.transpose());
  }
  return r;
}

}  // namespace tearlab::fem
