#pragma once
// Bulk force evaluation of the lattice: every intact bond (beam_bond.hpp: the same
// bond_update() that tests call for a single bond) and the self-avoidance repulsion between
// non-bonded sites.
//
// Threading and determinism: bonds (and repulsion pairs) are split into T contiguous static
// chunks; thread t accumulates into its own force/torque buffer, the buffers are summed in
// thread order. Results are therefore bitwise reproducible for a given thread count.
// Bonds that break are collected per chunk and reported in bond order.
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
};

/// Scratch buffers of the force evaluation (one per solver).
struct ForceWorkspace {
  std::vector<Eigen::Matrix3Xd> F, T;  // per thread
};

/// Computes forces F and torques T (3 x N, overwritten) of all intact bonds at `time`,
/// applying plasticity and fracture to the bonds (Model::bonds is updated), plus the repulsion
/// of the listed `pairs` with stiffness k_rep and range h.
ForceSummary compute_forces(Model& m, double time, const std::vector<contact::IndexPair>& pairs,
                            double k_rep, ForceWorkspace& ws, Eigen::Matrix3Xd& F, Eigen::Matrix3Xd& T);

/// Elastic energy by mode of all intact bonds (no state change).
BondEnergy total_bond_energy(const Model& m);

}  // namespace tearlab::lattice
