#pragma once
// tearlab::fem — the discrete shell as plain data plus its bookkeeping: mesh, face topology
// (neighbours, opposite nodes, edge rules), supports, loads, per-face reference data and material
// state, deleted faces.
//
// DOFs: the current positions x of the nodes, 3 per node, node-major: x[3 i + c], c = 0, 1, 2.
// Supports (on node groups, i.e. named boundary curves of the mesh):
//   Pinned:       x_i = X_i (all three components);
//   Clamped:      pinned, and every boundary edge with both nodes in the group gets the Clamped rule
//                 with its face's reference normal (no rotation about the edge);
//   Symmetry:     the component along the plane normal p (a coordinate axis) is fixed and the
//                 group's boundary edges get the Symmetry rule with p;
//   Fix:          the components whose entry in `vec` is non-zero are fixed (e.g. a rigid diaphragm);
//   Displacement: x_i = X_i + lambda vec on the selected components, lambda the load factor;
//   Rotation:     the group's boundary edges get the Clamped rule with the reference normal rotated
//                 by lambda * angle about `vec` (a prescribed edge rotation; nodes stay free).
// Loads (dead, i.e. fixed direction, scaled by the load factor lambda):
//   PointForce:  `vec` [force] shared equally by the group's nodes;
//   EdgeForce:   `vec` [force/length] on the group's boundary edges, lumped half to each end node;
//   Pressure:    `value` [stress] on the reference normal of each face with all three nodes in the
//                group (every face when the group is empty or "all"), lumped a third per node;
//   BodyForce:   `vec` [force/volume] times thickness times area on those faces, a third per node;
//   EdgeMoment:  `value` m [moment/length = force] on the group's boundary edges, each about the
//                edge itself as it moves: in a step the potential -lambda m L_e theta_e(x), L_e the
//                reference edge length and theta_e the edge's rotation about its current tangent
//                (fem/shell_geometry.hpp edge_rotation_jet: positive m curls the edge towards the
//                side of the face normal), measured from the face normal committed at the last
//                step, projected normal to the edge's reference direction, and accumulated step by
//                step (MomentEdge). For an edge bent about itself (a strip rolled up) this is the
//                conservative end moment; where the edge also turns out of its line it follows the
//                edge (docs/fem.md gives the variants tried and why this one).
// Units: lengths [h], forces [E h^2].

#include <array>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fem/material.hpp"
#include "fem/shell_element.hpp"

namespace tearlab::fem {

struct ShellMesh {
  Eigen::Matrix3Xd X;                        ///< reference node positions, 3 x n
  std::vector<std::array<int, 3>> tris;      ///< faces (oriented consistently by ShellModel)
  std::map<std::string, std::vector<int>> groups;  ///< named node groups
};

enum class SupportKind { Pinned, Clamped, Symmetry, Fix, Displacement, Rotation };
struct Support {
  std::string group;
  SupportKind kind = SupportKind::Pinned;
  Eigen::Vector3d vec = Eigen::Vector3d::Zero();  ///< see the file comment
  double angle = 0.0;                              ///< Rotation: angle at lambda = 1 [rad]
  /// Displacement: which components are prescribed (the others stay free).
  std::array<bool, 3> components{true, true, true};
};

enum class LoadKind { PointForce, EdgeForce, Pressure, BodyForce, EdgeMoment };
struct Load {
  LoadKind kind = LoadKind::PointForce;
  std::string group;  ///< PointForce and EdgeForce
  Eigen::Vector3d vec = Eigen::Vector3d::Zero();
  double value = 0.0;
};

/// A boundary edge carrying an edge moment, with its committed rotation (plain data).
struct MomentEdge {
  int face = -1;
  std::array<int, 3> nodes{-1, -1, -1};  ///< (a, b, c) of edge_rotation_jet: the edge a -> b, c the third node
  double mL = 0.0;                       ///< moment per length times the reference edge length [E h^2 h]
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  ///< the reference edge tangent (X_b - X_a)/|..|
  Eigen::Vector3d n_c = Eigen::Vector3d::UnitZ();   ///< face normal at the last commit, projected normal to axis
  double theta_c = 0.0;                  ///< rotation committed so far [rad]
};

struct ShellParams {
  J2Material material;
  double thickness = 1.0;
  ThicknessRule rule = ThicknessRule::Simpson;
  int points = 5;
  /// Bending discretisation (fem/shell_geometry.hpp Bending; docs/fem.md compares them).
  Bending bending = Bending::MidEdgeAverage;
};

/// A face's energy without derivatives (any bending discretisation; ShellModel::face_value).
struct FaceValue {
  double U = 0.0, elastic = 0.0, dissipation = 0.0;
  Voigt eps_m = Voigt::Zero(), kappa = Voigt::Zero();
  std::vector<PointState> updated;  ///< with need_states
};

/// Per-face topology: across edge i (opposite local node i) lies face nb[i] (-1: none) whose
/// third node is opp[i].
struct FaceTopology {
  std::array<int, 3> nb{-1, -1, -1}, opp{-1, -1, -1};
};

class ShellModel {
 public:
  /// Builds the topology (orienting faces consistently, face by face across shared edges),
  /// classifies boundary edges from the supports and computes every face's reference data.
  /// Throws std::invalid_argument for an unknown group, a non-manifold edge (three faces) or a
  /// degenerate face.
  ShellModel(ShellMesh mesh, ShellParams params, std::vector<Support> supports, std::vector<Load> loads);

  int nodes() const { return static_cast<int>(mesh_.X.cols()); }
  int faces() const { return static_cast<int>(mesh_.tris.size()); }
  int dofs() const { return 3 * nodes(); }
  const ShellMesh& mesh() const { return mesh_; }
  const ShellParams& params() const { return params_; }
  const ThicknessQuadrature& quadrature() const { return quad_; }
  const std::vector<Support>& supports() const { return supports_; }

  bool alive(int f) const { return alive_[f] != 0; }
  int alive_faces() const;
  const std::array<int, 3>& face(int f) const { return mesh_.tris[f]; }
  /// Centroid of face f in the reference configuration [length] (crack_path.csv rows).
  Eigen::Vector3d reference_centroid(int f) const {
    const auto& t = mesh_.tris[static_cast<std::size_t>(f)];
    return (mesh_.X.col(t[0]) + mesh_.X.col(t[1]) + mesh_.X.col(t[2])) / 3.0;
  }
  const FaceTopology& topology(int f) const { return topo_[f]; }
  const FaceReference& reference(int f) const { return ref_[f]; }
  const std::vector<PointState>& state(int f) const { return state_[f]; }
  std::vector<PointState>& state(int f) { return state_[f]; }

  /// Edge rules of face f at load factor lambda (Rotation supports rotate their clamp normal).
  std::array<EdgeBC, 3> edge_bc(int f, double lambda) const;
  /// Whether an edge of face f is clamped to a prescribed rotation (its energy depends on lambda
  /// at fixed positions: the support works on it).
  bool has_rotation_edge(int f) const {
    const auto& r = rotation_support_[static_cast<std::size_t>(f)];
    return r[0] >= 0 || r[1] >= 0 || r[2] >= 0;
  }
  /// Whether the faces read the 12-node shared-gradient stencil (Bending::SharedGradient) instead
  /// of the 6-node one.
  bool wide() const { return params_.bending == Bending::SharedGradient; }
  /// Shared-gradient faces: the 12 stencil slots (-1 unused), their positions and the weights.
  const std::array<int, kWideNodes>& wide_nodes(int f) const { return wide_nodes_[static_cast<std::size_t>(f)]; }
  WidePositions gather_wide(int f, const Eigen::VectorXd& x) const;
  const WideWeights& wide_weights(int f) const { return wide_W_[static_cast<std::size_t>(f)]; }
  /// Energy, strains and (need_states) updated point states of face f at x and load factor lambda,
  /// with `material` (the model's or, e.g., an elastic copy), whatever the stencil.
  FaceValue face_value(int f, const Eigen::VectorXd& x, double lambda, const J2Material& material,
                       bool need_states = false) const;
  /// Global node index of the 6 stencil slots (-1 for unused q slots).
  std::array<int, 6> stencil_nodes(int f) const;
  /// Stencil positions gathered from x (unused slots: copies of v0).
  StencilPositions gather(int f, const Eigen::VectorXd& x) const;

  /// Constrained DOFs (support conditions, orphan nodes) and their values at load factor lambda;
  /// `current` supplies the positions at which orphan nodes are frozen.
  std::vector<char> constrained_mask() const;
  void apply_dirichlet(double lambda, Eigen::VectorXd& x) const;
  /// Reference positions as a DOF vector (kept, not rebuilt per call: reference data of every face
  /// and the load potential read it).
  const Eigen::VectorXd& reference_positions() const { return X_ref_; }

  /// External dead load vector at lambda = 1 [force], size dofs().
  const Eigen::VectorXd& load_vector() const { return f_ext_; }

  /// Edges loaded by edge moments (empty without EdgeMoment loads); those of deleted faces carry
  /// nothing.
  const std::vector<MomentEdge>& moment_edges() const { return moment_edges_; }
  /// Positions of moment edge k's nodes (a, b, c) gathered from x.
  std::array<Eigen::Vector3d, 3> moment_edge_positions(int k, const Eigen::VectorXd& x) const;
  /// sum over alive moment edges of mL (theta(x) - theta_c): the work of the edge moments at
  /// lambda = 1 from the committed state to x [E h^3].
  double moment_work_increment(const Eigen::VectorXd& x) const;
  /// Commits the edges' rotations at the converged positions x: theta_c = theta(x), n_c = n(x)
  /// projected normal to the axis and normalised (kept where n has turned into the axis).
  void commit_moment_edges(const Eigen::VectorXd& x);
  /// A force scale of the edge moments at lambda = 1 [force]: the couple mL / (face size) of each
  /// edge, root-sum-square (the Newton tolerance of a problem loaded by moments only).
  double moment_force_scale() const;

  /// Deletes face f: neighbours across its edges get the Free rule and new reference data, nodes
  /// left without a face are frozen at their position in x. Returns false if f was already gone.
  bool delete_face(int f, const Eigen::VectorXd& x);
  /// Nodes that belong to no alive face.
  const std::vector<char>& orphan() const { return orphan_; }
  Eigen::VectorXd frozen_positions() const { return frozen_; }

  /// Lumped nodal mass rho h A/3 per face [mass].
  Eigen::VectorXd lumped_mass(double density) const;

  /// The part of the model that a run changes, as plain data (checkpoint/restart,
  /// fem/checkpoint.hpp): alive flag per face, the positions at which orphan nodes were frozen
  /// (3 x nodes, node-major; reference positions elsewhere), the committed plastic state of every
  /// thickness point (face-major: points[f * quadrature().z.size() + k]). The committed rotations
  /// of moment edges are not part of it: edge moments load shell problems only ([shell]), which
  /// are not checkpointed.
  struct RunState {
    std::vector<char> alive;
    Eigen::VectorXd frozen;
    std::vector<PointState> points;
  };
  RunState run_state() const;
  /// Restores a RunState into a model built from the same mesh, parameters and supports that has
  /// not deleted any face yet: deletes the faces marked dead (topology, edge rules and reference
  /// data depend on the set of alive faces only, not on the order of deletion), then sets the
  /// frozen positions and the point states. Throws std::invalid_argument on a size mismatch or
  /// when this model has deleted faces already.
  void restore_run_state(const RunState& s);

 private:
  void build_topology();
  void classify_edges();
  void rebuild_reference(int f);
  void build_wide_stencil(int f);
  std::vector<int> group_nodes(const std::string& g) const;
  /// Boundary edges (face f, edge i opposite its node i) with both nodes in group g, face order.
  std::vector<std::pair<int, int>> group_boundary_edges(const std::string& g) const;

  ShellMesh mesh_;
  Eigen::VectorXd X_ref_;  // mesh_.X as a DOF vector
  ShellParams params_;
  ThicknessQuadrature quad_;
  std::vector<Support> supports_;
  std::vector<Load> loads_;
  std::vector<FaceTopology> topo_;
  std::vector<std::array<EdgeBC, 3>> bc_ref_;           // edge rules at lambda = 0
  std::vector<std::array<int, 3>> rotation_support_;    // per edge: index of its Rotation support, -1
  std::vector<FaceReference> ref_;
  std::vector<std::array<int, kWideNodes>> wide_nodes_;  // shared-gradient stencils (wide() only)
  std::vector<WideWeights> wide_W_;
  std::vector<std::vector<PointState>> state_;
  std::vector<char> alive_, orphan_;
  std::vector<int> node_faces_;  // alive faces per node
  Eigen::VectorXd frozen_;
  std::vector<char> fixed_mask_;  // from supports
  Eigen::VectorXd fixed_value0_, fixed_dir_;  // x = value0 + lambda dir on fixed DOFs
  Eigen::VectorXd f_ext_;
  std::vector<MomentEdge> moment_edges_;
};

}  // namespace tearlab::fem
