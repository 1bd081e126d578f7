#pragma once
// The lattice model: sites (mass points with rotations) joined by beam bonds (beam_bond.hpp),
// calibrated to a thin sheet of Young's modulus E, Poisson ratio nu and thickness h.
//
// State (structure of arrays; column k of each 3 x N / 4 x N matrix is site k):
//   X  positions [h], V velocities [c], Q unit quaternions (w, x, y, z) body -> world,
//   W  angular velocities in the world frame [c/h]. A site's rotation matrix is made from Q where
//   it is needed (rotation_of; the vector bond kernel makes it in its lanes): no cache of it is
//   kept: a cache (72 B per site) cost a write of every site's matrix in the drift pass and a read
//   of 18 values per bond instead of 8 (figures in docs/results.md).
// Mass m_i = rho h^3 for every site (the mean area per site is h^2; a uniform mass keeps the
// stable time step set by the stiffest bonds, not by the smallest boundary cells); rotational
// inertia isotropic I_i = m_i h^2 / 6 (a cube of side h: isotropic, so dW/dt = tau / I has no
// gyroscopic term and the rotation update is exact for torque-free motion; it only sets the time
// scale of the rotational modes, which are slaved to the translations in quasi-static tearing).
//
// Calibration (docs/lattice.md). For a regular triangular lattice of spacing a with axial and
// sway stiffnesses k_n, k_s = r k_n and bending/torsion stiffnesses k_b, k_t = r k_b:
//   nu = (1 - r) / (3 + r),  E h = 2 sqrt3 k_n (1 + r) / (3 + r),  D = sqrt3 k_b (3 + r) / 4.
// For the random lattice each bond is weighted by w = l / L0, l its Voronoi facet (dual) length
// (1/sqrt3 on the regular lattice), which makes uniform dilation and spherical bending exact:
//   k_n = C_n E h w / (1 - nu),       k_b = C_b E h^3 w / (12 (1 - nu)),
//   k_s = r k_n,  k_t = r k_b,  r = random_lattice_shear_ratio(nu)   (0.222 for nu = 0.3),
// where r comes from the MEASURED Poisson ratio of the random lattice (its shear modulus relaxes
// non-affinely, so the regular-lattice rule r = (1 - 3 nu)/(1 + nu) would give nu = 0.415).
//   M_p = C_p sigma_y h^2 l / (4 (1 + 2/pi))   (bending and torsion cap: an isotropic network of
//         hinges that all carry M_p gives the plate's fully plastic moment sigma_y h^2 / 4 per
//         unit width; the 1 + 2/pi is the orientation average of cos^2 + |sin cos|).
// C_n, C_b, C_p: corrections measured by tests/lattice/test_calibration.cpp and fixed in
// default_calibration().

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

/// r = k_s/k_n = k_t/k_b giving Poisson ratio nu on the random lattice (measured table,
/// linear interpolation). Throws std::invalid_argument outside the measured range [0.227, 0.415].
double random_lattice_shear_ratio(double nu);

/// Material and geometry that set the bond constants.
struct SheetMaterial {
  double E = 1, nu = 0.3, rho = 1, h = 1;
  double yield_strain = 0;     // sigma_y / E (+inf: elastic)
  double fracture_strain = 0;  // gamma_s
  bool plastic_transverse_shear = false;  // BondLimits::elastic_transverse_shear = !this
};

/// How the model stores a bond (104 bytes instead of the 208 of a Bond): the bond law's constants,
/// its reference chord n0 and rest state, without the directors while they are those of the
/// reference state, d_i = d_j = n0 and e_i = e_j = z (the sheet normal). That holds for every bond
/// of an elastic sheet; a bond whose directors plastic flow has moved keeps them in
/// Model::bond_frames[frame]. Model::bond() gives the Bond, Model::store_bond() writes one back.
struct BondRecord {
  std::int32_t i = 0, j = 0;
  double L0 = 1, L0_ref = 1;
  double k_n = 0, k_b = 0, M_p = 0;  ///< k_s = r_ratio k_n and k_t = r_ratio k_b (Model::bond)
  Vec3 n0;  ///< reference chord direction (X_ref_j - X_ref_i) / L0_ref
  double plastic_work = 0, break_time = -1;
  std::int32_t frame = -1;  ///< index into Model::bond_frames; -1: reference directors
  /// Mark of the bond journal (Dynamics::mark_bonds) the bond was last copied into; bookkeeping
  /// of the run, not of the bond law (not in checkpoints).
  std::uint32_t journal_mark = 0;
  std::int8_t mode = 0;
  bool rotated = false;
  bool broken() const { return mode != 0; }
};

/// The four directors of a bond whose rest state plastic flow has moved (see BondRecord).
struct BondFrame {
  Vec3 d_i, d_j, e_i, e_j;
};

struct Model {
  int n = 0;
  Eigen::Matrix3Xd X, V, W, X_ref;
  Eigen::Matrix4Xd Q;
  Eigen::VectorXd mass, inertia;
  Eigen::VectorXd area;  // dual (Voronoi) area of each site [h^2], for energy densities
  std::vector<std::uint8_t> fixed;  // 1: clamped (position and rotation held)
  std::vector<std::uint8_t> edge_flags;
  std::vector<BondRecord> bonds;  // sorted by i, i < j (the lattice's order; compute_forces relies on it)
  std::vector<BondFrame> bond_frames;  // directors of the bonds that have them (BondRecord::frame)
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

  /// The Bond (the bond law's view) of record `r`: its directors from bond_frames, or the
  /// reference ones.
  Bond bond(const BondRecord& r) const {
    Bond b;
    b.i = r.i;
    b.j = r.j;
    b.L0 = r.L0;
    b.L0_ref = r.L0_ref;
    b.k_n = r.k_n;
    b.k_s = r_ratio * r.k_n;
    b.k_b = r.k_b;
    b.k_t = r_ratio * r.k_b;
    b.M_p = r.M_p;
    b.n0 = r.n0;
    if (r.frame < 0) {
      b.d_i = b.d_j = b.n0;
      b.e_i = b.e_j = Vec3::UnitZ();
    } else {
      const BondFrame& f = bond_frames[static_cast<std::size_t>(r.frame)];
      b.d_i = f.d_i;
      b.d_j = f.d_j;
      b.e_i = f.e_i;
      b.e_j = f.e_j;
    }
    b.plastic_work = r.plastic_work;
    b.break_time = r.break_time;
    b.mode = r.mode;
    b.rotated = r.rotated;
    return b;
  }
  Bond bond(std::size_t k) const { return bond(bonds[k]); }

  /// True when the directors of `b` are the reference ones (no BondFrame needed).
  static bool reference_directors(const Bond& b) {
    return b.d_i == b.n0 && b.d_j == b.n0 && b.e_i == Vec3::UnitZ() && b.e_j == Vec3::UnitZ();
  }
  /// Writes the rest state of `b` back into record `r` (the constants, i and j stay). Directors
  /// that left the reference go to r's BondFrame; when r has none yet, add_frame(frame) is called
  /// with them: the two-argument form appends one to bond_frames and points r at it (not
  /// thread-safe), compute_forces collects them in its parallel loop and appends them after it.
  template <class AddFrame>
  void store_bond(BondRecord& r, const Bond& b, AddFrame&& add_frame) {
    store_state(r, b);
    if (r.frame >= 0)
      bond_frames[static_cast<std::size_t>(r.frame)] = {b.d_i, b.d_j, b.e_i, b.e_j};
    else if (!reference_directors(b))
      add_frame(BondFrame{b.d_i, b.d_j, b.e_i, b.e_j});
  }
  void store_bond(BondRecord& r, const Bond& b) {
    store_bond(r, b, [&](const BondFrame& f) {
      r.frame = static_cast<std::int32_t>(bond_frames.size());
      bond_frames.push_back(f);
    });
  }
  /// The scalar rest state of `b` (L0, plastic work, break time, mode, rotated) into `r`.
  static void store_state(BondRecord& r, const Bond& b) {
    r.L0 = b.L0;
    r.plastic_work = b.plastic_work;
    r.break_time = b.break_time;
    r.mode = b.mode;
    r.rotated = b.rotated;
  }
};

/// Builds the model of a flat reference sheet from a random lattice. `clamp_mask`: edge bits
/// (meshing edge flags) whose sites are clamped. Throws std::invalid_argument for nu outside
/// the range of random_lattice_shear_ratio().
Model build_model(const meshing::Lattice& lat, const SheetMaterial& mat, std::uint8_t clamp_mask,
                  const Calibration& cal = default_calibration());

/// Geometric imperfection: every site gets a reference offset z_k = a * u_k, u_k uniform in
/// [-1, 1] from a counter-based generator (splitmix64 of seed and k, the same on every machine).
/// Applied to X and X_ref and to the bonds' rest state (rest lengths and chord directors), so the
/// imperfect sheet is stress-free.
void apply_imperfection(Model& m, double amplitude, std::uint64_t seed);

/// A straight cut in the sheet's plane, from (x0, y0) to (x1, y1) (sheet.cuts).
struct Cut {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

/// Leaves out every bond whose chord, projected on the sheet's plane in the reference state,
/// crosses a cut: its ends lie strictly on opposite sides of the cut's line and the cut's ends do
/// not lie strictly on the same side of the chord. The two sites then repel like those of a bond
/// broken at rest: with the range reduced to their distance where that is below h (the rule of a
/// break, Dynamics), so that the cut's faces start in contact without load. Keeps the bonds' order.
/// Returns the number of bonds removed.
std::size_t cut_bonds(Model& m, const std::vector<Cut>& cuts);

/// Rotation matrix (body -> world) of site k, from its quaternion.
inline Mat3 rotation_of(const Model& m, int k) {
  const QuatRotation q = rotation_from_quaternion(m.Q(0, k), m.Q(1, k), m.Q(2, k), m.Q(3, k));
  Mat3 R;
  R << q.r0, q.r3, q.r6, q.r1, q.r4, q.r7, q.r2, q.r5, q.r8;  // (row-wise comma initialiser)
  return R;
}

/// Stable time step estimate (Gershgorin bound of the stiffest site, translations and
/// rotations; `extra_stiffness` is added per site for contact/repulsion springs):
/// dt = 2 / omega_max.
double critical_time_step(const Model& m, double extra_stiffness);

}  // namespace tearlab::lattice
