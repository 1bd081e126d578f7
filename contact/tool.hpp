#pragma once
// tearlab::contact — a rigid tool: an SDF shape (contact/sdf.hpp) plus a prescribed rigid
// translation. Shared by the explicit lattice solver and the implicit FEM.
//
// Motion (fixed orientation, no rotation):
//   s(t) = clamp(speed * t, 0, travel)          distance travelled [length]
//   p(t) = p0 + d s(t)                          reference point of the tool [length]
//   v(t) = speed d while 0 <= speed t < travel, else 0      [length / time]
// with d the unit motion direction. The tool frame (in which the shape is written) is placed
// by a rotation R (columns = the tool-frame axes in world coordinates):
//   x_tool = R^T (x_world - p(t)),
//   phi_world(x) = phi(x_tool), grad_world = R grad, hess_world = R hess R^T.
// The material velocity of every surface point of the tool is v(t) (pure translation), so the
// relative sliding velocity of a sheet point is v_point - v(t).
//
// make_tool() builds R for in-plane motion so that the tool frame's +x axis is the horizontal
// part of d: R = rotation about z_hat by atan2(d_y, d_x). The blade therefore always leans into
// its motion (contact/sdf.hpp, BladeSdf); the axisymmetric cylinder and cone get R = I.

#include <limits>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "contact/sdf.hpp"

namespace tearlab::contact {

/// Plain parameters of a tool (no file format here; io/scenario.hpp maps onto this).
/// Lengths in h, angles in RADIANS, speed in length/time.
struct ToolSpec {
  std::string shape;              ///< "cylinder" | "blade" | "cone"
  double diameter = 0.0;          ///< cylinder: D
  double blade_width = 0.0;       ///< blade: b, across the path (tool-frame y)
  double blade_thickness = 0.0;   ///< blade: t, along the motion before tilting
  double tilt_rad = 0.0;          ///< blade: alpha, lean into the motion (PRL: pi/4)
  double half_angle_rad = 0.0;    ///< cone: beta
  /// cone: radius of its rounded tip, 0 sharp (RoundedSdf in contact/sdf.hpp: the sharp cone's
  /// lateral surface, a spherical cap of this radius at the tip; the reference point stays the
  /// sharp cone's apex)
  double tip_radius = 0.0;
  /// Extent along the tool's axis: cylinder height, blade height H, cone height.
  /// <= 0 or +inf means infinite (a blade of infinite height is allowed too).
  double height = std::numeric_limits<double>::infinity();
  Eigen::Vector3d start = Eigen::Vector3d::Zero();       ///< p0, world coordinates
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  ///< d (normalised by make_tool)
  double speed = 0.0;                                    ///< >= 0
  double travel = std::numeric_limits<double>::infinity();  ///< >= 0, +inf = no stop
};

/// A rigid translating tool. Copyable (the shape is shared and immutable); all const members
/// are thread-safe.
class Tool {
 public:
  /// shape: non-null. rotation: orthonormal 3 x 3 (tool frame -> world). direction: non-zero
  /// (normalised here). speed >= 0, travel >= 0 (may be +inf). Throws std::invalid_argument.
  Tool(std::shared_ptr<const SdfShape> shape, const Eigen::Matrix3d& rotation,
       const Eigen::Vector3d& start, const Eigen::Vector3d& direction, double speed,
       double travel);

  /// s(t) = clamp(speed t, 0, travel) [length].
  double travelled(double t) const;
  /// p(t) = p0 + d s(t), world coordinates.
  Eigen::Vector3d position(double t) const;
  /// v(t) = speed d while 0 <= speed t < travel, else 0.
  Eigen::Vector3d velocity(double t) const;
  /// World SDF at x_world with the tool at p(t) (see the file comment for the transforms).
  SdfEval eval(const Eigen::Vector3d& x_world, double t) const;
  /// World SDF at x_world with the tool's reference point at `position` (for implicit solvers
  /// that evaluate the tool at an end-of-step position of their own).
  SdfEval eval_at(const Eigen::Vector3d& x_world, const Eigen::Vector3d& position) const;

  const SdfShape& shape() const { return *m_shape; }
  const std::shared_ptr<const SdfShape>& shape_ptr() const { return m_shape; }
  const Eigen::Matrix3d& rotation() const { return m_rotation; }
  const Eigen::Vector3d& start() const { return m_start; }
  const Eigen::Vector3d& direction() const { return m_direction; }
  double speed() const { return m_speed; }
  double travel() const { return m_travel; }
  /// True when speed == 0 (a fixed obstacle such as the substrate).
  bool is_static() const { return m_speed == 0.0; }

 private:
  std::shared_ptr<const SdfShape> m_shape;
  Eigen::Matrix3d m_rotation;
  Eigen::Vector3d m_start;
  Eigen::Vector3d m_direction;
  double m_speed;
  double m_travel;
};

/// Builds the shape and the motion from plain parameters (see ToolSpec):
///   "cylinder": CylinderSdf(diameter, height), reference point = cylinder centre;
///   "blade":    BladeSdf(blade_width, blade_thickness, height, tilt_rad), reference point =
///               centre of the bottom face, leaning toward the horizontal part of direction;
///   "cone":     ConeSdf(half_angle_rad, height), reference point = apex (apex down).
/// Throws std::invalid_argument for an unknown shape name or bad sizes (including a blade
/// whose direction has no horizontal part).
Tool make_tool(const ToolSpec& spec);

/// The rigid substrate: the fixed half-space z <= z_s (HalfSpaceSdf(z_hat, z_s), speed 0).
/// phi = z - z_s.
Tool make_substrate(double z_s);

}  // namespace tearlab::contact
