#pragma once
// tearlab::fem — quadratic-patch curvature of the rotation-free triangle (the EBST family of
// Oñate & Flores, CMAME 194 (2005) 2406, and Flores & Oñate, CMAME 194 (2005) 907), written here
// from its definition.
//
// Patch: the face's nodes v0, v1, v2 and the three nodes across its edges, q0, q1, q2 (the
// stencil of fem/shell_geometry.hpp, same DOF order). Where edge i has no neighbour, a ghost node
// takes q_i's place, a function of the stencil's own nodes (a, b the ends of edge i, v = v_i):
//   Free:     q = a + b - v, the point reflection of v through the edge's midpoint (the face
//             continued flat: the edge adds no curvature of its own; the zero-moment condition of
//             a free edge then holds weakly, as for an interior edge);
//   Symmetry: q = v - 2 ((v - a).p) p, the mirror image of v in the symmetry plane (normal p),
//             exact for a symmetric deformation;
//   Clamped:  q = v - 2 ((v - a).m) m, m = (c x (b - a))/|..|: the mirror image of v in the plane
//             through the edge that contains the clamp's normal c, so that the patch is the even
//             continuation of the face and its tangent plane at the edge is normal to c.
// Parametrisation: the face's own coordinates xi = (xi1, xi2), x = x0 + xi1 e1 + xi2 e2 on the face
// (e1 = x1 - x0, e2 = x2 - x0); barycentric L = (1 - xi1 - xi2, xi1, xi2). The reference position of
// each q_j (real or ghost) is projected on the reference face's plane, giving its xi_j.
// Quadratic interpolation over the six nodes, in the basis of the three vertex functions L_i and
// the three edge bubbles B_k = 4 L_{k+1} L_{k+2} (zero at the vertices, 1 at the midpoint of edge k):
//   x(xi) = sum_i L_i(xi) x_i + sum_k B_k(xi) d_k,
//   with d = M^-1 r, M_jk = B_k(xi_j), r_j = x_qj - sum_i L_i(xi_j) x_i (3 x 3, from the reference).
// Its second derivatives are constant over the face:
//   x_,11 = -8 d2,  x_,12 = 4 (d0 - d1 - d2),  x_,22 = -8 d1,
// linear in the six nodal positions: (x_,11, x_,12, x_,22) = W (x_v0, .., x_q2), W a 3 x 6 table of
// weights per face computed once from the reference.
// Second fundamental form with the face normal t = (e1 x e2)/|e1 x e2|:
//   b_ab = -t . x_,ab  (same sign as the mid-edge family: a sphere with outward normals has b = a/R).
// This equals the EBST's mid-side form b_ab = 2 sum_i (dL_i/dxi_b) (phi_a^(i) . t), phi^(i) the
// patch's gradient at the midpoint of edge i (integration by parts over the face with t constant),
// so it is symmetric without averaging. It is exact for every quadratic surface on every patch
// whose six points do not lie on one conic (M regular): consistent on any mesh, where the mid-edge
// average is exact on point-symmetric (regular) patches only.
// Consistency is not enough. The mid-side gradient phi^(i) of a face's patch differs from the one
// its neighbour's patch gives at the same midpoint, so the area-weighted sum of the curvatures of
// a compactly supported deflection does not vanish (Irons' patch test fails: measured
// max_k |sum_f A_f dkappa_f/dw_k| = 5.7 on an alternating grid of unit cells, 0 for the mid-edge
// average, whose hinge is shared), and the element converges to wrong limits on alternating and
// criss-cross grids (docs/fem.md: 1.65 and 1.73 of Navier's simply supported plate). Both
// properties at once need a shared, quadratic-exact mid-side gradient, i.e. a stencil beyond the
// face's three neighbours or an edge unknown (Morley); docs/fem.md gives the measurements.
// Units: lengths [h]; b [h].

#include <array>

#include <Eigen/Core>

#include "fem/jet.hpp"
#include "fem/shell_geometry.hpp"

namespace tearlab::fem {

/// Weights of the second derivatives of the patch interpolant: rows (x_,11, x_,12, x_,22),
/// columns the six patch nodes (stencil slots, ghosts in the q slots of non-interior edges).
using PatchWeights = Eigen::Matrix<double, 3, 6>;

/// The six patch points: the stencil's nodes with ghosts in the q slots of non-interior edges.
StencilPositions patch_points(const StencilPositions& x, const std::array<EdgeBC, 3>& bc);

/// Weights from the reference stencil. Throws std::invalid_argument when the face is degenerate or
/// the six points are too close to one conic (|det M| below 1e-6 |M|^3, M of the header).
PatchWeights make_patch_weights(const StencilPositions& X, const std::array<EdgeBC, 3>& bc);

/// |det M| / |M|_F^3 of the patch (the conditioning measure of make_patch_weights).
double patch_conditioning(const StencilPositions& X, const std::array<EdgeBC, 3>& bc);

/// a (metric) and b (quadratic-patch second fundamental form), Voigt (11, 12, 22).
FundamentalForms patch_forms(const StencilPositions& x, const std::array<EdgeBC, 3>& bc, const PatchWeights& W);
/// The same with exact gradients (Order 1) or gradients and Hessians (Order 2) over the 18 DOFs.
template <int Order>
FundamentalFormsJetOf<Order> patch_forms_jet(const StencilPositions& x, const std::array<EdgeBC, 3>& bc,
                                             const PatchWeights& W);

}  // namespace tearlab::fem
