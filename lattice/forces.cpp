#include "lattice/forces.hpp"

#include "lattice/bond_block.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace tearlab::lattice {

namespace {

#if defined(__GNUC__)
#define TEARLAB_COLD __attribute__((noinline, cold))
#else
#define TEARLAB_COLD
#endif

// The rare paths of the bond loop, kept out of it (register pressure of the hot path).
TEARLAB_COLD void journal_bond(std::vector<ForceWorkspace::JournalEntry>& journal, const Model& m, std::size_t bi,
                               BondRecord& rec, std::uint32_t mark) {
  journal.push_back({static_cast<int>(bi), rec,
                     rec.frame >= 0 ? m.bond_frames[static_cast<std::size_t>(rec.frame)] : BondFrame{}});
  rec.journal_mark = mark;
}

TEARLAB_COLD void write_back(Model& m, std::vector<ForceWorkspace::NewFrame>& new_frames, std::size_t bi,
                             BondRecord& rec, Bond& b, double plastic_work) {
  b.plastic_work += plastic_work;
  m.store_bond(rec, b, [&](const BondFrame& f) { new_frames.push_back({bi, f}); });  // frames appended later
}

// Index of the first of `items` (sorted by their first site, .i) whose first site is >= site.
template <class Items>
std::size_t first_of_site(const Items& items, std::size_t site) {
  using Item = typename Items::value_type;
  return static_cast<std::size_t>(
      std::partition_point(items.begin(), items.end(),
                           [site](const Item& x) { return static_cast<std::size_t>(x.i) < site; }) -
      items.begin());
}

// [begin, end) of chunk t of n items split into T chunks.
inline void chunk(std::size_t n, int t, int T, std::size_t& b, std::size_t& e) {
  b = n * static_cast<std::size_t>(t) / static_cast<std::size_t>(T);
  e = n * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(T);
}
}  // namespace

bool bonds_in_owner_order(const std::vector<BondRecord>& bonds) {
  for (std::size_t b = 0; b < bonds.size(); ++b) {
    if (bonds[b].i >= bonds[b].j) return false;
    if (b > 0 && bonds[b].i < bonds[b - 1].i) return false;
  }
  return true;
}

ForceSummary compute_forces(Model& m, double time, const std::vector<contact::IndexPair>& pairs,
                            double k_rep, ForceWorkspace& ws, Eigen::Matrix3Xd& F, Eigen::Matrix3Xd& T,
                            bool zeroed) {
  const int nt = omp_get_max_threads();
  if (static_cast<int>(ws.remote.size()) < nt) ws.remote.resize(static_cast<std::size_t>(nt));
  if (static_cast<int>(ws.journal.size()) < nt) ws.journal.resize(static_cast<std::size_t>(nt));
  if (static_cast<int>(ws.new_frames.size()) < nt) ws.new_frames.resize(static_cast<std::size_t>(nt));
  const std::uint32_t mark = ws.journal_on ? ws.journal_mark : 0;  // 0: no journal
  zeroed = zeroed && F.cols() == m.n && T.cols() == m.n;
  F.resize(3, m.n);  // no-ops at the right size
  T.resize(3, m.n);
  std::vector<ForceSummary> part(static_cast<std::size_t>(nt));
  const double h = m.material.h;
  using Remote = ForceWorkspace::RemoteLoad;

  int team = nt;
#pragma omp parallel num_threads(nt)
  {
    // ranges follow the team that really runs (OMP_DYNAMIC or a thread limit may give fewer
    // threads than requested); every site, bond and pair is then covered
#pragma omp single
    team = omp_get_num_threads();
    const int t = omp_get_thread_num();
    // the thread's sums on its own stack, copied out at the end: part[t] of neighbouring threads
    // share cache lines (88-byte records), and the per-bond updates of those sums made the two
    // threads' cores pass the line back and forth (false sharing)
    ForceSummary s;
    std::vector<Remote>& remote = ws.remote[static_cast<std::size_t>(t)];
    remote.clear();
    std::vector<ForceWorkspace::JournalEntry>& journal = ws.journal[static_cast<std::size_t>(t)];
    std::vector<ForceWorkspace::NewFrame>& new_frames = ws.new_frames[static_cast<std::size_t>(t)];
    new_frames.clear();
    std::size_t s0, s1;
    chunk(static_cast<std::size_t>(m.n), t, team, s0, s1);
    const int own_end = static_cast<int>(s1);
    if (!zeroed) {
      F.middleCols(static_cast<Eigen::Index>(s0), static_cast<Eigen::Index>(s1 - s0)).setZero();
      T.middleCols(static_cast<Eigen::Index>(s0), static_cast<Eigen::Index>(s1 - s0)).setZero();
    }

    const std::size_t b0 = first_of_site(m.bonds, s0), b1 = first_of_site(m.bonds, s1);
    // the loads of one bond on its ends, added in bond order (the same order for both kernels)
    auto add_loads = [&](int i, int j, const Vec3& f_i, const Vec3& tau_i, const Vec3& f_j, const Vec3& tau_j) {
      F.col(i) += f_i;
      T.col(i) += tau_i;
      if (j < own_end) {
        F.col(j) += f_j;
        T.col(j) += tau_j;
      } else {
        remote.push_back({j, f_j, tau_j});
      }
    };
    // a bond's elastic energy into the thread's sums (bond order, both kernels)
    auto book = [&s](const BondEnergy& e) {
      s.bond_energy.axial += e.axial;
      s.bond_energy.shear += e.shear;
      s.bond_energy.bending += e.bending;
      s.bond_energy.torsion += e.torsion;
    };
    // the scalar bond law: fracture, return mapping, loads (every bond of the scalar kernel; the
    // bonds the vector kernel flags)
    auto scalar_bond = [&](std::size_t bi) {
      BondRecord& rec = m.bonds[bi];
      Bond b = m.bond(rec);
      bool changed = false;
      const BondUpdate u = bond_update(b, m.limits, time, m.X.col(b.i), rotation_of(m, b.i), m.X.col(b.j), rotation_of(m, b.j),
                                       [&] {
                                         changed = true;
                                         if (mark != 0 && rec.journal_mark != mark)
                                           journal_bond(journal, m, bi, rec, mark);
                                       });
      // written back only when changed: an elastic step leaves the record untouched
      if (changed) write_back(m, new_frames, bi, rec, b, u.plastic_work);
      if (u.broke) {
        s.fracture_energy += u.fracture_energy;
        s.broken.push_back(static_cast<int>(bi));
        s.last_loads.push_back({b.i, b.j, u.last_load});
        return;
      }
      s.plastic_work += u.plastic_work;
      if (u.flowed) s.last_loads.push_back({b.i, b.j, u.last_load});
      book(u.energy);
      add_loads(b.i, b.j, u.load.f_i, u.load.tau_i, u.load.f_j, u.load.tau_j);
    };
    if (ws.scalar_kernel) {
      for (std::size_t bi = b0; bi < b1; ++bi)
        if (!m.bonds[bi].broken()) scalar_bond(bi);
    } else {
      // vector kernel (lattice/bond_block.hpp): blocks of kBondLanes intact bonds in bond order;
      // a lane flagged slow, or a bond with its own directors, goes through scalar_bond()
      BondBlockIn in;  // on this thread's stack (4.7 kB together)
      BondBlockOut out;
      std::size_t idx[kBondLanes];
      std::size_t bi = b0;
      while (bi < b1) {
        int n = 0;
        for (; bi < b1 && n < kBondLanes; ++bi) {
          // the records two blocks ahead (a 104-byte record each: the loop streams them), and the
          // position and rotation of the far end of the bond one block ahead (a neighbour of the
          // current sites, often out of cache)
          __builtin_prefetch(&m.bonds[std::min(bi + 2 * kBondLanes, b1 - 1)]);
          const int ahead = m.bonds[std::min(bi + kBondLanes, b1 - 1)].j;
          __builtin_prefetch(m.X.col(ahead).data());
          __builtin_prefetch(m.Q.col(ahead).data());
          __builtin_prefetch(F.col(ahead).data(), 1);  // its force and torque get the load
          __builtin_prefetch(T.col(ahead).data(), 1);
          if (!m.bonds[bi].broken()) idx[n++] = bi;
        }
        if (n == 0) break;
        for (int l = 0; l < kBondLanes; ++l) {
          const BondRecord& r = m.bonds[idx[l < n ? l : 0]];  // unused lanes repeat the first bond
          const double* xi = m.X.col(r.i).data();
          const double* xj = m.X.col(r.j).data();
          const double* Qi = m.Q.col(r.i).data();
          const double* Qj = m.Q.col(r.j).data();
          for (int c = 0; c < 3; ++c) {
            in.xi[c][l] = xi[c];
            in.xj[c][l] = xj[c];
            in.n0[c][l] = r.n0[c];
          }
          for (int c = 0; c < 4; ++c) {
            in.qi[c][l] = Qi[c];
            in.qj[c][l] = Qj[c];
          }
          in.L0[l] = r.L0;
          in.L0_ref[l] = r.L0_ref;
          in.k_n[l] = r.k_n;
          in.k_b[l] = r.k_b;
          in.M_p[l] = r.M_p;
        }
        bond_block(in, m.limits, m.r_ratio, out);
        for (int l = 0; l < n; ++l) {
          const BondRecord& r = m.bonds[idx[l]];
          if (out.slow[l] || r.frame >= 0 || r.rotated) {
            scalar_bond(idx[l]);
            continue;
          }
          ++s.vector_bonds;
          book({out.axial[l], out.shear[l], out.bending[l], out.torsion[l]});
          const Vec3 f(out.fi[0][l], out.fi[1][l], out.fi[2][l]);
          add_loads(r.i, r.j, f, Vec3(out.ti[0][l], out.ti[1][l], out.ti[2][l]), -f,
                    Vec3(out.tj[0][l], out.tj[1][l], out.tj[2][l]));
        }
      }
    }
    const std::size_t p0 = first_of_site(pairs, s0), p1 = first_of_site(pairs, s1);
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
      F.col(i) += f;
      if (j < own_end) F.col(j) -= f;
      else remote.push_back({j, -f, Vec3::Zero()});
      s.repulsion_energy += 0.5 * k_rep * ov * ov;
    }
#pragma omp barrier
    // loads on this thread's sites from the bonds and pairs of earlier threads, in thread order
    for (int u = 0; u < t; ++u)
      for (const Remote& x : ws.remote[static_cast<std::size_t>(u)])
        if (static_cast<std::size_t>(x.site) >= s0 && static_cast<std::size_t>(x.site) < s1) {
          F.col(x.site) += x.f;
          T.col(x.site) += x.tau;
        }
    part[static_cast<std::size_t>(t)] = std::move(s);
  }

  // directors that left the reference this evaluation get their BondFrame (serial: appends)
  for (int t = 0; t < team; ++t)
    for (const ForceWorkspace::NewFrame& f : ws.new_frames[static_cast<std::size_t>(t)]) {
      m.bonds[f.bond].frame = static_cast<std::int32_t>(m.bond_frames.size());
      m.bond_frames.push_back(f.frame);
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
    out.vector_bonds += s.vector_bonds;
    out.broken.insert(out.broken.end(), s.broken.begin(), s.broken.end());
    out.last_loads.insert(out.last_loads.end(), s.last_loads.begin(), s.last_loads.end());
  }
  return out;
}

BondEnergy total_bond_energy(const Model& m) {
  BondEnergy e;
  for (const BondRecord& r : m.bonds) {
    if (r.broken()) continue;
    const Bond b = m.bond(r);
    const BondEnergy x = bond_energy(b, m.X.col(b.i), rotation_of(m, b.i), m.X.col(b.j), rotation_of(m, b.j));
    e.axial += x.axial;
    e.shear += x.shear;
    e.bending += x.bending;
    e.torsion += x.torsion;
  }
  return e;
}

}  // namespace tearlab::lattice
