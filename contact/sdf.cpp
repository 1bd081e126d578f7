// tearlab::contact — signed-distance shapes (formulas in contact/sdf.hpp).
#include "contact/sdf.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace tearlab::contact {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

/// Value and derivatives of a function F(rho, z) of the meridian half-plane.
///   f_rho_over_rho: F_rho / rho, supplied by the caller because its limit on the axis depends on
///   the feature (finite for a vertex on the axis, undefined for a slanted or vertical edge).
struct Profile2 {
  double phi = 0.0;
  Eigen::Vector2d grad = Eigen::Vector2d::Zero();   // (F_rho, F_z)
  Eigen::Matrix2d hess = Eigen::Matrix2d::Zero();   // [[F_rr, F_rz], [F_rz, F_zz]]
  double f_rho_over_rho = 0.0;
  int feature = 0;
};

/// Lifts F(rho, z) to 3-D with the axisymmetric formulas of sdf.hpp. On the axis rho_hat = x_hat.
SdfEval lift_axisymmetric(const Eigen::Vector3d& x, double rho, const Profile2& p) {
  Eigen::Vector3d rh = Eigen::Vector3d::UnitX();
  if (rho > 0.0) rh = Eigen::Vector3d(x.x() / rho, x.y() / rho, 0.0);
  const Eigen::Vector3d az(-rh.y(), rh.x(), 0.0);
  const Eigen::Vector3d zh = Eigen::Vector3d::UnitZ();
  SdfEval e;
  e.phi = p.phi;
  e.grad = p.grad(0) * rh + p.grad(1) * zh;
  e.hess = p.hess(0, 0) * rh * rh.transpose() +
           p.hess(0, 1) * (rh * zh.transpose() + zh * rh.transpose()) +
           p.hess(1, 1) * zh * zh.transpose() + p.f_rho_over_rho * az * az.transpose();
  e.feature = p.feature;
  return e;
}

/// Exact 2-D SDF of a convex polygon with counter-clockwise vertices, with gradient and
/// Hessian. Edge k runs from vertex k to vertex k+1 (mod n); its outward normal is
/// (e_y, -e_x) for the unit edge direction e.
///   inside (all signed edge distances d_k <= 0): phi = max_k d_k (first maximiser), feature k;
///   outside: the nearest of all edge segments; if its interior is nearest, phi = d_k,
///   grad = n_k, hess = 0, feature k; if vertex v is nearest, phi = |p - P_v|,
///   grad = (p - P_v)/phi, hess = (I - grad grad^T)/phi, feature n + v.
/// `rho` = p.x() >= 0 is used only for f_rho_over_rho (see Profile2).
template <int N>
Profile2 convex_polygon_sdf(const std::array<Eigen::Vector2d, N>& v, const Eigen::Vector2d& p) {
  std::array<Eigen::Vector2d, N> dir, nrm;
  std::array<double, N> len, d;
  bool inside = true;
  for (int k = 0; k < N; ++k) {
    const Eigen::Vector2d edge = v[(k + 1) % N] - v[k];
    len[k] = edge.norm();
    dir[k] = edge / len[k];
    nrm[k] = Eigen::Vector2d(dir[k].y(), -dir[k].x());
    d[k] = nrm[k].dot(p - v[k]);
    if (d[k] > 0.0) inside = false;
  }
  Profile2 out;
  const double rho = p.x();
  if (inside) {
    int kmax = 0;
    for (int k = 1; k < N; ++k)
      if (d[k] > d[kmax]) kmax = k;
    out.phi = d[kmax];
    out.grad = nrm[kmax];
    out.feature = kmax;
    out.f_rho_over_rho = rho > 0.0 ? nrm[kmax].x() / rho : 0.0;
    return out;
  }
  double best = kInf;
  int best_edge = 0;
  int best_vertex = -1;  // -1: the edge interior is nearest
  for (int k = 0; k < N; ++k) {
    const double s = dir[k].dot(p - v[k]);
    double dist;
    int vert = -1;
    if (s <= 0.0) {
      dist = (p - v[k]).norm();
      vert = k;
    } else if (s >= len[k]) {
      dist = (p - v[(k + 1) % N]).norm();
      vert = (k + 1) % N;
    } else {
      dist = std::abs(d[k]);
    }
    if (dist < best) {
      best = dist;
      best_edge = k;
      best_vertex = vert;
    }
  }
  if (best_vertex < 0) {
    out.phi = d[best_edge];
    out.grad = nrm[best_edge];
    out.feature = best_edge;
    out.f_rho_over_rho = rho > 0.0 ? nrm[best_edge].x() / rho : 0.0;
  } else {
    const Eigen::Vector2d w = p - v[best_vertex];
    out.phi = w.norm();
    out.grad = w / out.phi;
    out.hess = (Eigen::Matrix2d::Identity() - out.grad * out.grad.transpose()) / out.phi;
    out.feature = N + best_vertex;
    if (rho > 0.0)
      out.f_rho_over_rho = out.grad.x() / rho;
    else if (v[best_vertex].x() == 0.0)
      out.f_rho_over_rho = 1.0 / out.phi;  // vertex on the axis: F_rho / rho -> 1 / phi
  }
  return out;
}

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

bool positive_or_inf(double h) { return h > 0.0 && !std::isnan(h); }

}  // namespace

// ------------------------------------------------------------------ CylinderSdf

CylinderSdf::CylinderSdf(double diameter, double height)
    : m_radius(0.5 * diameter), m_height(height) {
  require(diameter > 0.0 && std::isfinite(diameter), "CylinderSdf: diameter must be > 0");
  require(positive_or_inf(height), "CylinderSdf: height must be > 0 or +inf");
}

SdfEval CylinderSdf::eval(const Eigen::Vector3d& x) const {
  const double rho = std::hypot(x.x(), x.y());
  if (std::isinf(m_height)) {
    Profile2 p;
    p.phi = rho - m_radius;
    p.grad = Eigen::Vector2d(1.0, 0.0);
    p.f_rho_over_rho = rho > 0.0 ? 1.0 / rho : 0.0;
    p.feature = 0;
    return lift_axisymmetric(x, rho, p);
  }
  const double R = m_radius, h = 0.5 * m_height;
  // CCW rectangle in the (rho, z) plane; edge 0 = lateral surface, 1 = top, 3 = bottom.
  const std::array<Eigen::Vector2d, 4> v{Eigen::Vector2d(R, -h), Eigen::Vector2d(R, h),
                                         Eigen::Vector2d(-R, h), Eigen::Vector2d(-R, -h)};
  return lift_axisymmetric(x, rho, convex_polygon_sdf<4>(v, Eigen::Vector2d(rho, x.z())));
}

// ------------------------------------------------------------------ BoxSdf

BoxSdf::BoxSdf(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) : m_lo(lo), m_hi(hi) {
  for (int i = 0; i < 3; ++i)
    require(lo(i) < hi(i) && !std::isnan(lo(i)) && !std::isnan(hi(i)), "BoxSdf: need lo < hi");
}

SdfEval BoxSdf::eval(const Eigen::Vector3d& x) const {
  Eigen::Vector3d q, s;
  for (int i = 0; i < 3; ++i) {
    const double below = m_lo(i) - x(i), above = x(i) - m_hi(i);
    // Ties (exactly on the mid-plane of a finite slab) go to the upper side.
    if (below > above) {
      q(i) = below;
      s(i) = -1.0;
    } else {
      q(i) = above;
      s(i) = 1.0;
    }
  }
  SdfEval e;
  e.grad.setZero();
  e.hess.setZero();
  const int pow3[3] = {1, 3, 9};
  if (q.maxCoeff() > 0.0) {
    double sum2 = 0.0;
    int active = 0, feature = 0;
    for (int i = 0; i < 3; ++i) {
      if (q(i) > 0.0) {
        sum2 += q(i) * q(i);
        e.grad(i) = s(i) * q(i);
        ++active;
        feature += pow3[i] * (s(i) > 0.0 ? 2 : 1);
      }
    }
    e.phi = std::sqrt(sum2);
    e.grad /= e.phi;
    if (active > 1) {
      for (int i = 0; i < 3; ++i)
        if (q(i) > 0.0) e.hess(i, i) = 1.0;
      e.hess -= e.grad * e.grad.transpose();
      e.hess /= e.phi;
    }
    e.feature = feature;
    return e;
  }
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (q(i) > q(k)) k = i;
  e.phi = q(k);
  e.grad(k) = s(k);
  e.feature = pow3[k] * (s(k) > 0.0 ? 2 : 1);
  return e;
}

// ------------------------------------------------------------------ BladeSdf

namespace {
Eigen::Matrix3d blade_frame(double alpha) {
  Eigen::Matrix3d q;
  q.col(0) = Eigen::Vector3d(std::cos(alpha), 0.0, -std::sin(alpha));  // e_n, front normal
  q.col(1) = Eigen::Vector3d(0.0, 1.0, 0.0);                          // e_b, width
  q.col(2) = Eigen::Vector3d(std::sin(alpha), 0.0, std::cos(alpha));   // e_h, long axis
  return q;
}
void check_blade(double width, double thickness, double height, double tilt) {
  require(width > 0.0 && std::isfinite(width), "BladeSdf: width must be > 0");
  require(thickness > 0.0 && std::isfinite(thickness), "BladeSdf: thickness must be > 0");
  require(positive_or_inf(height), "BladeSdf: height must be > 0 or +inf");
  require(std::abs(tilt) < 0.5 * kPi, "BladeSdf: |tilt| must be < pi/2");
}
}  // namespace

BladeSdf::BladeSdf(double width, double thickness, double height, double tilt_rad)
    : m_frame((check_blade(width, thickness, height, tilt_rad), blade_frame(tilt_rad))),
      m_box(Eigen::Vector3d(-0.5 * thickness, -0.5 * width, 0.0),
            Eigen::Vector3d(0.5 * thickness, 0.5 * width, height)) {}

SdfEval BladeSdf::eval(const Eigen::Vector3d& x) const {
  SdfEval e = m_box.eval(m_frame.transpose() * x);
  e.grad = m_frame * e.grad;
  e.hess = m_frame * e.hess * m_frame.transpose();
  return e;
}

// ------------------------------------------------------------------ ConeSdf

ConeSdf::ConeSdf(double half_angle_rad, double height)
    : m_beta(half_angle_rad),
      m_height(height),
      m_cos(std::cos(half_angle_rad)),
      m_sin(std::sin(half_angle_rad)) {
  require(half_angle_rad > 0.0 && half_angle_rad < 0.5 * kPi,
          "ConeSdf: half angle must be in (0, pi/2)");
  require(positive_or_inf(height), "ConeSdf: height must be > 0 or +inf");
}

double ConeSdf::radius_at(double z) const {
  if (z <= 0.0) return 0.0;
  return z * std::tan(m_beta);
}

SdfEval ConeSdf::eval(const Eigen::Vector3d& x) const {
  const double rho = std::hypot(x.x(), x.y());
  if (std::isinf(m_height)) {
    if (rho * m_sin + x.z() * m_cos < 0.0) {  // w.u < 0: nearest to the apex
      SdfEval e;
      e.phi = x.norm();
      e.grad = x / e.phi;
      e.hess = (Eigen::Matrix3d::Identity() - e.grad * e.grad.transpose()) / e.phi;
      e.feature = 3;
      return e;
    }
    Profile2 p;
    p.phi = rho * m_cos - x.z() * m_sin;
    p.grad = Eigen::Vector2d(m_cos, -m_sin);
    p.f_rho_over_rho = rho > 0.0 ? m_cos / rho : 0.0;
    p.feature = 0;
    return lift_axisymmetric(x, rho, p);
  }
  const double rt = radius_at(m_height);
  // CCW triangle in the (rho, z) plane: edge 0 lateral, 1 top cap; vertex 3 apex, 4 top rim.
  const std::array<Eigen::Vector2d, 3> v{Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(rt, m_height),
                                         Eigen::Vector2d(-rt, m_height)};
  return lift_axisymmetric(x, rho, convex_polygon_sdf<3>(v, Eigen::Vector2d(rho, x.z())));
}

// ------------------------------------------------------------------ RoundedSdf

RoundedSdf::RoundedSdf(std::shared_ptr<const SdfShape> inner, double radius, const Eigen::Vector3d& offset)
    : m_inner(std::move(inner)), m_radius(radius), m_offset(offset) {
  require(m_inner != nullptr, "RoundedSdf: inner shape must not be null");
  require(radius >= 0.0 && std::isfinite(radius), "RoundedSdf: radius must be >= 0 and finite");
  require(offset.allFinite(), "RoundedSdf: offset must be finite");
}

SdfEval RoundedSdf::eval(const Eigen::Vector3d& x) const {
  SdfEval e = m_inner->eval(x - m_offset);
  e.phi -= m_radius;
  return e;
}

// ------------------------------------------------------------------ HalfSpaceSdf

HalfSpaceSdf::HalfSpaceSdf(const Eigen::Vector3d& normal, double offset)
    : m_normal(normal), m_offset(offset) {
  const double n = normal.norm();
  require(n > 0.0 && std::isfinite(n), "HalfSpaceSdf: normal must be non-zero");
  m_normal /= n;
}

SdfEval HalfSpaceSdf::eval(const Eigen::Vector3d& x) const {
  SdfEval e;
  e.phi = m_normal.dot(x) - m_offset;
  e.grad = m_normal;
  e.hess.setZero();
  e.feature = 0;
  return e;
}

}  // namespace tearlab::contact
