#pragma once
// The elastic bond law (lattice/beam_bond.hpp) for a block of kBondLanes bonds at a time, one bond
// per SIMD lane: the vector kernel of compute_forces (lattice/forces.hpp).
//
// What a lane computes is the common case of a tearing run: an intact bond whose directors are
// still those of the reference state (d_i = d_j = n0, e_i = e_j = z: BondRecord::frame < 0, not
// rotated) and which neither breaks nor yields in this evaluation. Then
//   r = x_j - x_i, L = |r|, n = r / L, a_i = R_i n0, a_j = R_j n0, c_i = R_i z, c_j = R_j z,
//   m = (a_i + a_j)/2, s = m x n, b = a_i x a_j, cc = c_i x c_j, t = cc . n
// (R_i, R_j the ends' rotations, made in the lane from their quaternions) and the energy and
// loads are those of beam_bond.hpp, term for term:
//   U = 1/2 k_n (L - L0)^2 + 1/2 k_s L0^2 |s|^2 + 1/2 k_b |b|^2 + 1/2 k_t t^2,
//   g = k_n (L - L0) n + (I - n n^T) [k_s L0^2 (s x m) + k_t t cc] / L,  f_i = g,  f_j = -g,
//   tau_i = -[k_s L0^2/2 a_i x (n x s) + k_b a_i x (a_j x b) + k_t t c_i x (c_j x n)],
//   tau_j = -[k_s L0^2/2 a_j x (n x s) + k_b a_j x (b x a_i) + k_t t c_j x (n x c_i)],
// with k_s = r k_n, k_t = r k_b (Model::r_ratio). A lane whose bond is near or past a limit
// (fracture: (L - L0_ref)/L0_ref or |s| above gamma_s; yield: |eps| above eps_y, the yielding
// part of s above eps_y (all of |s|, or with elastic transverse shear |s . c'|, c' the mean end
// normal made perpendicular to n), k_b |b| or k_t |t| above M_p; each test with a relative margin
// of 1e-9, so that a bond at a limit goes to the exact test) is flagged, and compute_forces evaluates it with the scalar bond_update(), which
// decides and changes the bond's state. The flag never depends on the other lanes.
//
// Layout: the block's inputs are gathered into structure-of-arrays form (one array of kBondLanes
// per component), so that the lane loop is straight-line arithmetic without branches, which the
// compiler vectorises (`#pragma omp simd`; AVX-512 or AVX2 with -march=native; with SSE2 alone
// GCC 12 leaves it scalar: "no vectype" for the lanes' int flags beside the doubles).
// Keep it so: GCC 12 leaves the whole loop scalar for one `if` block in it (measured: 2.4x slower
// than vectorised in bench_lattice; and, on AVX2 hosts, for a `cond ? x : y` select on doubles
// or a loop-invariant bool); the ctest BondBlock.LaneLoopIsVectorised compiles the file and reads
// GCC's -fopt-info-vec report.
// Nothing is allocated and nothing is shared between lanes or blocks: the same loop body is a
// per-bond GPU kernel. Results equal the scalar kernel's to round-off (the compiler may contract
// a*b + c into fused multiply-adds differently in the two; tests/lattice/test_bond_block.cpp).

#include <cstdint>

#include "lattice/beam_bond.hpp"

namespace tearlab::lattice {

inline constexpr int kBondLanes = 8;

/// Inputs of one block, one entry per lane. qi, qj: the ends' unit quaternions (w, x, y, z); the
/// lane makes their rotation matrices (rotation_from_quaternion, 8 values read per end instead of
/// the 9 of a matrix and no cache of matrices to keep). Unused lanes must hold a harmless bond (the
/// caller repeats a valid one) and are ignored.
struct alignas(64) BondBlockIn {
  double xi[3][kBondLanes], xj[3][kBondLanes];
  double qi[4][kBondLanes], qj[4][kBondLanes];
  double n0[3][kBondLanes];
  double L0[kBondLanes], L0_ref[kBondLanes], k_n[kBondLanes], k_b[kBondLanes], M_p[kBondLanes];
};

/// Outputs: loads (f_j = -f_i), energies by mode, and `slow[l]` = 1 where lane l must be evaluated
/// by bond_update() instead (its other outputs are then meaningless).
struct alignas(64) BondBlockOut {
  double fi[3][kBondLanes], ti[3][kBondLanes], tj[3][kBondLanes];
  double axial[kBondLanes], shear[kBondLanes], bending[kBondLanes], torsion[kBondLanes];
  std::int32_t slow[kBondLanes];
};

/// Evaluates the block (see the file comment). `r_ratio` = k_s / k_n = k_t / k_b.
void bond_block(const BondBlockIn& in, const BondLimits& lim, double r_ratio, BondBlockOut& out);

}  // namespace tearlab::lattice
