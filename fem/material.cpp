#include "fem/material.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

namespace tearlab::fem {

Voigt33 J2Material::elastic_matrix() const {
  const double c = E / (1.0 - nu * nu);
  Voigt33 C;
  C << c, c * nu, 0, c * nu, c, 0, 0, 0, c * 0.5 * (1.0 - nu);
  return C;
}

namespace {

// Rows: the common orthonormal eigenbasis of C and P.
const Voigt33& eigen_basis() {
  static const Voigt33 Q = [] {
    const double r = 1.0 / std::sqrt(2.0);
    Voigt33 q;
    q << r, r, 0, -r, r, 0, 0, 0, 1;
    return q;
  }();
  return Q;
}

const Voigt33& p_matrix() {
  static const Voigt33 P = [] {
    Voigt33 p;
    p << 2, -1, 0, -1, 2, 0, 0, 0, 6;
    return Voigt33(p / 3.0);
  }();
  return P;
}

}  // namespace

PointResponse j2_point(const J2Material& m, const Voigt& eps, const PointState& n) {
  PointResponse r;
  const Voigt33 C = m.elastic_matrix();
  const Voigt ee_tr = eps - n.eps_p;
  const Voigt s_tr = C * ee_tr;
  const Voigt33& P = p_matrix();
  r.updated = n;
  const double f_tr = 0.5 * s_tr.dot(P * s_tr) - m.sigma_y * m.sigma_y / 3.0;
  if (!std::isfinite(m.sigma_y) || f_tr <= 0.0) {
    r.sigma = s_tr;
    r.tangent = C;
    r.elastic = 0.5 * ee_tr.dot(s_tr);
    r.W = r.elastic;
    return r;
  }
  // eigen components of the trial stress; eigenvalues of P: 1/3, 1, 2
  const Voigt33& Q = eigen_basis();
  const Voigt st = Q * s_tr;
  const double G = 0.5 * m.E / (1.0 + m.nu);
  const double c1 = m.E / (3.0 * (1.0 - m.nu)), c2 = 2.0 * G;
  const double sy2 = m.sigma_y * m.sigma_y / 3.0;
  auto f_of = [&](double dg, double* df) {
    const double d1 = 1.0 + c1 * dg, d2 = 1.0 + c2 * dg;
    const double a1 = st[0] * st[0] / (d1 * d1), a2 = st[1] * st[1] / (d2 * d2), a3 = st[2] * st[2] / (d2 * d2);
    const double f = 0.5 * (a1 / 3.0 + a2 + 2.0 * a3) - sy2;
    *df = -(a1 / 3.0 * c1 / d1 + (a2 + 2.0 * a3) * c2 / d2);
    return f;
  };
  double dg = 0.0;
  for (int it = 0; it < 100; ++it) {
    double df = 0.0;
    const double f = f_of(dg, &df);
    const double step = -f / df;
    dg += step;
    if (std::abs(f) <= 1e-14 * sy2 || std::abs(step) <= 1e-15 * (1.0 + dg)) break;
  }
  const double d1 = 1.0 + c1 * dg, d2 = 1.0 + c2 * dg;
  const Voigt sh(st[0] / d1, st[1] / d2, st[2] / d2);
  r.sigma = Q.transpose() * sh;
  // Xi = Q^T diag(1 / (C_hat^-1 + dg P_hat)) Q, C_hat = (E/(1-nu), 2G, G), P_hat = (1/3, 1, 2)
  const Voigt xi(1.0 / ((1.0 - m.nu) / m.E + dg / 3.0), 1.0 / (1.0 / (2.0 * G) + dg), 1.0 / (1.0 / G + 2.0 * dg));
  const Voigt33 Xi = Q.transpose() * xi.asDiagonal() * Q;
  const Voigt nvec = Xi * (P * r.sigma);
  const double den = (P * r.sigma).dot(nvec);
  r.tangent = Xi - nvec * nvec.transpose() / den;
  const Voigt deps_p = dg * (P * r.sigma);
  r.updated.eps_p = n.eps_p + deps_p;
  r.dissipation = r.sigma.dot(deps_p);
  r.updated.eq_plastic = n.eq_plastic + r.dissipation / m.sigma_y;
  const Voigt ee = eps - r.updated.eps_p;
  r.elastic = 0.5 * ee.dot(C * ee);
  r.W = r.elastic + r.dissipation;
  r.plastic = true;
  return r;
}

ThicknessQuadrature thickness_quadrature(ThicknessRule rule, int n, double h) {
  if (n < 1) throw std::invalid_argument("thickness quadrature: need at least one point");
  ThicknessQuadrature q;
  q.z.resize(static_cast<std::size_t>(n));
  q.w.resize(static_cast<std::size_t>(n));
  switch (rule) {
    case ThicknessRule::Simpson: {
      if (n < 3 || n % 2 == 0)
        throw std::invalid_argument("Simpson's rule through the thickness needs an odd number >= 3 of points, got " +
                                    std::to_string(n));
      const double dz = h / (n - 1);
      for (int k = 0; k < n; ++k) {
        q.z[k] = -0.5 * h + k * dz;
        q.w[k] = dz / 3.0 * ((k == 0 || k == n - 1) ? 1.0 : (k % 2 == 1 ? 4.0 : 2.0));
      }
      break;
    }
    case ThicknessRule::Midpoint: {
      for (int k = 0; k < n; ++k) {
        q.z[k] = -0.5 * h + (k + 0.5) * h / n;
        q.w[k] = h / n;
      }
      break;
    }
    case ThicknessRule::Gauss: {
      // Golub–Welsch: eigenvalues of the Jacobi matrix of the Legendre polynomials
      Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, n);
      for (int k = 1; k < n; ++k) J(k, k - 1) = J(k - 1, k) = k / std::sqrt(4.0 * k * k - 1.0);
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(J);
      for (int k = 0; k < n; ++k) {
        q.z[k] = 0.5 * h * es.eigenvalues()[k];
        const double v0 = es.eigenvectors()(0, k);
        q.w[k] = h * v0 * v0;  // 2 v0^2 on [-1, 1], times h/2
      }
      break;
    }
  }
  return q;
}

SectionResponse section_response(const J2Material& m, const ThicknessQuadrature& q, const Voigt& eps_m,
                                 const Voigt& kappa, const std::vector<PointState>& states, bool need_tangent,
                                 bool need_states) {
  SectionResponse s;
  if (need_states) s.updated.resize(q.z.size());
  for (std::size_t k = 0; k < q.z.size(); ++k) {
    const double z = q.z[k], w = q.w[k];
    const PointResponse p = j2_point(m, eps_m + z * kappa, states[k]);
    s.W += w * p.W;
    s.elastic += w * p.elastic;
    s.dissipation += w * p.dissipation;
    s.grad.head<3>() += w * p.sigma;
    s.grad.tail<3>() += (w * z) * p.sigma;
    if (need_tangent) {
      s.tangent.block<3, 3>(0, 0) += w * p.tangent;
      s.tangent.block<3, 3>(0, 3) += (w * z) * p.tangent;
      s.tangent.block<3, 3>(3, 3) += (w * z * z) * p.tangent;
    }
    if (need_states) s.updated[k] = p.updated;
  }
  if (need_tangent) s.tangent.block<3, 3>(3, 0) = s.tangent.block<3, 3>(0, 3).transpose();
  return s;
}

std::pair<double, double> principal_strains(const Voigt& eps) {
  const double c = 0.5 * (eps[0] + eps[1]);
  const double r = std::hypot(0.5 * (eps[0] - eps[1]), 0.5 * eps[2]);
  return {c + r, c - r};
}

}  // namespace tearlab::fem
