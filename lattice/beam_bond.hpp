#pragma once
// The elastic-plastic corotational beam bond of the lattice (Tallinen & Mahadevan, PRL 107,
// 245502 (2011); element family of Tallinen, Astrom & Timonen, Nat. Mater. 8, 25 (2009)).
//
// Kinematics. Site i has position x_i and rotation R_i (from its unit quaternion). A bond
// (i, j) keeps, in the body frames of its two ends, a chord director d_i, d_j (unit; both
// equal the reference chord direction n0 at t = 0) and a normal director e_i, e_j (unit, the
// sheet normal at t = 0). In world coordinates
//   r = x_j - x_i,  L = |r|,  n = r / L,
//   a_i = R_i d_i,  a_j = R_j d_j,  c_i = R_i e_i,  c_j = R_j e_j,  m = (a_i + a_j) / 2.
// Generalised strains (all invariant under a rigid motion of the bond):
//   axial   eps = (L - L0) / L0                    stretch of the chord
//   shear   s   = m x n            (3-vector, ⊥ n)  |s| = sine of the angle between the chord
//                                                    and the mean end director: sway in the
//                                                    plane and transverse shear out of it
//   bending b   = a_i x a_j        (3-vector)       |b| = sine of the relative rotation of
//                                                    the end directors: bending about the two
//                                                    axes normal to the chord
//   torsion t   = (c_i x c_j) . n  (scalar)         sine of the twist about the chord
// Pure bending of the ends (rotations +beta, -beta) gives s = 0, b = sin 2beta; pure sway
// gives b = 0; pure twist gives s = b = 0: the four modes are uncoupled to first order.
//
// Energy (one per bond; forces and torques are its exact negative gradients):
//   U = 1/2 k_n (L - L0)^2 + 1/2 k_s L0^2 |s|^2 + 1/2 k_b |b|^2 + 1/2 k_t t^2
// k_n, k_s: force/length [E h]; k_b, k_t: moment [E h^3]. For a straight beam, k_n = EA/L,
// k_s = 12 EI/L^3 (sway), k_b = EI/L, k_t = GJ/L.
//
// Gradients (g = dU/dr, F_j = -g, F_i = +g; tau = -dU/dphi for a world rotation increment
// dphi of the end, da = dphi x a):
//   g      = k_n (L - L0) n + (I - n n^T) [k_s L0^2 (s x m) + k_t t (c_i x c_j)] / L
//   tau_i  = -[ k_s L0^2/2 a_i x (n x s) + k_b a_i x (a_j x b) + k_t t c_i x (c_j x n) ]
//   tau_j  = -[ k_s L0^2/2 a_j x (n x s) + k_b a_j x (b x a_i) + k_t t c_j x (n x c_i) ]
// (derivation: docs/lattice.md; checked against finite differences in tests/lattice).
//
// Plasticity (ideal elastic-plastic in every mode, return mapping of the rest state at the
// end of each force evaluation): when a mode's elastic strain exceeds its yield limit the
// rest state is moved so that it sits on the limit (modes are returned in the order below; a
// later return can move an earlier mode slightly off its limit):
//   axial   |eps| > eps_y            -> L0 = L / (1 +- eps_y)
//   shear   |s| > eps_y              -> d_i, d_j rotated together about s/|s| towards n
//           (elastic_transverse_shear, the default of the runs: only the in-plane sway
//           s . c' yields, c' the mean end normal (c_i + c_j) made perpendicular to n and
//           normalised; |s . c'| > eps_y -> d_i, d_j rotated together about +-c' so that
//           |s . c'| = eps_y, the transverse part of s, along n x c', unchanged)
//   bending k_b |b| > M_p            -> d_i, d_j rotated towards each other about b/|b|
//   torsion k_t |t| > T_p            -> e_i, e_j rotated towards each other about n
// with M_p = C_p sigma_y h^2 l / (4 (1 + 2/pi)) (l the bond's Voronoi facet length; lattice/model.hpp),
// so that a strip saturates at sigma_y h^2 / 4 per unit width, and T_p = M_p likewise. The energy
// released by the update is the plastic dissipation.
// Why transverse shear stays elastic by default: a thin sheet has no transverse shear (Kirchhoff);
// the lattice's transverse shear stiffness is what holds the sites' rotations to the chords. If it
// yields, a fold can kink at a site, whose two sides then sit at half the fold angle each from
// the site's frame, a total shear of a quarter of the fold angle: a fold sharper than ~95 degrees
// breaks its bonds in "shear" (sin(phi/4) > gamma_s = 0.4). Ductile tongues were then chopped at
// every fold; with it elastic, they fold into concertinas between two cracks (docs/results.md).
//
// Fracture: the bond breaks when its total tensile strain (L - L0_ref)/L0_ref or its total
// shear angle |m_ref x n| (m_ref from the reference chord n0 carried by the two end frames)
// exceeds gamma_s. Compression never breaks a bond. Its elastic energy at that moment is the
// fracture energy.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace tearlab::lattice {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// The rotation matrix of the unit quaternion (w, x, y, z): r[c] is element c of the column-major
/// 3 x 3 (row c % 3, column c / 3). The one formula for it: the scalar bond path (rotation_of,
/// lattice/model.hpp) and the lanes of the vector kernel (bond_block.cpp) both call it, so that
/// they see the same matrix. (Nine named members, not an array: GCC 12 leaves the vector kernel's
/// lane loop scalar when the loop holds a local array.)
struct QuatRotation {
  double r0, r1, r2, r3, r4, r5, r6, r7, r8;
};
inline QuatRotation rotation_from_quaternion(double w, double x, double y, double z) {
  return {1 - 2 * (y * y + z * z), 2 * (x * y + w * z),     2 * (x * z - w * y),
          2 * (x * y - w * z),     1 - 2 * (x * x + z * z), 2 * (y * z + w * x),
          2 * (x * z + w * y),     2 * (y * z - w * x),     1 - 2 * (x * x + y * y)};
}

/// Rest state and constants of one bond. Directors in the body frames of the ends. (The bond law's
/// whole view of a bond; the model stores bonds more compactly: BondRecord, lattice/model.hpp.)
struct Bond {
  std::int32_t i = 0, j = 0;
  double L0 = 1;       ///< current rest length (plastic)
  double L0_ref = 1;   ///< reference length (fracture criterion)
  double k_n = 0, k_s = 0, k_b = 0, k_t = 0;
  double M_p = 0;      ///< plastic moment (bending and torsion cap) [E h^3]
  Vec3 d_i, d_j;       ///< chord directors in body frames
  Vec3 e_i, e_j;       ///< normal directors in body frames
  Vec3 n0;             ///< reference chord direction (= d_i = d_j at t = 0)
  double plastic_work = 0; ///< accumulated plastic dissipation of this bond [E h^3]
  double break_time = -1;  ///< < 0 while intact
  std::int8_t mode = 0;    ///< 0 intact, 1 tensile, 2 shear (when broken)
  bool rotated = false;    ///< chord directors moved by plastic flow (else d_i = d_j = n0)
  bool broken() const { return mode != 0; }
};

/// Energy of one bond split by mode [E h^3].
struct BondEnergy {
  double axial = 0, shear = 0, bending = 0, torsion = 0;
  double total() const { return axial + shear + bending + torsion; }
};

/// Generalised strains of one bond.
struct BondStrain {
  double eps = 0;        ///< axial (elastic, from L0)
  double eps_total = 0;  ///< axial from L0_ref
  Vec3 s, b;             ///< shear and bending vectors
  double t = 0;          ///< torsion
  double shear_total = 0;  ///< |m_ref x n|
};

/// Loads of one bond on its two ends (world frame).
struct BondLoad {
  Vec3 f_i, f_j, tau_i, tau_j;
};

/// Material limits shared by every bond.
struct BondLimits {
  double yield_strain = 0;     ///< eps_y = sigma_y / E; +inf: elastic
  double fracture_strain = 0;  ///< gamma_s
  bool elastic_transverse_shear = false;  ///< only the in-plane part of s yields (see above)
};

/// Strains of bond `b` for ends at (x_i, R_i), (x_j, R_j).
inline BondStrain bond_strain(const Bond& b, const Vec3& x_i, const Mat3& R_i, const Vec3& x_j, const Mat3& R_j);

/// Energy of bond `b` (elastic only, no state change).
inline BondEnergy bond_energy(const Bond& b, const Vec3& x_i, const Mat3& R_i, const Vec3& x_j, const Mat3& R_j);

/// Loads (exact negative gradient of bond_energy), no state change.
inline BondLoad bond_load(const Bond& b, const Vec3& x_i, const Mat3& R_i, const Vec3& x_j, const Mat3& R_j);

/// Outcome of a full update of one bond.
struct BondUpdate {
  BondLoad load;
  BondEnergy energy;       ///< after the plastic update
  double plastic_work = 0; ///< energy released by the return mapping this call
  double fracture_energy = 0;  ///< elastic energy at the moment of breaking
  /// What the step's closing half-kick adds to `load` (Dynamics::step), so that velocity Verlet
  /// integrates the force that acted along the step: for a bond that broke, the whole load it
  /// carried at the break (rest state and kinematics of the break); for a bond that flowed, its
  /// elastic predictor's load minus the returned one. Without it every break costs
  /// -F_b . dx / 2 of energy and every plastic update (F_trial - F) . dx / 2, dx the last step's
  /// motion of the bond's ends.
  BondLoad last_load{};
  bool broke = false;
  bool flowed = false;  ///< the return mapping changed the rest state
};

/// The bond law as used by the solver, for one bond (LAMMPS-style `single`): fracture check,
/// return mapping (updates the rest state of `b`), then loads and energy. A bond that breaks
/// is marked (mode, break_time) and carries no load; its load at the break is `last_load`.
inline BondUpdate bond_update(Bond& b, const BondLimits& lim, double time, const Vec3& x_i, const Mat3& R_i,
                       const Vec3& x_j, const Mat3& R_j);

/// As above; `before_change()` is called once, just before the bond's state is first changed
/// (fracture or plastic flow), and not at all in an elastic update (the bond journal of
/// compute_forces uses it to copy the bond as it was).
template <class BeforeChange>
inline BondUpdate bond_update(Bond& b, const BondLimits& lim, double time, const Vec3& x_i, const Mat3& R_i,
                              const Vec3& x_j, const Mat3& R_j, BeforeChange&& before_change);

}  // namespace tearlab::lattice

#include "lattice/beam_bond_inl.hpp"
