#pragma once
// Bulk force evaluation of the lattice: every intact bond (the vector kernel of bond_block.hpp
// for the elastic bonds with reference directors, the same bond_update() that tests call for a
// single bond for the rest, or bond_update() for all with ForceWorkspace::scalar_kernel) and the
// self-avoidance repulsion between non-bonded sites.
//
// Threading and determinism (owner computes): the sites are split into T contiguous ranges, one per
// thread; thread t zeroes and accumulates the force and torque of its own sites directly in F and
// T. It evaluates the bonds (i, j) whose first site i is its own (Model::bonds is sorted by i, i <
// j, so they form one contiguous range) and the repulsion pairs likewise (the broad phase returns
// them sorted by (i, j), VerletList::include_pairs keeps them so); the load on an end j owned by a
// later thread is kept in a small list (only bonds and pairs that straddle two ranges: O(sqrt N)
// with the Hilbert order of the sites) and added by j's owner after a barrier, lists in thread
// order. No per-thread copies of the force arrays; the summation order of every site is fixed by
// the thread count, so results are bitwise reproducible for a given thread count (and with the
// scalar kernel on one thread equal to a plain serial loop over the bonds, then the pairs; the
// vector kernel equals that to rounding). Bonds that break are reported in bond order.
//
// Self-avoidance (PRL: "elastic repulsion with range h between any two non-neighbouring
// lattice sites"): E = k/2 (r_c - r)^2 for r < r_c with r_c = min(h, |X_ref,i - X_ref,j|),
// so that non-bonded sites that are closer than h in the reference lattice are not pre-stressed;
// r_c = h for all sites that were farther apart (crack faces, folded layers). The two sites of
// a bond that broke while closer than r_c keep their distance at the break as r_c
// (Model::reduced_range), so that fracture never creates repulsion energy.

#include <Eigen/Core>
#include <vector>

#include "contact/broad_phase.hpp"
#include "lattice/model.hpp"

namespace tearlab::lattice {

struct ForceSummary {
  BondEnergy bond_energy;     ///< elastic energy of intact bonds (after plastic updates)
  double repulsion_energy = 0;
  double plastic_work = 0;    ///< released by return mappings in this evaluation
  double fracture_energy = 0; ///< elastic energy of the bonds that broke in this evaluation
  std::vector<int> broken;    ///< bonds that broke in this evaluation, ascending
  /// BondUpdate::last_load of every bond that broke or flowed in this evaluation, in bond order
  /// within each thread, threads in order; not in F, T (Dynamics::step adds it to the step's
  /// closing half-kick).
  struct LastLoad {
    int i = 0, j = 0;
    BondLoad load;
  };
  std::vector<LastLoad> last_loads;
  std::size_t vector_bonds = 0;  ///< bonds the vector kernel evaluated (the rest: bond_update())
};

/// Scratch buffers of the force evaluation (one per solver).
struct ForceWorkspace {
  /// Load on a site owned by another thread (see the file comment).
  struct RemoteLoad {
    int site = 0;
    Eigen::Vector3d f, tau;
  };
  std::vector<std::vector<RemoteLoad>> remote;  // per thread, kept between calls
  /// Bond journal (Dynamics::mark_bonds): while `journal_on`, a bond whose
  /// BondRecord::journal_mark differs from `journal_mark` is copied here, as it was, just before
  /// fracture or plastic flow first changes it, and takes the mark (marks only grow, from 1).
  /// Per thread, in bond order within each thread.
  struct JournalEntry {
    int bond = 0;
    BondRecord before;
    BondFrame frame_before;  ///< its directors, when before.frame >= 0
  };
  std::uint32_t journal_mark = 0;
  bool journal_on = false;
  std::vector<std::vector<JournalEntry>> journal;
  /// Directors of bonds that left the reference directors in this evaluation (appended to
  /// Model::bond_frames after the parallel loop, in thread order). Per thread.
  struct NewFrame {
    std::size_t bond = 0;
    BondFrame frame;
  };
  std::vector<std::vector<NewFrame>> new_frames;
  /// The bond kernel: false (default) the vector kernel of lattice/bond_block.hpp for the
  /// elastic bonds with reference directors and the scalar bond_update() for the rest; true the
  /// scalar bond_update() for every bond (the reference the vector kernel is tested against).
  bool scalar_kernel = false;
};

/// True when `bonds` is sorted by its first site (as build_model() makes it) with i < j for every
/// bond: the order compute_forces() relies on.
bool bonds_in_owner_order(const std::vector<BondRecord>& bonds);

/// Computes forces F and torques T (3 x N, overwritten) of all intact bonds at `time`,
/// applying plasticity and fracture to the bonds (Model::bonds is updated), plus the repulsion
/// of the listed `pairs` with stiffness k_rep and range h. `zeroed`: the caller has already set
/// F and T (3 x N) to zero in a pass of its own that read them (the drift pass of
/// Dynamics::step), so they are not zeroed again.
ForceSummary compute_forces(Model& m, double time, const std::vector<contact::IndexPair>& pairs,
                            double k_rep, ForceWorkspace& ws, Eigen::Matrix3Xd& F, Eigen::Matrix3Xd& T,
                            bool zeroed = false);

/// Elastic energy by mode of all intact bonds (no state change).
BondEnergy total_bond_energy(const Model& m);

}  // namespace tearlab::lattice
