#pragma once
// tearlab::fem — one rotation-free Kirchhoff–Love shell face: geometry (fem/shell_geometry.hpp)
// composed with the section law (fem/material.hpp). The bending discretisation (mid-edge average
// or quadratic patch, fem/shell_geometry.hpp Bending) is chosen per face reference.
//
// Reference data (plain, computed once per face and again when its stencil changes):
//   A0: reference area; abar, bbar: reference fundamental forms (covariant Voigt 11, 12, 22);
//   T: 3 x 3 map from covariant strain components (E_11, E_12, E_22) to the Cartesian Voigt strain
//      (E11, E22, 2 E12) in the face's reference orthonormal frame (t1, t2):
//        E_cart = G^-T E_cov G^-1, G = [t1 t2]^T [ebar1 ebar2] (2 x 2);
//      t1 = the global x axis projected on the reference face plane (ebar1 direction if x is
//      nearly normal to the face), t2 = nbar x t1.
// Energy of the face (per unit reference area, times A0):
//   eps_m = T 1/2 (a - abar),  kappa = T (b - bbar),  U = A0 W_section(eps_m, kappa)
// Chain rule to the 18 stencil DOFs (q = (a, b), 6 components with exact jets):
//   dU/dx = sum_k dU/dq_k dq_k/dx,
//   d2U/dx2 = (dq/dx)^T d2U/dq2 (dq/dx) + sum_k dU/dq_k d2q_k/dx2,
// the last sum, for the mid-edge face, contracted in closed form (fem/midedge_hessian.hpp).
// Units: lengths [h], U [E h^3].

#include <array>
#include <vector>

#include "fem/bending_patch.hpp"
#include "fem/bending_shared_gradient.hpp"
#include "fem/material.hpp"
#include "fem/shell_geometry.hpp"

namespace tearlab::fem {

struct FaceReference {
  double area = 0.0;
  Eigen::Vector3d abar = Eigen::Vector3d::Zero(), bbar = Eigen::Vector3d::Zero();
  Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t1 = Eigen::Vector3d::UnitX(), t2 = Eigen::Vector3d::UnitY(), normal = Eigen::Vector3d::UnitZ();
  /// A length of the face for failure regularisation: sqrt(4 A0 / sqrt(3)) (the edge of the
  /// equilateral triangle of the same area).
  double size = 0.0;
  Bending bending = Bending::MidEdgeAverage;
  /// QuadraticPatch: the patch's second-derivative weights (fem/bending_patch.hpp).
  PatchWeights W = PatchWeights::Zero();
};

/// Reference data from the reference stencil positions and edge rules. Throws
/// std::invalid_argument for a degenerate face.
FaceReference make_face_reference(const StencilPositions& X, const std::array<EdgeBC, 3>& bc,
                                  Bending bending = Bending::MidEdgeAverage);

enum class EvalLevel { Value, Gradient, Hessian };

struct ElementResult {
  double U = 0.0, elastic = 0.0, dissipation = 0.0;
  StencilVector grad = StencilVector::Zero();
  StencilMatrix hess = StencilMatrix::Zero();
  Voigt eps_m = Voigt::Zero(), kappa = Voigt::Zero();
  std::vector<PointState> updated;  ///< with need_states
};

/// Energy of one face at current stencil positions x (same DOF order as the reference).
ElementResult shell_element(const FaceReference& ref, const J2Material& m, const ThicknessQuadrature& q,
                            const StencilPositions& x, const std::array<EdgeBC, 3>& bc,
                            const std::vector<PointState>& states, EvalLevel level, bool need_states = false);

/// Reference data of a shared-gradient face (fem/bending_shared_gradient.hpp) from its 12 wide
/// stencil positions and weights. Throws std::invalid_argument for a degenerate face.
FaceReference make_wide_face_reference(const WidePositions& X, const std::array<EdgeBC, 3>& bc, const WideWeights& W);

/// ElementResult over the 36 DOFs of a shared-gradient face.
struct WideElementResult {
  double U = 0.0, elastic = 0.0, dissipation = 0.0;
  WideVector grad = WideVector::Zero();
  WideMatrix hess = WideMatrix::Zero();
  Voigt eps_m = Voigt::Zero(), kappa = Voigt::Zero();
  std::vector<PointState> updated;
};

/// Energy of a shared-gradient face at its wide stencil positions x (same slots as the reference).
WideElementResult wide_shell_element(const FaceReference& ref, const WideWeights& W, const J2Material& m,
                                     const ThicknessQuadrature& q, const WidePositions& x,
                                     const std::array<EdgeBC, 3>& bc, const std::vector<PointState>& states,
                                     EvalLevel level, bool need_states = false);

/// Cartesian membrane strain and curvature change (no derivatives).
std::pair<Voigt, Voigt> face_strains(const FaceReference& ref, const StencilPositions& x,
                                     const std::array<EdgeBC, 3>& bc);

}  // namespace tearlab::fem
