#pragma once
// The lattice model: sites (mass points with rotations) joined by beam bonds (beam_bond.hpp),
// calibrated to a thin sheet of Young's modulus E, Poisson ratio nu and thickness h.
//
// State (structure of arrays; column k of each 3 x N / 4 x N matrix is site k):
//   X  positions [h], V velocities [c], Q unit quaternions (w, x, y, z) body -> world,
//   W  angular velocities in the world frame [c/h], R rotation matrices of Q (cache, 9 x N
//   column-major 3 x 3 per site).
// Mass m_i = rho h^3 for every site (the mean area per site is h^2; a uniform mass keeps the
// stable time step set by the stiffest bonds, not by the smallest boundary cells); rotational
// inertia isotropic I_i = m_i h^2 / 6 (a cube of side h: isotropic, so dW/dt = tau / I has no
// gyroscopic term and the rotation update is exact for torque-free motion; it only sets the time
// scale of the rotational modes, which are slaved to the translations in quasi-static tearing).
//
// Calibration (docs/lattice.md). For a regular triangular lattice of spacing a with axial and
// sway stiffnesses k_n, k_s = r k_n and bending/torsion stiffnesses k_b, k_t = r k_b:
//   nu = (1 - r) / (3 + r),  E h = 2 sqrt3 k_n (1 + r) / (3 + r),  D = sqrt3 k_b (3 + r) / 4
// (k_b = EI/a, D of the plate). The lattice takes r from the scenario's nu,
// r = (1 - 3 nu) / (1 + nu) (nu = 0.3 -> r = 1/13), which needs -1 < nu <= 1/3. For the random
// lattice each bond is weighted by w = l / L0, l its Voronoi facet (dual) length, which is
// 1/sqrt3 on the regular lattice and makes a uniform strain cost the same energy per area on
// average:
//   k_n = C_n alpha E h w,  alpha = (3 + r) / (2 (1 + r));
//   k_b = C_b beta E h^3 w, beta = 1 / (3 (1 - nu^2) (3 + r));
//   M_p = C_p sigma_y h^2 l / (4 (1 + 2/pi))   (bending and torsion cap: an isotropic network of
//         hinges that all carry M_p gives the plate's fully plastic moment sigma_y h^2 / 4 per
//         unit width; the 1 + 2/pi is the orientation average of cos^2 + |sin cos|).
// C_n, C_b, C_p: corrections for the non-affine relaxation of the random lattice, measured by
// the calibration tests (tests/lattice/test_calibration.cpp) and fixed here.

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "lattice/beam_bond.hpp"

namespace tearlab::meshing {
struct Lattice;
}

namespace tearlab::lattice {

/// Calibration constants (measured; see the file comment).
struct Calibration {
  double C_n = 1.0, C_b = 1.0, C_p = 1.0;
};
Calibration default_calibration();

/// Material and geometry that set the bond constants.
struct SheetMaterial {
  double E = 1, nu = 0.3, rho = 1, h = 1;
  double yield_strain = 0;     // sigma_y / E (+inf: elastic)
  double fracture_strain = 0;  // gamma_s
};

struct Model {
  int n = 0;
  Eigen::Matrix3Xd X, V, W, X_ref;
  Eigen::Matrix4Xd Q;
  Eigen::Matrix<double, 9, Eigen::Dynamic> R;
  Eigen::VectorXd mass, inertia;
  Eigen::VectorXd area;  // dual (Voronoi) area of each site [h^2], for energy densities
  std::vector<std::uint8_t> fixed;  // 1: clamped (position and rotation held)
  std::vector<std::uint8_t> edge_flags;
  std::vector<Bond> bonds;
  BondLimits limits;
  SheetMaterial material;
  double r_ratio = 0;  // k_s / k_n = k_t / k_b
  /// Repulsion ranges below min(h, reference distance): the two sites of a bond that broke while
  /// closer than that keep their distance at the break as their range (key: i * 2^32 + j, i < j),
  /// so that breaking a compressed bond does not create repulsion energy.
  std::unordered_map<std::uint64_t, double> reduced_range;
  static std::uint64_t pair_key(int i, int j) {
    return (static_cast<std::uint64_t>(std::min(i, j)) << 32) | static_cast<std::uint32_t>(std::max(i, j));
  }
};

/// Builds the model of a flat reference sheet from a random lattice. `clamp_mask`: edge bits
/// (meshing edge flags) whose sites are clamped. Throws std::invalid_argument for nu outside
/// (-1, 1/3].
Model build_model(const meshing::Lattice& lat, const SheetMaterial& mat, std::uint8_t clamp_mask,
                  const Calibration& cal = default_calibration());

/// R column of site k from Q column k.
void update_rotation_cache(Model& m);

/// Stable time step estimate (Gershgorin bound of the stiffest site, translations and
/// rotations; `extra_stiffness` is added per site for contact/repulsion springs):
/// dt = 2 / omega_max.
double critical_time_step(const Model& m, double extra_stiffness);

}  // namespace tearlab::lattice
