// tearlab::contact — point-edge repulsion (formulas in contact/point_edge_repulsion.hpp).
#include "contact/point_edge_repulsion.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>

namespace tearlab::contact {

namespace {

// A scalar with its gradient and Hessian in the three invariants z = (q.q, q.e, e.e).
struct Z3 {
  double v = 0;
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
};

Z3 variable(double v, int k) {
  Z3 r;
  r.v = v;
  r.g[k] = 1.0;
  return r;
}

Z3 operator*(const Z3& a, const Z3& b) {
  Z3 r;
  r.v = a.v * b.v;
  r.g = b.v * a.g + a.v * b.g;
  const Eigen::Matrix3d m = a.g * b.g.transpose();
  r.H = b.v * a.H + a.v * b.H + m + m.transpose();
  return r;
}

Z3 operator-(const Z3& a, const Z3& b) {
  Z3 r;
  r.v = a.v - b.v;
  r.g = a.g - b.g;
  r.H = a.H - b.H;
  return r;
}

// f(a) from f, f', f'' at a.v
Z3 compose(const Z3& a, double f, double f1, double f2) {
  Z3 r;
  r.v = f;
  r.g = f1 * a.g;
  r.H = f1 * a.H + f2 * a.g * a.g.transpose();
  return r;
}

struct Invariants {
  double qq, qe, ee;
};

Invariants invariants(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d q = p - a, e = b - a;
  return {q.dot(q), q.dot(e), e.dot(e)};
}

// s and u of the file comment, or false when E = 0 (outside the range or the edge's span, or d = 0)
bool in_range(const Invariants& z, double range, double& s, double& u) {
  if (!(z.ee > 0)) return false;
  s = z.qe / z.ee;
  u = z.qq - z.qe * z.qe / z.ee;
  return s > 0 && s < 1 && u < range * range && u > 1e-24 * z.ee;
}

}  // namespace

double point_edge_repulsion_energy(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   double k, double range) {
  double s = 0, u = 0;
  if (!in_range(invariants(p, a, b), range, s, u)) return 0.0;
  const double gap = range - std::sqrt(u), w = 16.0 * s * s * (1 - s) * (1 - s);
  return w * 0.5 * k * gap * gap;
}

PointEdgePotential point_edge_repulsion(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                        const Eigen::Vector3d& b, double k, double range, HessianMode mode,
                                        bool hessian) {
  PointEdgePotential out;
  const Invariants zi = invariants(p, a, b);
  double s0 = 0, u0 = 0;
  if (!in_range(zi, range, s0, u0)) return out;
  const Z3 qq = variable(zi.qq, 0), qe = variable(zi.qe, 1), ee = variable(zi.ee, 2);
  const Z3 inv_ee = compose(ee, 1.0 / zi.ee, -1.0 / (zi.ee * zi.ee), 2.0 / (zi.ee * zi.ee * zi.ee));
  const Z3 s = qe * inv_ee;
  const Z3 u = qq - qe * qe * inv_ee;
  const double d = std::sqrt(u.v);
  const Z3 dj = compose(u, d, 0.5 / d, -0.25 / (d * u.v));
  const double gap = range - d;
  const Z3 phi = compose(dj, 0.5 * k * gap * gap, -k * gap, k);
  const double sv = s.v, om = 1 - sv;
  // w = 16 s^2 (1 - s)^2: w' = 32 s (1 - s)(1 - 2 s), w'' = 32 (1 - 6 s + 6 s^2)
  const Z3 w = compose(s, 16 * sv * sv * om * om, 32 * sv * om * (1 - 2 * sv), 32 * (1 - 6 * sv + 6 * sv * sv));
  const Z3 E = w * phi;
  out.value = E.v;

  // gradients of the invariants in x = (p, a, b), q = p - a, e = b - a
  const Eigen::Vector3d q = p - a, e = b - a;
  Eigen::Matrix<double, 9, 3> G;
  G.col(0) << 2 * q, -2 * q, Eigen::Vector3d::Zero();
  G.col(1) << e, -e - q, q;
  G.col(2) << Eigen::Vector3d::Zero(), -2 * e, 2 * e;
  out.gradient = G * E.g;
  if (!hessian) return out;
  // constant Hessians of the invariants, in 3 x 3 identity blocks: qq: 2 [1 -1 0; -1 1 0; 0 0 0],
  // qe: [0 -1 1; -1 2 -1; 1 -1 0], ee: 2 [0 0 0; 0 1 -1; 0 -1 1]
  const double Mqq[3][3] = {{2, -2, 0}, {-2, 2, 0}, {0, 0, 0}};
  const double Mqe[3][3] = {{0, -1, 1}, {-1, 2, -1}, {1, -1, 0}};
  const double Mee[3][3] = {{0, 0, 0}, {0, 2, -2}, {0, -2, 2}};
  Eigen::Matrix<double, 9, 9> H = G * E.H * G.transpose();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const double m = E.g[0] * Mqq[r][c] + E.g[1] * Mqe[r][c] + E.g[2] * Mee[r][c];
      H.block<3, 3>(3 * r, 3 * c).diagonal().array() += m;
    }
  if (mode == HessianMode::PSD) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> es(H);
    H = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() * es.eigenvectors().transpose();
  }
  out.hessian = H;
  return out;
}

}  // namespace tearlab::contact
