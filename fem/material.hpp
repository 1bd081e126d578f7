#pragma once
// tearlab::fem — the shell's material law: plane-stress isotropic elasticity and
// elastic–perfectly-plastic J2 (von Mises), integrated through the thickness at layer points.
// Independent of the bending discretisation (fem/shell_geometry.hpp): it sees only the Cartesian
// membrane strain eps_m and curvature change kappa of one face, in the face's reference
// orthonormal frame.
//
// Voigt order and conventions: eps = (E11, E22, 2 E12) (engineering shear), sigma = (S11, S22, S12),
// so that sigma^T eps is the work. Strain measure: Green–Lagrange (E = 1/2 (F^T F - I)), stress
// the second Piola–Kirchhoff stress; at the layer at height z: eps(z) = eps_m + z kappa.
//
// Elasticity (St Venant–Kirchhoff, plane stress):
//   C = E/(1 - nu^2) [[1, nu, 0], [nu, 1, 0], [0, 0, (1 - nu)/2]],  psi = 1/2 eps_e^T C eps_e.
// J2 plasticity, plane stress (Simo & Taylor, IJNME 22, 649 (1986); Simo & Hughes, Computational
// Inelasticity (1998), section 3.4): additive split eps = eps_e + eps_p,
//   f(sigma) = 1/2 sigma^T P sigma - sigma_y^2 / 3 <= 0,  P = 1/3 [[2, -1, 0], [-1, 2, 0], [0, 0, 6]],
//   flow d(eps_p) = dgamma P sigma (associative), backward Euler from the last CONVERGED state:
//   sigma(dgamma) = Xi(dgamma) C^-1 sigma_trial, Xi = (C^-1 + dgamma P)^-1, diagonal in the common
//   eigenbasis of C and P: ((1,1,0)/sqrt2, (-1,1,0)/sqrt2, (0,0,1)) with
//     sigma_hat_1 = s1_tr / (1 + E dgamma / (3 (1 - nu))),  sigma_hat_2,3 = s2,3_tr / (1 + 2 G dgamma),
//   dgamma from f(dgamma) = 0 (scalar Newton; f is convex and decreasing in dgamma >= 0).
//   Consistent tangent (perfect plasticity): C_alg = Xi - (Xi P sigma)(Xi P sigma)^T / (sigma^T P Xi P sigma).
// Incremental potential (what the implicit solver minimises; its gradient is sigma):
//   W(eps) = min_{eps_p} psi(eps - eps_p) + D(eps_p - eps_p_n) = psi(eps - eps_p_new) + sigma^T (eps_p_new - eps_p_n),
// D the support function of the elastic domain (the plastic dissipation of the increment).
// The equivalent plastic strain grows by dissipation / sigma_y (the work-conjugate measure; for
// uniaxial stress it is the axial plastic strain).
//
// Through the thickness: points z_k in [-h/2, h/2] with weights w_k (sum w_k = h):
//   Simpson (default, odd count n >= 3): composite Simpson; exact for the elastic bending
//     stiffness (z^2) and for the fully plastic moment sigma_y h^2/4 (|z|, kink at a node);
//   Gauss: Gauss–Legendre; exact elastic bending, M_p too low by 5.5 % at n = 5;
//   Midpoint: n equal layers, midpoints; M_p exact for even n, elastic bending low by 1/(2 n^2).
//
// Units: stresses [E], strains [1], z and h [h]; W per unit reference area [E h].

#include <limits>
#include <vector>

#include <Eigen/Core>

namespace tearlab::fem {

using Voigt = Eigen::Vector3d;
using Voigt33 = Eigen::Matrix3d;

struct J2Material {
  double E = 1.0, nu = 0.3;
  double sigma_y = std::numeric_limits<double>::infinity();  ///< +inf: elastic
  Voigt33 elastic_matrix() const;
};

/// Committed state of one material point.
struct PointState {
  Voigt eps_p = Voigt::Zero();
  double eq_plastic = 0.0;  ///< equivalent plastic strain
};

struct PointResponse {
  double W = 0.0;           ///< incremental potential (elastic energy + dissipation of the increment)
  Voigt sigma = Voigt::Zero();
  Voigt33 tangent = Voigt33::Zero();  ///< d sigma / d eps (consistent)
  PointState updated;       ///< the state if this increment is committed
  double elastic = 0.0;     ///< psi(eps - eps_p_new)
  double dissipation = 0.0; ///< sigma^T (eps_p_new - eps_p_n) >= 0
  bool plastic = false;
};

/// Return mapping from the committed state `n` at total strain `eps`.
PointResponse j2_point(const J2Material& m, const Voigt& eps, const PointState& n);

enum class ThicknessRule { Simpson, Gauss, Midpoint };

struct ThicknessQuadrature {
  std::vector<double> z, w;  ///< heights and weights, sum w = h
};
/// Throws std::invalid_argument for n < 1, or an even n with Simpson.
ThicknessQuadrature thickness_quadrature(ThicknessRule rule, int n, double h);

/// Section response of one face: energy per reference area and its derivatives with respect to
/// (eps_m, kappa) (6 = 3 + 3), and the committed-if-accepted layer states.
struct SectionResponse {
  double W = 0.0, elastic = 0.0, dissipation = 0.0;
  Eigen::Matrix<double, 6, 1> grad = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 6> tangent = Eigen::Matrix<double, 6, 6>::Zero();
  std::vector<PointState> updated;
};

/// states: one per quadrature point (size q.z.size()). need_tangent false skips the 6 x 6.
SectionResponse section_response(const J2Material& m, const ThicknessQuadrature& q, const Voigt& eps_m,
                                 const Voigt& kappa, const std::vector<PointState>& states, bool need_tangent,
                                 bool need_states);

/// Principal values of a Voigt strain (E11, E22, 2E12): (max, min).
std::pair<double, double> principal_strains(const Voigt& eps);

}  // namespace tearlab::fem
