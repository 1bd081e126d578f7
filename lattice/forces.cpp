#include "lattice/forces.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace tearlab::lattice {

namespace {
inline Eigen::Map<const Mat3> rot_of(const Model& m, int k) { return Eigen::Map<const Mat3>(m.R.col(k).data()); }

// [begin, end) of chunk t of n items split into T chunks.
inline void chunk(std::size_t n, int t, int T, std::size_t& b, std::size_t& e) {
  b = n * static_cast<std::size_t>(t) / static_cast<std::size_t>(T);
  e = n * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(T);
}
}  // namespace

ForceSummary compute_forces(Model& m, double time, const std::vector<contact::IndexPair>& pairs,
                            double k_rep, ForceWorkspace& ws, Eigen::Matrix3Xd& F, Eigen::Matrix3Xd& T) {
  const int nt = omp_get_max_threads();
  if (static_cast<int>(ws.F.size()) != nt || (nt > 0 && ws.F[0].cols() != m.n)) {
    ws.F.assign(static_cast<std::size_t>(nt), Eigen::Matrix3Xd::Zero(3, m.n));
    ws.T.assign(static_cast<std::size_t>(nt), Eigen::Matrix3Xd::Zero(3, m.n));
  }
  std::vector<ForceSummary> part(static_cast<std::size_t>(nt));
  const double h = m.material.h;

  int team = nt;
#pragma omp parallel num_threads(nt)
  {
    // chunks follow the team that really runs (OMP_DYNAMIC or a thread limit may give fewer
    // threads than requested); every chunk of bonds, pairs and sites is then covered
#pragma omp single
    team = omp_get_num_threads();
    const int t = omp_get_thread_num();
    Eigen::Matrix3Xd& Ft = ws.F[static_cast<std::size_t>(t)];
    Eigen::Matrix3Xd& Tt = ws.T[static_cast<std::size_t>(t)];
    Ft.setZero();
    Tt.setZero();
    ForceSummary& s = part[static_cast<std::size_t>(t)];
    std::size_t b0, b1;
    chunk(m.bonds.size(), t, team, b0, b1);
    for (std::size_t bi = b0; bi < b1; ++bi) {
      Bond& b = m.bonds[bi];
      if (b.broken()) continue;
      const BondUpdate u = bond_update(b, m.limits, time, m.X.col(b.i), rot_of(m, b.i), m.X.col(b.j), rot_of(m, b.j));
      if (u.broke) {
        s.fracture_energy += u.fracture_energy;
        s.broken.push_back(static_cast<int>(bi));
        continue;
      }
      s.plastic_work += u.plastic_work;
      b.plastic_work += u.plastic_work;
      s.bond_energy.axial += u.energy.axial;
      s.bond_energy.shear += u.energy.shear;
      s.bond_energy.bending += u.energy.bending;
      s.bond_energy.torsion += u.energy.torsion;
      Ft.col(b.i) += u.load.f_i;
      Ft.col(b.j) += u.load.f_j;
      Tt.col(b.i) += u.load.tau_i;
      Tt.col(b.j) += u.load.tau_j;
    }
    std::size_t p0, p1;
    chunk(pairs.size(), t, team, p0, p1);
    for (std::size_t pi = p0; pi < p1; ++pi) {
      const int i = pairs[pi].i, j = pairs[pi].j;
      const Vec3 d = m.X.col(i) - m.X.col(j);
      const double r2 = d.squaredNorm();
      if (r2 >= h * h) continue;
      double rc = std::min(h, (m.X_ref.col(i) - m.X_ref.col(j)).norm());
      const double r = std::sqrt(r2);
      if (r >= rc || r == 0) continue;
      if (!m.reduced_range.empty()) {
        const auto it = m.reduced_range.find(Model::pair_key(i, j));
        if (it != m.reduced_range.end()) rc = std::min(rc, it->second);
        if (r >= rc) continue;
      }
      const double ov = rc - r;
      const Vec3 f = (k_rep * ov / r) * d;
      Ft.col(i) += f;
      Ft.col(j) -= f;
      s.repulsion_energy += 0.5 * k_rep * ov * ov;
    }
#pragma omp barrier
    // Deterministic reduction: sites split into chunks, buffers summed in thread order.
    std::size_t s0, s1;
    chunk(static_cast<std::size_t>(m.n), t, team, s0, s1);
    const Eigen::Index c0 = static_cast<Eigen::Index>(s0), cn = static_cast<Eigen::Index>(s1 - s0);
    F.middleCols(c0, cn) = ws.F[0].middleCols(c0, cn);
    T.middleCols(c0, cn) = ws.T[0].middleCols(c0, cn);
    for (int u = 1; u < team; ++u) {
      F.middleCols(c0, cn) += ws.F[static_cast<std::size_t>(u)].middleCols(c0, cn);
      T.middleCols(c0, cn) += ws.T[static_cast<std::size_t>(u)].middleCols(c0, cn);
    }
  }

  ForceSummary out;
  part.resize(static_cast<std::size_t>(team));
  for (const ForceSummary& s : part) {
    out.bond_energy.axial += s.bond_energy.axial;
    out.bond_energy.shear += s.bond_energy.shear;
    out.bond_energy.bending += s.bond_energy.bending;
    out.bond_energy.torsion += s.bond_energy.torsion;
    out.repulsion_energy += s.repulsion_energy;
    out.plastic_work += s.plastic_work;
    out.fracture_energy += s.fracture_energy;
    out.broken.insert(out.broken.end(), s.broken.begin(), s.broken.end());
  }
  return out;
}

BondEnergy total_bond_energy(const Model& m) {
  BondEnergy e;
  for (const Bond& b : m.bonds) {
    if (b.broken()) continue;
    const BondEnergy x = bond_energy(b, m.X.col(b.i), rot_of(m, b.i), m.X.col(b.j), rot_of(m, b.j));
    e.axial += x.axial;
    e.shear += x.shear;
    e.bending += x.bending;
    e.torsion += x.torsion;
  }
  return e;
}

}  // namespace tearlab::lattice
