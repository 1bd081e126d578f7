#pragma once
// tearlab::fem — the implicit step as the minimisation of a total potential, written as a sum of
// Forms (each with value, gradient and Hessian over the DOF vector x of current positions):
//
//   Pi(x) = U_shell(x) - lambda f_ext^T x - lambda sum_e m L_e theta_e(x)
//           + sum_obstacles [ U_contact(x) + D_friction(x) ] + 1/2 sum_i k_i |x_i - xhat_i|^2
//
//   ShellForm:      sum over alive faces of fem/shell_element.hpp (membrane + bending, elastic or
//                   the J2 incremental potential from the committed layer states);
//   LoadForm:       dead loads of fem/shell_model.hpp scaled by the load factor, and the edge
//                   moments' -lambda sum_e m L_e theta_e(x);
//   ContactForm:    contact/penalty_potential.hpp per node against one rigid obstacle (a tool at
//                   its end-of-step position or the substrate), contact offset delta = h/2, plus the
//                   lagged friction potential of contact/friction_potential.hpp;
//   NodalSpringForm: 1/2 k_i |x_i - xhat_i|^2: the implicit Newmark inertia term
//                   (k_i = m_i/(beta dt^2), xhat the predictor) or the quasi-static regularisation
//                   (k_i = k_reg, xhat = the last converged positions), which keeps detached
//                   fragments and rigid-body modes of unsupported sheets non-singular.
// Work split: each form evaluates only its share of faces/nodes (Partition), so that on several MPI
// ranks the sums over ranks give the whole; the PETSc layer (fem/petsc_newton.hpp) reduces them.
// Sums over faces are accumulated in face order in blocks, so results do not depend on the OpenMP
// thread count's scheduling (deterministic for a given thread count and rank count).
// Sign: gradient = dPi/dx = minus the force on the nodes.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "contact/friction_potential.hpp"
#include "contact/tool.hpp"
#include "fem/shell_model.hpp"

namespace tearlab::fem {

struct Partition {
  int rank = 0, size = 1;
  /// [lo, hi) of n items for this rank (contiguous blocks).
  std::pair<int, int> range(int n) const {
    const long lo = static_cast<long>(n) * rank / size, hi = static_cast<long>(n) * (rank + 1) / size;
    return {static_cast<int>(lo), static_cast<int>(hi)};
  }
};

/// Receives dense symmetric blocks of the Hessian. dofs[k] < 0: skip that row and column.
class HessianSink {
 public:
  virtual ~HessianSink() = default;
  /// block: n x n, column-major (Eigen's default), symmetric.
  virtual void add(const int* dofs, int n, const double* block) = 0;
};

/// What changes from step to step.
struct StepContext {
  double lambda = 0.0;  ///< load factor
};

class Form {
 public:
  virtual ~Form() = default;
  virtual std::string name() const = 0;
  /// This rank's share of the value.
  virtual double value(const Eigen::VectorXd& x) const = 0;
  /// Adds this rank's share of the gradient into g (size dofs).
  virtual void add_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const = 0;
  virtual void add_hessian(const Eigen::VectorXd& x, HessianSink& sink) const = 0;
};

class ShellForm : public Form {
 public:
  /// psd: project each face's 18 x 18 Hessian onto the PSD cone (eigenvalues clamped at 0) — the
  /// projected Newton of IPC — so that the Newton direction is a descent direction of Pi where the
  /// exact Hessian is indefinite (buckling, wrinkling ahead of a tool); quadratic convergence is lost
  /// there, which is why it is the fallback and not the default.
  ShellForm(const ShellModel& model, const StepContext& ctx, Partition part, bool psd = false)
      : m_(model), ctx_(ctx), part_(part), psd_(psd) {}
  /// Switches the projection for the next Hessian (the hybrid strategy of ShellSolver: projected
  /// far from the solution, exact near it).
  void set_psd(bool psd) { psd_ = psd; }
  std::string name() const override { return "shell"; }
  double value(const Eigen::VectorXd& x) const override;
  void add_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const override;
  void add_hessian(const Eigen::VectorXd& x, HessianSink& sink) const override;

 private:
  const ShellModel& m_;
  const StepContext& ctx_;
  Partition part_;
  bool psd_ = false;
};

class LoadForm : public Form {
 public:
  LoadForm(const ShellModel& model, const StepContext& ctx, Partition part) : m_(model), ctx_(ctx), part_(part) {}
  std::string name() const override { return "load"; }
  double value(const Eigen::VectorXd& x) const override;
  void add_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const override;
  /// Zero for the dead loads; the edge moments' -lambda mL d2theta/dx2 (9 x 9 per edge).
  void add_hessian(const Eigen::VectorXd& x, HessianSink& sink) const override;

 private:
  const ShellModel& m_;
  const StepContext& ctx_;
  Partition part_;
};

/// One rigid obstacle in contact with every node.
struct Obstacle {
  std::string name;                 ///< "tool", "substrate"
  contact::Tool tool;
  Eigen::Vector3d position;         ///< end-of-step reference point of the obstacle
  double kappa = 1.0;               ///< penalty stiffness [force/length]
  double delta = 0.5;               ///< contact offset [length]
  double mu = 0.0;                  ///< Coulomb friction coefficient
  double eps = 1e-3;                ///< friction mollifier length [length]
  std::vector<contact::FrictionLag> lag;  ///< per node (empty: no friction); normal_force 0 = none
};

/// A quadratic term a.d + 1/2 d^T H d in one node's displacement d, added to the Newton model of a
/// step (ContactForm::lookahead).
struct NodeModelTerm {
  int node = -1;
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
};

class ContactForm : public Form {
 public:
  /// psd = false: the exact penalty Hessian, with the tool's curvature term (indefinite across the
  /// normal on a convex tool); psd = true: its Gauss–Newton part k n n^T, a descent direction (the
  /// projected retry). The Gauss–Newton Hessian alone stalls Newton where nodes slide pressed hard
  /// against the cylinder (measured: the full-size tearing run, |F| creeping at 1 % per iteration
  /// from 4e-2 at any increment where the tool reaches the notch tip; the exact one passes).
  ContactForm(const ShellModel& model, const Obstacle& ob, Partition part, bool psd = false)
      : m_(model), ob_(ob), part_(part), psd_(psd) {}
  void set_psd(bool psd) { psd_ = psd; }
  std::string name() const override { return ob_.name; }
  double value(const Eigen::VectorXd& x) const override;
  void add_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const override;
  void add_hessian(const Eigen::VectorXd& x, HessianSink& sink) const override;
  /// Penalty (normal) part only, and friction part only, over ALL nodes (for bookkeeping).
  double penalty_energy(const Eigen::VectorXd& x) const;
  double friction_energy(const Eigen::VectorXd& x) const;
  /// Total force of the sheet on the obstacle, sum over ALL nodes of dE/dx [force].
  Eigen::Vector3d force_on_obstacle(const Eigen::VectorXd& x) const;
  /// Contact look-ahead (the rank's share of nodes): for every node out of contact at x
  /// (phi >= delta) that the step s takes into it (phi(x + s) < delta), the penalty as if it
  /// were in contact, linearised at x: E(d) = kappa/2 (delta - phi - g.d)^2, i.e.
  /// a = kappa (phi - delta) g, H = kappa g g^T (g = grad phi at x). The Newton model at x leaves
  /// such a node out (its penalty is zero there, with its derivatives), so the full step drives it
  /// into the tool; adding the term gives the piecewise-quadratic model's active set
  /// (PetscNewton's look-ahead, fem/petsc_newton.hpp). Appends to out.
  void lookahead(const Eigen::VectorXd& x, const Eigen::VectorXd& s, std::vector<NodeModelTerm>& out) const;

 private:
  const ShellModel& m_;
  const Obstacle& ob_;
  Partition part_;
  bool psd_ = false;
};

class NodalSpringForm : public Form {
 public:
  /// k: per node [force/length] (size nodes), target xhat (size dofs); both referenced, not copied.
  NodalSpringForm(std::string name, const Eigen::VectorXd& k, const Eigen::VectorXd& xhat, Partition part)
      : name_(std::move(name)), k_(k), xhat_(xhat), part_(part) {}
  std::string name() const override { return name_; }
  double value(const Eigen::VectorXd& x) const override;
  void add_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const override;
  void add_hessian(const Eigen::VectorXd& x, HessianSink& sink) const override;

 private:
  std::string name_;
  const Eigen::VectorXd& k_;
  const Eigen::VectorXd& xhat_;
  Partition part_;
};

/// The node-to-node sparsity of the forms: each face's stencil nodes couple (all faces, alive or
/// not, so that the pattern survives deletion), each node couples to itself.
std::vector<std::vector<int>> node_adjacency(const ShellModel& model);

}  // namespace tearlab::fem
