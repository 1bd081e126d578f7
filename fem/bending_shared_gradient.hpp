#pragma once
// tearlab::fem — shared mid-side gradient curvature of the rotation-free triangle: consistent on
// any mesh and passing Irons' patch test (docs/fem.md, "Two bending discretisations").
//
// Curvature of a face by integration by parts over it, the face normal t held constant (the EBST
// mid-side form, Oñate & Flores, CMAME 194 (2005) 2406):
//   b_ab = -(1/A) int x_,ab . t dA = 2 sum_i (dL_i/dxi_b) s_a^(i),   s_a^(i) = phi_a^(i) . t,
// with xi the face's own coordinates (x = x0 + xi1 e1 + xi2 e2), L its barycentric functions
// (dL/dxi1 = (-1, 1, 0), dL/dxi2 = (-1, 0, 1)) and phi_a^(i) = dx/dxi_a at the midpoint of edge i
// (opposite v_i); b_12 is the mean of its two orderings.
// The mid-side gradient of an interior edge is the gradient at its midpoint M of the least-squares
// quadratic over the edge's point set S_e: its two end nodes, the two opposite vertices and the
// vertices across the other edges of both faces (8 nodes; fewer next to a boundary), in the edge's
// reference frame (tau along the edge from its lower to its higher node index, nu the mean of the
// two faces' reference normals, mu = nu x tau), coordinates scaled by the edge length. With fewer
// than six points, or a fit whose normal matrix is nearly singular, the linear least-squares fit
// is used. Either way the gradient depends on the edge alone, so the two faces of an edge use the
// same one (the discrete divergence theorem, hence the patch test), and the quadratic fit is exact
// for quadratic surfaces (hence consistency). Then phi_a^(i) = G_e E_a, E_a the face's reference
// edge vectors in the edge's frame: s_a^(i) = t . sum_j c_ja x_j with constants c_ja.
// Boundary edges:
//   Free:      s^(i) = 0 (the face's own gradient: no moment across the edge);
//   Clamped:   the tangent plane at the edge is normal to the clamp's normal c: phi_a = the face's
//              own e_a projected on it, s_a = -(e_a . c)(c . t);
//   Symmetry:  the tangent plane contains the plane's normal p and the edge: its normal
//              n = (tau x p)/|..| (tau = x_b - x_a now), s_a = -(e_a . n)(n . t).
// A face reads up to 12 nodes: slots 0-2 its vertices, then the other nodes of its edges' point
// sets. Interior edges enter through a 3 x 12 table W of weights, b_r += t . sum_j W(r, j) x_j
// (r = 11, 12, 22), computed from the reference; boundary edges through the closed forms above.
// Units: lengths [h]; b [h].

#include <array>
#include <vector>

#include <Eigen/Core>

#include "fem/jet.hpp"
#include "fem/shell_geometry.hpp"

namespace tearlab::fem {

constexpr int kWideNodes = 12;
constexpr int kWideDofs = 3 * kWideNodes;
using WidePositions = std::array<Eigen::Vector3d, kWideNodes>;
using WideWeights = Eigen::Matrix<double, 3, kWideNodes>;
using WideVector = Eigen::Matrix<double, kWideDofs, 1>;
using WideMatrix = Eigen::Matrix<double, kWideDofs, kWideDofs>;

/// Coefficient K[r][i][a] of s_a^(i) in b_r (r = 11, 12, 22) of the header's formula.
double shared_gradient_coefficient(int r, int i, int a);

/// Gradient at M of the least-squares fit over the points P (reference positions), in the frame
/// (tau, mu) of the header, coordinates scaled by `len`: dx/dtau(M) = sum_j wt[j] x_j,
/// dx/dmu(M) = sum_j wm[j] x_j. Quadratic when P has six points or more and the fit is well
/// conditioned, else linear (three points at least, not collinear). Returns false when only the
/// linear fit was possible; throws std::invalid_argument when not even that is.
bool edge_gradient_weights(const std::vector<Eigen::Vector3d>& P, const Eigen::Vector3d& M,
                           const Eigen::Vector3d& tau, const Eigen::Vector3d& mu, double len,
                           std::vector<double>& wt, std::vector<double>& wm);

/// a (metric) and b (shared-gradient second fundamental form), Voigt (11, 12, 22), at the 12 wide
/// stencil positions x (slots 0-2 the face's vertices; unused slots carry zero weight).
FundamentalForms shared_gradient_forms(const WidePositions& x, const std::array<EdgeBC, 3>& bc, const WideWeights& W);
/// The same with exact gradients (Order 1) or gradients and Hessians (Order 2) over the 36 DOFs.
template <int Order>
FundamentalFormsJetOf<Order, kWideDofs> shared_gradient_forms_jet(const WidePositions& x,
                                                                 const std::array<EdgeBC, 3>& bc,
                                                                 const WideWeights& W);

/// The forms' second derivatives in the sparsity they have (the Hessian path of the element):
/// a and t read the face's 9 DOFs only, and b_r = t . y_r + (closed forms) with y_r linear in all
/// 36, so
///   d2 a_k = Ha[k] on face x face,
///   d2 b_r = Hb[r] on face x face  +  W(r, j) J_t on (slot j) x face and its transpose,
/// J_t = dt/dx_face (3 x 9). Gradients over the 36 DOFs as in shared_gradient_forms_jet<1>.
struct SharedGradientFormsHessian {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  std::array<Eigen::Matrix<double, 9, 1>, 3> ga;  ///< da_k/dx over the face's DOFs
  std::array<WideVector, 3> gb;                   ///< db_r/dx over the 36 DOFs
  std::array<Eigen::Matrix<double, 9, 9>, 3> Ha, Hb;
  Eigen::Matrix<double, 3, 9> Jt;  ///< dt/dx_face
};
SharedGradientFormsHessian shared_gradient_forms_hessian(const WidePositions& x, const std::array<EdgeBC, 3>& bc,
                                                         const WideWeights& W);

}  // namespace tearlab::fem
