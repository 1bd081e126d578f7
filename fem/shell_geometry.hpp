#pragma once
// tearlab::fem — geometry of the rotation-free Kirchhoff–Love triangle: first and second
// fundamental forms of one face from its 6-node stencil.
//
// Discretisation (docs/fem.md gives the derivation and the reasons for the choice):
//   Stencil: the face's own nodes v0, v1, v2 (counter-clockwise about the face normal) and, for
//   each edge i (the edge opposite v_i, from v_{i+1} to v_{i+2}), the node q_i of the neighbour
//   face across it. DOF order of the 18-vector: (x_v0, x_v1, x_v2, x_q0, x_q1, x_q2), 3 each.
//   Covariant basis: e1 = x1 - x0, e2 = x2 - x0.
//   Metric (first fundamental form), Voigt (11, 12, 22):  a = (e1.e1, e1.e2, e2.e2).
//   Face normal: n_f = (e1 x e2)/|e1 x e2|.
//   Mid-edge normals n_i (one per edge), by the edge's rule:
//     Interior: n_i = (n_f + n_g)/|n_f + n_g|, n_g the normal of the neighbour face
//               (x_{i+2}, x_{i+1}, q_i) = ((x_{i+1} - x_{i+2}) x (q_i - x_{i+2}))/|..|;
//     Free:     n_i = n_f (a free edge carries no bending moment across it);
//     Clamped:  n_i = c, a prescribed unit vector (the clamp's normal; rotating c prescribes a
//               rotation of the edge);
//     Symmetry: n_i = (n_f - (n_f.p) p)/|..|, p the unit normal of the symmetry plane (the
//               mirrored neighbour's normal averaged with n_f).
//   The normal field over the face interpolates the mid-edge normals with the non-conforming
//   linear (Crouzeix–Raviart) functions phi_i = 1 - 2 lambda_i (1 at the midpoint of edge i,
//   0 at the other two), N = sum_i n_i phi_i, so that dN/dxi1 = 2(n0 - n1), dN/dxi2 = 2(n0 - n2).
//   Second fundamental form b_ab = sym(e_a . dN/dxi_b):
//     b11 = 2 (n0 - n1).e1,  b22 = 2 (n0 - n2).e2,  b12 = (n0 - n1).e2 + (n0 - n2).e1.
//   (The mid-edge family of Grinspun et al. 2006 / Weischedel 2012 and of libshell's
//   MidedgeAverage formulation, written here from that definition; with this sign a sphere of
//   radius R with outward normals has b = a/R.)
// Strain at distance z from the mid-surface (Kirchhoff–Love, Green–Lagrange, first order in z):
//   E_ab(z) = 1/2 (a_ab - abar_ab) + z (b_ab - bbar_ab).
//
// Units: lengths [h]; a [h^2]; b [h].

#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "fem/jet.hpp"

namespace tearlab::fem {

constexpr int kStencilDofs = 18;
using StencilVector = Eigen::Matrix<double, kStencilDofs, 1>;
using StencilMatrix = Eigen::Matrix<double, kStencilDofs, kStencilDofs>;

/// The bending discretisation: MidEdgeAverage (this file: mid-edge normals averaged across each
/// edge; exact on point-symmetric patches only) or QuadraticPatch (fem/bending_patch.hpp: the
/// second derivatives of the quadratic interpolant over the six stencil nodes; consistent on any
/// mesh). docs/fem.md compares the two.
/// SharedGradient (fem/bending_shared_gradient.hpp): the mid-side gradients of a least-squares
/// quadratic per edge, shared by its two faces, on a 12-node stencil.
enum class Bending : std::uint8_t { MidEdgeAverage = 0, QuadraticPatch = 1, SharedGradient = 2 };

enum class EdgeRule : std::uint8_t { Interior = 0, Free = 1, Clamped = 2, Symmetry = 3 };

/// The rule of one edge and its vector: Clamped: the prescribed unit normal c; Symmetry: the unit
/// normal p of the symmetry plane; otherwise unused.
struct EdgeBC {
  EdgeRule rule = EdgeRule::Free;
  Eigen::Vector3d vec = Eigen::Vector3d::Zero();
};

/// Positions of the 6 stencil nodes (v0, v1, v2, q0, q1, q2); q_i unused unless edge i is
/// Interior.
using StencilPositions = std::array<Eigen::Vector3d, 6>;

/// a and b (Voigt 11, 12, 22) with exact gradients (Order 1) and Hessians (Order 2) over the 18 DOFs.
template <int Order, int N = kStencilDofs>
struct FundamentalFormsJetOf {
  std::array<ScalarJet<N, Order>, 3> a, b;
};
using FundamentalFormsJet = FundamentalFormsJetOf<2>;
using FundamentalFormsGradient = FundamentalFormsJetOf<1>;

/// a and b only (no derivatives).
struct FundamentalForms {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
};

/// With their six Hessians: the reference that the element's closed-form contraction
/// (fem/midedge_hessian.hpp) is checked against; the element itself does not call it.
FundamentalFormsJet fundamental_forms_jet(const StencilPositions& x, const std::array<EdgeBC, 3>& bc);
/// The same values and gradients without the Hessians (the residual's evaluation).
FundamentalFormsGradient fundamental_forms_gradient(const StencilPositions& x, const std::array<EdgeBC, 3>& bc);
FundamentalForms fundamental_forms(const StencilPositions& x, const std::array<EdgeBC, 3>& bc);

/// Unit normal of the face (v0, v1, v2).
Eigen::Vector3d face_normal(const StencilPositions& x);

/// Rotation of a boundary edge about itself, the work conjugate of an edge moment
/// (fem/shell_model.hpp LoadKind::EdgeMoment). A free edge's mid-edge normal is the face normal
/// (above), so the edge turns with its face.
///   Nodes (a, b, c): the edge from a to b and the face's third node c, a cyclic shift of
///   (v0, v1, v2), so that n = (b - a) x (c - a)/|..| is the face normal; t = (b - a)/|b - a| the
///   current edge tangent. The face lies on the left of t seen from the side of n, the outward
///   in-plane direction is t x n.
///   theta(x) = theta_c + atan2((n x n_c) . t, n . n_c): the angle from a committed unit vector n_c
///   (the face normal at the last converged step, ShellModel::commit_moment_edges) to n about the
///   axis -t (exactly the angle of the turn about -t when n_c is normal to t), i.e. positive when the
///   edge curls towards the side of n (t x n turns towards n); theta_c is the angle committed so
///   far, so that rotations beyond 180 degrees accumulate over steps (one step must turn the face
///   by less than 180 degrees about the edge).
///   DOF order of the 9-vector: (x_a, x_b, x_c), 3 each. Units: rad.
ScalarJet<9> edge_rotation_jet(const std::array<Eigen::Vector3d, 3>& x, const Eigen::Vector3d& n_c, double theta_c);
double edge_rotation(const std::array<Eigen::Vector3d, 3>& x, const Eigen::Vector3d& n_c, double theta_c);

/// True when the face or an interior neighbour is degenerate (|e1 x e2| below
/// `rel_tol` * (|e1|^2 + |e2|^2)) or two adjacent normals are opposite (|n_f + n_g| < rel_tol):
/// the geometry maps are then undefined.
bool stencil_degenerate(const StencilPositions& x, const std::array<EdgeBC, 3>& bc, double rel_tol = 1e-10);

}  // namespace tearlab::fem
