// tearlab::contact — rigid translating tools (formulas in contact/tool.hpp).
#include "contact/tool.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include <Eigen/LU>

namespace tearlab::contact {

Tool::Tool(std::shared_ptr<const SdfShape> shape, const Eigen::Matrix3d& rotation,
           const Eigen::Vector3d& start, const Eigen::Vector3d& direction, double speed,
           double travel)
    : m_shape(std::move(shape)),
      m_rotation(rotation),
      m_start(start),
      m_direction(direction),
      m_speed(speed),
      m_travel(travel) {
  if (!m_shape) throw std::invalid_argument("Tool: shape is null");
  const double dn = direction.norm();
  if (!(dn > 0.0) || !std::isfinite(dn)) throw std::invalid_argument("Tool: zero direction");
  m_direction /= dn;
  if (!(speed >= 0.0) || !std::isfinite(speed)) throw std::invalid_argument("Tool: speed < 0");
  if (!(travel >= 0.0)) throw std::invalid_argument("Tool: travel < 0");
  const double orth = (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).norm();
  if (!(orth < 1e-9) || rotation.determinant() < 0.0)
    throw std::invalid_argument("Tool: rotation is not a proper rotation matrix");
}

double Tool::travelled(double t) const {
  if (m_speed == 0.0 || t <= 0.0) return 0.0;
  return std::min(m_speed * t, m_travel);
}

Eigen::Vector3d Tool::position(double t) const { return m_start + m_direction * travelled(t); }

Eigen::Vector3d Tool::velocity(double t) const {
  if (m_speed == 0.0 || t < 0.0 || m_speed * t >= m_travel) return Eigen::Vector3d::Zero();
  return m_speed * m_direction;
}

SdfEval Tool::eval(const Eigen::Vector3d& x_world, double t) const {
  return eval_at(x_world, position(t));
}

SdfEval Tool::eval_at(const Eigen::Vector3d& x_world, const Eigen::Vector3d& position) const {
  SdfEval e = m_shape->eval(m_rotation.transpose() * (x_world - position));
  e.grad = m_rotation * e.grad;
  e.hess = m_rotation * e.hess * m_rotation.transpose();
  return e;
}

Tool make_tool(const ToolSpec& spec) {
  const double inf = std::numeric_limits<double>::infinity();
  const double height = (spec.height > 0.0) ? spec.height : inf;
  const Eigen::Vector3d& d = spec.direction;
  const double dh = std::hypot(d.x(), d.y());
  Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
  std::shared_ptr<const SdfShape> shape;
  if (spec.shape == "cylinder") {
    shape = std::make_shared<CylinderSdf>(spec.diameter, height);
  } else if (spec.shape == "cone") {
    auto cone = std::make_shared<ConeSdf>(spec.half_angle_rad, height);
    if (!(spec.tip_radius >= 0.0 && std::isfinite(spec.tip_radius)))
      throw std::invalid_argument("make_tool: the cone's tip radius must be >= 0 and finite");
    if (spec.tip_radius > 0.0)
      shape = std::make_shared<RoundedSdf>(cone, spec.tip_radius,
                                           Eigen::Vector3d(0.0, 0.0, spec.tip_radius / std::sin(spec.half_angle_rad)));
    else
      shape = cone;
  } else if (spec.shape == "blade") {
    if (!(dh > 1e-12 * d.norm()))
      throw std::invalid_argument("make_tool: a blade needs a direction with a horizontal part");
    const double c = d.x() / dh, s = d.y() / dh;
    rot << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
    shape = std::make_shared<BladeSdf>(spec.blade_width, spec.blade_thickness, height,
                                       spec.tilt_rad);
  } else {
    throw std::invalid_argument("make_tool: unknown shape '" + spec.shape +
                                "' (cylinder | blade | cone)");
  }
  return Tool(shape, rot, spec.start, spec.direction, spec.speed, spec.travel);
}

Tool make_substrate(double z_s) {
  return Tool(std::make_shared<HalfSpaceSdf>(Eigen::Vector3d::UnitZ(), z_s),
              Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), 0.0,
              0.0);
}

}  // namespace tearlab::contact
