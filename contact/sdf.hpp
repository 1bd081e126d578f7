#pragma once
// tearlab::contact — signed-distance shapes of the rigid tools and the substrate.
//
// Every shape is a solid body described by its signed distance function (SDF) phi(x):
//   phi > 0 outside the body, phi = 0 on its surface, phi < 0 inside,
//   |grad phi| = 1 wherever phi is differentiable, grad phi = outward unit normal of the nearest
//   surface point (it points from the tool toward the query point),
//   hess phi = d(grad phi)/dx, symmetric 3 x 3.
// All shapes here are convex, so the SDF is exact (not a bound) both outside and inside: outside,
// phi = distance to the nearest surface point; inside, phi = -(distance to the surface)
// = max over the supporting planes of (signed plane distance).
//
// The SDF of a box, a capped cylinder or a cone is only piecewise smooth. Each SdfEval carries
// a `feature` id that names the smooth piece the point lies in (documented per shape). Inside
// one piece phi, grad and hess are exact closed forms; across piece boundaries outside the body
// phi is C^1 (grad continuous, hess jumps); inside the body the pieces meet at kinks (the
// medial axis), where grad jumps. Finite-difference tests must keep every stencil point in one
// feature (tests/contact/test_sdf.cpp does exactly that).
//
// Frames. A shape is written in its own *tool frame* (coordinates x = (x, y, z) relative to the
// tool's reference point, see each shape). A Tool (contact/tool.hpp) places the tool frame in
// the world with a rotation and a time-dependent translation. The tool frame of every in-plane
// tool has its motion direction along +x and the sheet normal along +z.
//
// Units: lengths in any consistent unit (tearlab: the sheet thickness h); phi is a length,
// grad is dimensionless, hess has units 1/length.
//
// Geometry formulas (axisymmetric lift, used by the cylinder and the cone): for
// f(x) = F(rho, z) with rho = sqrt(x^2 + y^2), rho_hat = (x, y, 0)/rho, az_hat = (-y, x, 0)/rho,
//   grad f = F_rho rho_hat + F_z z_hat,
//   hess f = F_rho,rho rho_hat rho_hat^T + F_rho,z (rho_hat z_hat^T + z_hat rho_hat^T)
//          + F_z,z z_hat z_hat^T + (F_rho / rho) az_hat az_hat^T.
// The last term is the curvature of the circles rho = const. On the axis (rho = 0) the SDF of
// these shapes is not differentiable wherever F_rho != 0; there the code returns
// rho_hat = x_hat and omits the 1/rho term (documented again per shape).
//
// References: Quilez, "distance functions" (iquilezles.org/articles/distfunctions) for the box
// and capped shapes; the Hessians are derived here by the chain rule and checked by finite
// differences in tests/contact/test_sdf.cpp.

#include <limits>
#include <memory>
#include <string>

#include <Eigen/Core>

namespace tearlab::contact {

/// Value, gradient and Hessian of a signed distance at one point.
///   phi:     signed distance [length], > 0 outside.
///   grad:    d phi / dx, unit outward normal where smooth (3-vector, dimensionless).
///   hess:    d^2 phi / dx^2 (3 x 3, symmetric) [1/length].
///   feature: id of the smooth piece (shape-specific, >= 0), for diagnostics and tests.
struct SdfEval {
  double phi = std::numeric_limits<double>::infinity();
  Eigen::Vector3d grad = Eigen::Vector3d::UnitZ();
  Eigen::Matrix3d hess = Eigen::Matrix3d::Zero();
  int feature = 0;
};

/// Abstract rigid shape, evaluated in its own tool frame (see the file comment).
/// Implementations are immutable after construction and safe to evaluate from many threads.
class SdfShape {
 public:
  virtual ~SdfShape() = default;
  /// SDF at the point x (tool-frame coordinates, 3-vector).
  virtual SdfEval eval(const Eigen::Vector3d& x) const = 0;
  /// Short name: "cylinder", "blade", "cone", "half_space".
  virtual std::string name() const = 0;
};

/// Solid circular cylinder of diameter D, axis along z through the tool-frame origin.
///   infinite (height = +inf, the default): phi = rho - D/2, feature 0 (lateral surface);
///   finite height H: the body is rho <= D/2, -H/2 <= z <= H/2, i.e. the reference point is
///     the centre of the cylinder. Features: 0 lateral surface (phi = rho - R, outside and
///     inside), 1 top cap (phi = z - H/2), 3 bottom cap (phi = -z - H/2), 4 bottom rim circle,
///     5 top rim circle (rims: phi = sqrt((rho - R)^2 + (|z| - H/2)^2), outside only).
///   Lateral feature: grad = rho_hat, hess = az_hat az_hat^T / rho. Rim: grad = (w_rho rho_hat +
///   w_z z_hat)/phi with w = (rho - R, z -+ H/2); hess from the axisymmetric lift with
///   F_rho,rho = w_z^2/phi^3, F_rho,z = -w_rho w_z/phi^3, F_z,z = w_rho^2/phi^3.
///   On the axis (rho = 0, deep inside) the lateral feature is not differentiable (see file).
class CylinderSdf final : public SdfShape {
 public:
  /// diameter > 0; height > 0 or +inf. Throws std::invalid_argument otherwise.
  explicit CylinderSdf(double diameter,
                       double height = std::numeric_limits<double>::infinity());
  SdfEval eval(const Eigen::Vector3d& x) const override;
  std::string name() const override { return "cylinder"; }
  double radius() const { return m_radius; }
  double height() const { return m_height; }

 private:
  double m_radius;
  double m_height;
};

/// Solid rectangular box given by its extents lo <= x <= hi along the tool-frame axes
/// (entries of hi may be +inf and of lo -inf for a semi-infinite box). Building block of the
/// blade; exact SDF (Quilez):
///   q_i = max(lo_i - x_i, x_i - hi_i)  (> 0 outside along axis i), s_i = the side (-1 / +1);
///   outside (some q_i > 0), with the set A of axes where q_i > 0:
///     phi = sqrt(sum_{i in A} q_i^2),  grad = sum_{i in A} s_i q_i e_i / phi,
///     hess = (P_A - grad grad^T) / phi,  P_A = sum_{i in A} e_i e_i^T
///     (|A| = 1: a face, hess = 0; |A| = 2: an edge; |A| = 3: a corner);
///   inside (all q_i <= 0): phi = max_i q_i = q_k, grad = s_k e_k, hess = 0.
/// Features: id = sum_i c_i 3^i with c_i = 0 (lo_i <= x_i <= hi_i), 1 (x_i < lo_i, the
/// lower side), 2 (x_i > hi_i, the upper side); ids 1..26. Faces are 1, 2 (axis 0 lower, upper),
/// 3, 6 (axis 1), 9, 18 (axis 2); other ids are edges and corners. Inside, the point gets the
/// id of the face it is nearest to (the argmax face), so a face id is shared by the inside and
/// the outside of that face (phi = q_k is smooth across phi = 0).
class BoxSdf final : public SdfShape {
 public:
  /// lo < hi componentwise. Throws std::invalid_argument otherwise.
  BoxSdf(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);
  SdfEval eval(const Eigen::Vector3d& x) const override;
  std::string name() const override { return "box"; }
  const Eigen::Vector3d& lo() const { return m_lo; }
  const Eigen::Vector3d& hi() const { return m_hi; }

 private:
  Eigen::Vector3d m_lo, m_hi;
};

/// Rectangular blade: a box of width b (across the path, tool-frame y), thickness t (along the
/// motion, before tilting) and height H (along the blade's long axis), tilted by the angle alpha
/// about the y axis so that it LEANS INTO THE DIRECTION OF MOTION (+x of the tool frame).
///
/// Precisely: the blade's own orthonormal frame (right-handed) is
///   e_n = ( cos alpha, 0, -sin alpha)  normal of the front face (the face that pushes),
///   e_b = ( 0,         1,  0        )  width direction,
///   e_h = ( sin alpha, 0,  cos alpha)  long axis, from the bottom edge toward the top,
/// and the body is { x = u e_n + v e_b + w e_h : |u| <= t/2, |v| <= b/2, 0 <= w <= H }.
/// The reference point (tool-frame origin) is the centre of the bottom face. The top of the
/// blade is therefore ahead of its bottom edge by H sin alpha in the direction of motion, and
/// the front face normal points forward AND DOWN (its z component is -sin alpha): material in
/// front of the blade is pushed forward and down toward the substrate, so a tongue of sheet
/// is confined between blade and substrate (the PRL's concertina set-up, alpha = 45 deg).
/// Note that this is the opposite of a snow plough, whose bottom edge leads and lifts the snow.
/// alpha = 0 is a vertical plate.
///
/// SDF: the BoxSdf of u in [-t/2, t/2], v in [-b/2, b/2], w in [0, H] evaluated at
/// (u, v, w) = Q^T x with Q = [e_n e_b e_h]; grad = Q grad_box, hess = Q hess_box Q^T.
/// Features: those of BoxSdf in the (u, v, w) axes: 2 front face, 1 back face, 3 and 6 the
/// side faces (v = -b/2, +b/2), 9 bottom face, 18 top face; e.g. 2 + 9 = 11 is the front-bottom
/// (leading lower) edge.
class BladeSdf final : public SdfShape {
 public:
  /// width, thickness > 0; height > 0 or +inf; |tilt| < pi/2 [rad]. Throws otherwise.
  BladeSdf(double width, double thickness, double height, double tilt_rad);
  SdfEval eval(const Eigen::Vector3d& x) const override;
  std::string name() const override { return "blade"; }
  /// Q = [e_n e_b e_h] (columns), the blade frame in the tool frame.
  const Eigen::Matrix3d& frame() const { return m_frame; }
  const BoxSdf& box() const { return m_box; }

 private:
  Eigen::Matrix3d m_frame;
  BoxSdf m_box;
};

/// Solid circular cone of half-angle beta, axis along z, apex at the tool-frame origin and
/// pointing DOWN (toward -z, at the sheet): the body is { z >= 0, rho <= z tan beta }, capped
/// at z = height when the height is finite. Driven along -z through the sheet.
/// With u = (sin beta, cos beta) (generatrix direction) and m = (cos beta, -sin beta) (outward
/// normal of the lateral surface) in the (rho, z) half-plane, and w = (rho, z):
///   infinite cone:
///     feature 0 lateral (w.u >= 0, inside or outside): phi = rho cos beta - z sin beta,
///       grad = cos beta rho_hat - sin beta z_hat, hess = cos beta az_hat az_hat^T / rho;
///     feature 3 apex (w.u < 0, outside): phi = |x|, grad = x/|x|, hess = (I - grad grad^T)/|x|.
///   finite cone (height Hc, top radius Rt = Hc tan beta): the exact SDF of the revolved
///     triangle (0,0), (Rt,Hc), (-Rt,Hc): features 0 lateral surface, 1 top cap (phi = z - Hc),
///     3 apex (as above), 4 top rim circle (phi = distance to the circle rho = Rt, z = Hc).
/// On the axis inside the cone (rho = 0) the lateral feature is not differentiable.
class ConeSdf final : public SdfShape {
 public:
  /// 0 < half_angle < pi/2 [rad]; height > 0 or +inf. Throws std::invalid_argument otherwise.
  explicit ConeSdf(double half_angle_rad,
                   double height = std::numeric_limits<double>::infinity());
  SdfEval eval(const Eigen::Vector3d& x) const override;
  std::string name() const override { return "cone"; }
  double half_angle() const { return m_beta; }
  double height() const { return m_height; }
  /// Radius of the cone's cross-section at height z above the apex: z tan beta (0 below).
  double radius_at(double z) const;

 private:
  double m_beta;
  double m_height;
  double m_cos, m_sin;
};

/// A convex shape rounded by a ball: the Minkowski sum of `inner` (evaluated with its reference
/// point at `offset` in this shape's frame) and a ball of radius r >= 0,
///   phi(x) = phi_inner(x - offset) - r,  grad = grad_inner,  hess = hess_inner,
///   feature = the inner shape's.
/// Exact for a convex inner shape, outside and inside: outside, the distance to the rounded body
/// is the distance to the inner body less r; inside, the distance to its surface is that to the
/// inner surface plus r (every point of the rounded surface lies at r along the inner shape's
/// normal). The Hessian is the inner one: the offset surfaces share their normals.
/// The cone with a rounded tip (tool.tip_radius, contact/tool.cpp) is
/// RoundedSdf(ConeSdf(beta), r, (0, 0, r / sin beta)): its lateral surface is the sharp cone's
/// (shifted up by r / sin beta and out by r along the normal, which is the same surface), its tip a
/// spherical cap of radius r centred on the axis at r / sin beta above the sharp apex, tangent to
/// the lateral surface at the height r (1/sin beta - sin beta); its lowest point is
/// r (1/sin beta - 1) above the sharp apex.
class RoundedSdf final : public SdfShape {
 public:
  /// inner: non-null and convex; radius >= 0 and finite. Throws std::invalid_argument otherwise.
  RoundedSdf(std::shared_ptr<const SdfShape> inner, double radius,
             const Eigen::Vector3d& offset = Eigen::Vector3d::Zero());
  SdfEval eval(const Eigen::Vector3d& x) const override;
  std::string name() const override { return m_inner->name(); }
  double radius() const { return m_radius; }
  const Eigen::Vector3d& offset() const { return m_offset; }
  const SdfShape& inner() const { return *m_inner; }

 private:
  std::shared_ptr<const SdfShape> m_inner;
  double m_radius;
  Eigen::Vector3d m_offset;
};

/// Solid half-space { n . x <= offset } with unit outward normal n:
///   phi = n . x - offset, grad = n, hess = 0, feature 0.
/// The substrate below the sheet is HalfSpaceSdf(z_hat, z_s): the solid z <= z_s,
/// phi = z - z_s.
class HalfSpaceSdf final : public SdfShape {
 public:
  /// normal != 0 (it is normalised; offset is then the distance of the plane from the origin
  /// along the normalised normal). Throws std::invalid_argument for a zero normal.
  HalfSpaceSdf(const Eigen::Vector3d& normal, double offset);
  SdfEval eval(const Eigen::Vector3d& x) const override;
  std::string name() const override { return "half_space"; }
  const Eigen::Vector3d& normal() const { return m_normal; }
  double offset() const { return m_offset; }

 private:
  Eigen::Vector3d m_normal;
  double m_offset;
};

}  // namespace tearlab::contact
