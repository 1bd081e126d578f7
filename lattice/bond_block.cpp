#include "lattice/bond_block.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tearlab::lattice {

void bond_block(const BondBlockIn& in, const BondLimits& lim, double r_ratio, BondBlockOut& out) {
  constexpr double kMargin = 1.0 - 1e-9;  // a bond this close to a limit goes to the exact test
  const double gs = lim.fracture_strain * kMargin, ey = lim.yield_strain * kMargin;
  const double gs2 = gs * gs, ey2 = ey * ey;
  // as an int, so that the lane loop selects with bitwise operations: GCC 12 does not unswitch a
  // loop-invariant bool inside `omp simd` and then leaves the whole loop scalar
  const int transverse_elastic = lim.elastic_transverse_shear ? 1 : 0;
  constexpr double kTiny = std::numeric_limits<double>::min();
#pragma omp simd
  for (int l = 0; l < kBondLanes; ++l) {
    const double rx = in.xj[0][l] - in.xi[0][l], ry = in.xj[1][l] - in.xi[1][l], rz = in.xj[2][l] - in.xi[2][l];
    const double L = std::sqrt(rx * rx + ry * ry + rz * rz);
    const double nx = rx / L, ny = ry / L, nz = rz / L;
    const double px = in.n0[0][l], py = in.n0[1][l], pz = in.n0[2][l];
    // the ends' rotation matrices from their quaternions (the formula of rotation_of)
    const QuatRotation Ri = rotation_from_quaternion(in.qi[0][l], in.qi[1][l], in.qi[2][l], in.qi[3][l]);
    const QuatRotation Rj = rotation_from_quaternion(in.qj[0][l], in.qj[1][l], in.qj[2][l], in.qj[3][l]);
    // a = R n0 (column-major R), c = R z = third column
    const double aix = Ri.r0 * px + Ri.r3 * py + Ri.r6 * pz;
    const double aiy = Ri.r1 * px + Ri.r4 * py + Ri.r7 * pz;
    const double aiz = Ri.r2 * px + Ri.r5 * py + Ri.r8 * pz;
    const double ajx = Rj.r0 * px + Rj.r3 * py + Rj.r6 * pz;
    const double ajy = Rj.r1 * px + Rj.r4 * py + Rj.r7 * pz;
    const double ajz = Rj.r2 * px + Rj.r5 * py + Rj.r8 * pz;
    const double cix = Ri.r6, ciy = Ri.r7, ciz = Ri.r8;
    const double cjx = Rj.r6, cjy = Rj.r7, cjz = Rj.r8;
    const double mx = 0.5 * (aix + ajx), my = 0.5 * (aiy + ajy), mz = 0.5 * (aiz + ajz);
    // s = m x n, b = a_i x a_j, cc = c_i x c_j, t = cc . n
    const double sx = my * nz - mz * ny, sy = mz * nx - mx * nz, sz = mx * ny - my * nx;
    const double bx = aiy * ajz - aiz * ajy, by = aiz * ajx - aix * ajz, bz = aix * ajy - aiy * ajx;
    const double ccx = ciy * cjz - ciz * cjy, ccy = ciz * cjx - cix * cjz, ccz = cix * cjy - ciy * cjx;
    const double t = ccx * nx + ccy * ny + ccz * nz;

    const double L0 = in.L0[l], kn = in.k_n[l], kb = in.k_b[l], Mp = in.M_p[l];
    const double ks = r_ratio * kn, kt = r_ratio * kb;
    const double s2 = sx * sx + sy * sy + sz * sz, b2 = bx * bx + by * by + bz * bz;
    const double dl = L - L0;
    const double eps_total = (L - in.L0_ref[l]) / in.L0_ref[l];
    const double eps = dl / L0;
    const double Mpm = Mp * kMargin;
    // the part of s that yields: with elastic transverse shear (the runs' default) only s . c', c'
    // the mean end normal made perpendicular to the chord and normalised (0 where it vanishes)
    const double qx = cix + cjx, qy = ciy + cjy, qz = ciz + cjz;
    const double qn = qx * nx + qy * ny + qz * nz;
    const double px2 = qx - nx * qn, py2 = qy - ny * qn, pz2 = qz - nz * qn;
    const double p2 = px2 * px2 + py2 * py2 + pz2 * pz2;
    const double sp = sx * px2 + sy * py2 + sz * pz2;
    // sp^2 / p2, the yielding part of |s|^2; p2 below the smallest normal double (c' vanishes, so
    // does sp: sp^2 <= s2 p2) is taken as that double, without a branch (a max; a `p2 == 0 ?`
    // select was kept as a branch by GCC 12, and the loop left scalar)
    const double sy2 = sp * sp / std::max(p2, kTiny);
    // (bitwise | and & : no branch in the lane loop)
    const int yields_in_shear = (transverse_elastic & (sy2 > ey2)) | ((1 - transverse_elastic) & (s2 > ey2));
    const int slow = !(L > 0) | !(L < HUGE_VAL) | (eps_total > gs) | (s2 > gs2) | (std::abs(eps) > ey) | yields_in_shear |
                     (kb * kb * b2 > Mpm * Mpm) | (kt * std::abs(t) > Mpm);
    out.slow[l] = slow;

    const double ks2 = ks * L0 * L0;
    out.axial[l] = 0.5 * kn * dl * dl;
    out.shear[l] = 0.5 * ks2 * s2;
    out.bending[l] = 0.5 * kb * b2;
    out.torsion[l] = 0.5 * kt * t * t;

    // dn = ks2 (s x m) + kt t cc; g = kn dl n + (dn - n (n . dn)) / L
    const double ktt = kt * t;
    const double dnx = ks2 * (sy * mz - sz * my) + ktt * ccx;
    const double dny = ks2 * (sz * mx - sx * mz) + ktt * ccy;
    const double dnz = ks2 * (sx * my - sy * mx) + ktt * ccz;
    const double ndn = nx * dnx + ny * dny + nz * dnz;
    out.fi[0][l] = kn * dl * nx + (dnx - nx * ndn) / L;
    out.fi[1][l] = kn * dl * ny + (dny - ny * ndn) / L;
    out.fi[2][l] = kn * dl * nz + (dnz - nz * ndn) / L;

    // ns = n x s, bb = kb b
    const double nsx = ny * sz - nz * sy, nsy = nz * sx - nx * sz, nsz = nx * sy - ny * sx;
    const double bbx = kb * bx, bby = kb * by, bbz = kb * bz;
    const double hs = 0.5 * ks2;
    // tau_i = -(hs a_i x ns + a_i x (a_j x bb) + ktt c_i x (c_j x n))
    const double u1x = ajy * bbz - ajz * bby, u1y = ajz * bbx - ajx * bbz, u1z = ajx * bby - ajy * bbx;  // a_j x bb
    const double v1x = cjy * nz - cjz * ny, v1y = cjz * nx - cjx * nz, v1z = cjx * ny - cjy * nx;        // c_j x n
    out.ti[0][l] = -(hs * (aiy * nsz - aiz * nsy) + (aiy * u1z - aiz * u1y) + ktt * (ciy * v1z - ciz * v1y));
    out.ti[1][l] = -(hs * (aiz * nsx - aix * nsz) + (aiz * u1x - aix * u1z) + ktt * (ciz * v1x - cix * v1z));
    out.ti[2][l] = -(hs * (aix * nsy - aiy * nsx) + (aix * u1y - aiy * u1x) + ktt * (cix * v1y - ciy * v1x));
    // tau_j = -(hs a_j x ns + a_j x (bb x a_i) + ktt c_j x (n x c_i))
    const double u2x = bby * aiz - bbz * aiy, u2y = bbz * aix - bbx * aiz, u2z = bbx * aiy - bby * aix;  // bb x a_i
    const double v2x = ny * ciz - nz * ciy, v2y = nz * cix - nx * ciz, v2z = nx * ciy - ny * cix;        // n x c_i
    out.tj[0][l] = -(hs * (ajy * nsz - ajz * nsy) + (ajy * u2z - ajz * u2y) + ktt * (cjy * v2z - cjz * v2y));
    out.tj[1][l] = -(hs * (ajz * nsx - ajx * nsz) + (ajz * u2x - ajx * u2z) + ktt * (cjz * v2x - cjx * v2z));
    out.tj[2][l] = -(hs * (ajx * nsy - ajy * nsx) + (ajx * u2y - ajy * u2x) + ktt * (cjx * v2y - cjy * v2x));
  }
}

}  // namespace tearlab::lattice
