#pragma once
// tearlab::fem — self-contact of the shell: the lattice's self-avoidance ("elastic repulsion with
// range h between any two non-neighbouring lattice sites", Tallinen & Mahadevan, PRL 107, 245502
// (2011)) between the shell's nodes.
//
//   U_sc(x) = sum over node pairs (i, j) with r = |x_i - x_j| < r_c of k/2 (r_c - r)^2
//                                                    (contact/pair_repulsion.hpp)
//           + sum over nodes p and edges (a, b), p not on the edge, of w(s) k/2 (r_c - d)^2,
//             d the distance of p from the edge's line, s its position along the edge, w a
//             weight that fades the term out towards the edge's ends, where the pair terms of
//             a and b take over              (contact/point_edge_repulsion.hpp)
//
// Excluded: a pair or a node-edge term that holds energy in the reference configuration (two nodes
// closer than r_c, a node within r_c of an edge's line inside its span; so that the sheet at rest
// holds none) or at an infinitesimal distance from it (a node within r_c of an edge's end, whose
// pair with that end is excluded: there w(s) hands the term over to no pair term, and the term
// has no energy at rest but a stiffness; the two sides of a slit of zero width are such nodes and
// edges, each node at rest on its twin, an end of the other side's edges), any term with a node
// left without a face (an orphan, ShellModel::orphan()), and edges of no alive face. Two nodes of one face are not excluded: a face of size 2 h stands for
// several lattice sites that repel each other, and its nodes meeting is the face crushed.
//
// Why the FEM needs it: nothing else keeps the shell from passing through itself or from crushing
// a face. Measured on the plastic blade over a substrate (docs/fem.md): the blade pushes the nodes
// of the notch's edge in the plane onto the next row until a face's three nodes lie on one line
// (a perfectly plastic membrane of constant thickness flows at constant force, so nothing stops
// it); the degenerate faces' normals are then undefined (n_a . n_b = -0.996 between two of them)
// and Newton fails. The pair terms hold the nodes r_c apart, the node-edge terms hold a node off
// its face's opposite edge, and, on meshes of elements up to 2 r_c, the node-edge terms cover a
// face's interior (a point inside an equilateral face of side 2 r_c lies within 0.58 r_c of an
// edge): a layer cannot pass through another.
//
// Stiffness (scenario_run.cpp): the lattice's solver.lattice.repulsion_stiffness x E h per pair of
// sites of area h^2, scaled like the tool's penalty by solver.fem.contact_scale x (mean nodal
// area / h^2); range r_c = h.
//
// In the implicit step the list of terms is fixed during a Newton solve (SelfContactForm): those
// within r_c + skin at the committed state. ShellSolver checks at the converged state that no term
// within r_c is missing from the list and re-solves with it when one is (shell_solver.cpp).

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "contact/broad_phase.hpp"
#include "fem/forms.hpp"
#include "fem/shell_model.hpp"

namespace tearlab::fem {

struct SelfContactParams {
  double range = 0;      ///< r_c [length]; 0: no self-contact
  double stiffness = 0;  ///< k per node pair [force/length]
  double skin = 0;       ///< the Newton solve's list holds the pairs within r_c + skin [length]
  bool enabled() const { return range > 0 && stiffness > 0; }
};

/// The terms of U_sc: node pairs (i < j) and node-edge triples (p, a, b), a < b; both sorted.
struct SelfContactList {
  std::vector<contact::IndexPair> pairs;
  std::vector<std::array<int, 3>> edges;
  bool empty() const { return pairs.empty() && edges.empty(); }
  /// Every term of `o` is in this list.
  bool includes(const SelfContactList& o) const;
  /// This list joined with `o` (sorted, unique).
  void merge(const SelfContactList& o);
  /// The node pairs the terms couple, for the matrix pattern (PetscNewton::set_extra_couplings).
  std::vector<std::pair<int, int>> couplings() const;
};

/// The exclusions of a model and the search for the terms (see the file comment).
class SelfContact {
 public:
  /// Throws std::invalid_argument for a negative range, stiffness or skin.
  SelfContact(const ShellModel& model, SelfContactParams params);
  const SelfContactParams& params() const { return p_; }
  /// The terms closer than `cutoff` at x (DOF vector, node-major), not excluded: node pairs within
  /// `cutoff`, node-edge terms with the node within `cutoff` of the edge's line inside its span.
  SelfContactList list(const Eigen::VectorXd& x, double cutoff) const;
  /// U_sc(x) over every term within r_c (a search of its own).
  double energy(const Eigen::VectorXd& x) const;
  /// Adds dU_sc/dx over every term within r_c to g.
  void add_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const;
  /// Node pairs and node-edge terms excluded at rest.
  std::int64_t excluded_pairs() const { return excl_.num_pairs(); }
  std::size_t excluded_edge_terms() const { return excl_edges_.size(); }

 private:
  SelfContactList search(const Eigen::VectorXd& x, double cutoff, bool exclude) const;
  const ShellModel& m_;
  SelfContactParams p_;
  std::vector<std::array<int, 2>> edges_;          // unique edges (a < b) of all faces
  std::vector<std::array<int, 3>> face_edges_;     // edge ids of each face
  contact::ExclusionList excl_;                    // node pairs with energy at rest
  std::vector<std::uint64_t> excl_edges_;          // node-edge terms with energy at rest, p * E + e, sorted
  mutable contact::PairFinder finder_;
};

/// U_sc over a fixed list of terms, as a Form of the implicit step.
class SelfContactForm : public Form {
 public:
  /// psd = false: the exact Hessians (indefinite across the lines of centres); true: their PSD
  /// projections (the projected retry of ShellSolver). The list is referenced, not copied.
  SelfContactForm(const SelfContactList& list, SelfContactParams params, Partition part, bool psd = false)
      : list_(list), p_(params), part_(part), psd_(psd) {}
  void set_psd(bool psd) { psd_ = psd; }
  std::string name() const override { return "self_contact"; }
  double value(const Eigen::VectorXd& x) const override;
  void add_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const override;
  void add_hessian(const Eigen::VectorXd& x, HessianSink& sink) const override;

 private:
  const SelfContactList& list_;
  SelfContactParams p_;
  Partition part_;
  bool psd_ = false;
};

}  // namespace tearlab::fem
