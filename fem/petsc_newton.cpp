#include "fem/petsc_newton.hpp"

#include <petscsnes.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>

namespace tearlab::fem {

namespace {

void check(PetscErrorCode ierr, const char* what) {
  if (ierr != 0) throw std::runtime_error(std::string("PETSc error in ") + what + " (code " + std::to_string(ierr) + ")");
}

std::string fmt_residual(double f, double f0, double step) {
  char buf[160];
  std::snprintf(buf, sizeof buf, " at |F| = %.3g of %.3g after a step of %.3g (a stalled line search)", f, f0, step);
  return buf;
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

struct PetscNewton::Impl {
  bool line_search_named = false;  ///< the options database names one: set_line_search keeps it
  bool iterative = false;          ///< GMRES + ILU(1) set by the constructor (LinearSolver::IluGmres)
  int linear_fallbacks = 0;        ///< solves redone with LU
  bool lookahead = false;          ///< NewtonOptions::contact_lookahead (serial runs)
  int lookahead_max = 3;           ///< NewtonOptions::lookahead_max_solves
  long lookahead_solves_all = 0, lookahead_directions_all = 0;  ///< over every solve of this object
  Vec yall = nullptr, rhs = nullptr, ynew = nullptr;  // the look-ahead's work vectors
  Eigen::VectorXd ye;

  // The two linear solvers of NewtonOptions::linear, set on the SNES's KSP.
  void set_lu() {
    KSP ksp = nullptr;
    PC pc = nullptr;
    check(SNESGetKSP(snes, &ksp), "SNESGetKSP");
    check(KSPSetType(ksp, KSPPREONLY), "KSPSetType");
    check(KSPGetPC(ksp, &pc), "KSPGetPC");
    check(PCSetType(pc, PCLU), "PCSetType");
    check(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS), "PCFactorSetMatSolverType");
  }
  void set_ilu_gmres() {
    KSP ksp = nullptr;
    PC pc = nullptr;
    check(SNESGetKSP(snes, &ksp), "SNESGetKSP");
    check(KSPSetType(ksp, KSPGMRES), "KSPSetType");
    // right preconditioning: the tolerance is on the true residual |J p + F| (left preconditioning
    // tests the ILU-preconditioned one, which can be small while the direction is poor)
    check(KSPSetPCSide(ksp, PC_RIGHT), "KSPSetPCSide");
    check(KSPSetTolerances(ksp, 1e-6, PETSC_DEFAULT, PETSC_DEFAULT, 200), "KSPSetTolerances");
    check(KSPGetPC(ksp, &pc), "KSPGetPC");
    check(PCSetType(pc, PCILU), "PCSetType");
    check(PCFactorSetMatSolverType(pc, MATSOLVERPETSC), "PCFactorSetMatSolverType");
    check(PCFactorSetLevels(pc, 1), "PCFactorSetLevels");
  }
  // NewtonOptions::lu_scaling through the options database, which PETSc's MUMPS interface reads
  // for the factor (set here, before SNESSetFromOptions); `scaling_entries_ours`: the entries
  // that are this class's, not the user's (process-wide, as the database is)
  bool lu_scaled = true;
  static inline std::set<std::string> scaling_entries_ours;
  void set_lu_scaling(const NewtonOptions& opt) {
    const std::string key = "-" + opt.prefix + "mat_mumps_icntl_8";
    const bool ours = scaling_entries_ours.count(key) > 0;
    PetscBool named = PETSC_FALSE;
    check(PetscOptionsHasName(nullptr, nullptr, key.c_str(), &named), "PetscOptionsHasName");
    if (named && !ours) {  // the user's entry
      PetscInt v = 77;
      PetscBool set = PETSC_FALSE;
      check(PetscOptionsGetInt(nullptr, nullptr, key.c_str(), &v, &set), "PetscOptionsGetInt");
      lu_scaled = !(set && v == 0);
      return;
    }
    if (!opt.lu_scaling) {
      check(PetscOptionsSetValue(nullptr, key.c_str(), "0"), "PetscOptionsSetValue");
      scaling_entries_ours.insert(key);
    } else if (ours) {
      check(PetscOptionsClearValue(nullptr, key.c_str()), "PetscOptionsClearValue");
      scaling_entries_ours.erase(key);
    }
    lu_scaled = opt.lu_scaling;
  }
  MPI_Comm comm = PETSC_COMM_SELF;
  int rank = 0, size = 1, n = 0;
  std::vector<int> owned_lo_hi{0, 0};
  Vec x = nullptr, r = nullptr, xall = nullptr;
  VecScatter scatter = nullptr;
  Mat J = nullptr;
  SNES snes = nullptr;
  NonlinearProblem* problem = nullptr;
  double fnorm0 = 0;
  Eigen::VectorXd xe, ge, x_target;
  std::vector<PetscInt> all_idx;
  NewtonReport* report = nullptr;
  // Serial runs: the matrix's CSR pattern, fixed at the first solve from the node adjacency (the
  // row of a free DOF of node v holds the columns 3w..3w+2 of every w in adj(v), sorted; the row of
  // a DOF constrained then only its diagonal: the pattern MatSetValues left after the first
  // assembly, so the factorisation is the same), so that the Hessian's blocks are added straight
  // into the value array at known offsets instead of through MatSetValues' search of each entry's
  // column (a third of the run time of a shell problem, profiled).
  std::vector<PetscInt> row_ptr;
  std::vector<int> node_ptr, node_nbr;
  std::vector<char> full_row;  // the row holds the node adjacency's columns (else its diagonal only)
  // CsrSink's memo: the k-th whole-node block of the last assembly, its first DOFs per node (-1:
  // none) and its node pairs' offsets in their rows; emptied with the pattern
  struct BlockMemo {
    std::vector<int> nodes;
    std::vector<PetscInt> off;
  };
  std::vector<BlockMemo> memo;

  void build_pattern(const std::vector<char>& mask) {
    memo.clear();
    std::vector<PetscInt> cols;
    row_ptr.assign(static_cast<std::size_t>(n) + 1, 0);
    full_row.assign(static_cast<std::size_t>(n), 0);
    for (int row = 0; row < n; ++row) {
      const int v = row / 3;
      if (mask[row]) {
        cols.push_back(row);
      } else {
        full_row[row] = 1;
        for (int k = node_ptr[v]; k < node_ptr[v + 1]; ++k)
          for (int b = 0; b < 3; ++b) cols.push_back(3 * node_nbr[k] + b);
      }
      row_ptr[row + 1] = static_cast<PetscInt>(cols.size());
    }
    check(MatSeqAIJSetPreallocationCSR(J, row_ptr.data(), cols.data(), nullptr), "MatSeqAIJSetPreallocationCSR");
    check(MatSetOption(J, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE), "MatSetOption");
  }

  // The matrix for the node adjacency `adj` (sorted rows holding the node itself): serial, an
  // empty SEQAIJ whose CSR pattern build_pattern() sets at the next solve; on several ranks, AIJ
  // preallocated from adj. Replaces an earlier matrix (and hands the new one to SNES).
  int nodes = 0;
  std::vector<std::vector<int>> base_adj, adj;
  std::vector<std::pair<int, int>> extra;  // couplings beyond base_adj (set_extra_couplings)
  void create_matrix() {
    if (J != nullptr) MatDestroy(&J);
    memo.clear();
    row_ptr.clear();
    node_ptr.clear();
    node_nbr.clear();
    const Partition part{rank, size};
    const auto [vlo, vhi] = part.range(nodes);
    const int nloc = 3 * (vhi - vlo);
    const int rlo = 3 * vlo, rhi = 3 * vhi;
    if (size == 1) {
      node_ptr.assign(static_cast<std::size_t>(nodes) + 1, 0);
      for (int v = 0; v < nodes; ++v) {
        if (!std::is_sorted(adj[v].begin(), adj[v].end()) ||
            std::adjacent_find(adj[v].begin(), adj[v].end()) != adj[v].end() ||
            !std::binary_search(adj[v].begin(), adj[v].end(), v))
          throw std::invalid_argument("PetscNewton: node adjacency must be sorted, unique and hold the node itself");
        node_ptr[v + 1] = node_ptr[v] + static_cast<int>(adj[v].size());
        node_nbr.insert(node_nbr.end(), adj[v].begin(), adj[v].end());
      }
      check(MatCreate(comm, &J), "MatCreate");
      check(MatSetSizes(J, n, n, n, n), "MatSetSizes");
      check(MatSetType(J, MATSEQAIJ), "MatSetType");  // pattern at the next solve (build_pattern)
    } else {
      std::vector<PetscInt> d_nnz(static_cast<std::size_t>(nloc)), o_nnz(static_cast<std::size_t>(nloc));
      for (int v = vlo; v < vhi; ++v) {
        int d = 0, o = 0;
        for (int w : adj[v]) {
          if (3 * w >= rlo && 3 * w < rhi)
            d += 3;
          else
            o += 3;
        }
        for (int c = 0; c < 3; ++c) {
          d_nnz[3 * (v - vlo) + c] = d;
          o_nnz[3 * (v - vlo) + c] = o;
        }
      }
      check(MatCreateAIJ(comm, nloc, nloc, n, n, 0, d_nnz.data(), 0, o_nnz.data(), &J), "MatCreateAIJ");
      check(MatSetOption(J, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE), "MatSetOption");
    }
    if (snes != nullptr) check(SNESSetJacobian(snes, J, J, Impl::jacobian, this), "SNESSetJacobian");
  }

  // x (PETSc) -> xe (full, every rank)
  void gather(Vec X) {
    check(VecScatterBegin(scatter, X, xall, INSERT_VALUES, SCATTER_FORWARD), "VecScatterBegin");
    check(VecScatterEnd(scatter, X, xall, INSERT_VALUES, SCATTER_FORWARD), "VecScatterEnd");
    const PetscScalar* a = nullptr;
    check(VecGetArrayRead(xall, &a), "VecGetArrayRead");
    for (int i = 0; i < n; ++i) xe[i] = a[i];
    check(VecRestoreArrayRead(xall, &a), "VecRestoreArrayRead");
  }

  static PetscErrorCode objective(SNES, Vec X, PetscReal* f, void* ctx) {
    auto* self = static_cast<Impl*>(ctx);
    try {
      self->gather(X);
      double e = self->problem->energy(self->xe);
      double tot = 0;
      MPI_Allreduce(&e, &tot, 1, MPI_DOUBLE, MPI_SUM, self->comm);
      *f = std::isfinite(tot) ? tot : std::numeric_limits<double>::infinity();
    } catch (const std::exception&) {
      *f = std::numeric_limits<double>::infinity();
    }
    return 0;
  }

  static PetscErrorCode function(SNES snes, Vec X, Vec F, void* ctx) {
    auto* self = static_cast<Impl*>(ctx);
    const double t0 = now_s();
    bool ok = true;
    try {
      self->gather(X);
      self->ge.setZero();
      self->problem->gradient(self->xe, self->ge);
      // constrained rows: F_c = x_c - (prescribed value), the value the solve started from
      const auto& mask = self->problem->constrained();
      for (int i = 0; i < self->n; ++i)
        if (mask[i]) self->ge[i] = self->xe[i] - self->x_target[i];
      ok = self->ge.allFinite();
    } catch (const std::exception&) {
      ok = false;
    }
    int bad = ok ? 0 : 1, anybad = 0;
    MPI_Allreduce(&bad, &anybad, 1, MPI_INT, MPI_MAX, self->comm);
    PetscCall(VecSet(F, 0.0));
    if (anybad) {
      PetscCall(SNESSetFunctionDomainError(snes));
    } else {
      PetscCall(VecSetValues(F, self->n, self->all_idx.data(), self->ge.data(), ADD_VALUES));
    }
    PetscCall(VecAssemblyBegin(F));
    PetscCall(VecAssemblyEnd(F));
    self->report->assembly_s += now_s() - t0;
    return 0;
  }

  class MatSink : public HessianSink {
   public:
    MatSink(Mat A, const std::vector<char>& mask) : A_(A), mask_(mask) {}
    // Rows of constrained DOFs are dropped (they become identity rows); their columns are kept, so
    // that J is the exact derivative of F (-snes_test_jacobian) and the Newton update of a
    // constrained DOF is -F_c = 0.
    void add(const int* dofs, int n, const double* block) override {
      rows_.resize(static_cast<std::size_t>(n));
      cols_.resize(static_cast<std::size_t>(n));
      for (int k = 0; k < n; ++k) {
        cols_[k] = dofs[k];
        rows_[k] = (dofs[k] >= 0 && !mask_[dofs[k]]) ? dofs[k] : -1;
      }
      // symmetric block: column-major storage equals row-major storage
      check(MatSetValues(A_, n, rows_.data(), n, cols_.data(), block, ADD_VALUES), "MatSetValues");
    }

   private:
    Mat A_;
    const std::vector<char>& mask_;
    std::vector<PetscInt> rows_, cols_;
  };

  // The serial sink: the same sums as MatSink (each entry added in the same order, so the matrix is
  // bitwise the same), written into the CSR value array of the pattern fixed at the first solve. A
  // block made of whole nodes (DOFs 3w, 3w+1, 3w+2 or -1 in each slot of three, as every form
  // writes) costs one search per node pair; any other block one per entry.
  class CsrSink : public HessianSink {
   public:
    CsrSink(Impl& m, double* val, const std::vector<char>& mask) : m_(m), val_(val), mask_(mask) {}
    void add(const int* dofs, int n, const double* block) override {
      if (n % 3 == 0 && whole_nodes(dofs, n)) {
        const PetscInt* off = node_pair_offsets(dofs, n);
        const int nn = n / 3;
        for (int i = 0; i < n; i += 3) {
          if (dofs[i] < 0) continue;
          for (int j = 0; j < n; j += 3) {
            if (dofs[j] < 0) continue;
            const PetscInt p = off[(i / 3) * nn + j / 3];
            for (int a = 0; a < 3; ++a) {
              const int r = dofs[i] + a;
              if (mask_[r]) continue;
              if (!m_.full_row[r]) throw_unconstrained(r);
              double* dst = val_ + m_.row_ptr[r] + p;
              const double* src = block + static_cast<std::ptrdiff_t>(i + a) * n + j;
              dst[0] += src[0];
              dst[1] += src[1];
              dst[2] += src[2];
            }
          }
        }
        return;
      }
      for (int i = 0; i < n; ++i) {
        const int r = dofs[i];
        if (r < 0 || mask_[r]) continue;
        if (!m_.full_row[r]) throw_unconstrained(r);
        for (int j = 0; j < n; ++j) {
          const int c = dofs[j];
          if (c < 0) continue;
          val_[m_.row_ptr[r] + 3 * slot(r / 3, c / 3) + c % 3] += block[static_cast<std::ptrdiff_t>(i) * n + j];
        }
      }
    }
    /// the diagonal entry of DOF i
    double& diagonal(int i) {
      return m_.full_row[i] ? val_[m_.row_ptr[i] + 3 * slot(i / 3, i / 3) + i % 3] : val_[m_.row_ptr[i]];
    }

   private:
    [[noreturn]] static void throw_unconstrained(int r) {
      throw std::runtime_error("DOF " + std::to_string(r) +
                               " was constrained at the first solve and is free now: its matrix row holds the "
                               "diagonal only");
    }
    static bool whole_nodes(const int* dofs, int n) {
      for (int i = 0; i < n; i += 3) {
        if (dofs[i] < 0) {
          if (dofs[i + 1] >= 0 || dofs[i + 2] >= 0) return false;
        } else if (dofs[i] % 3 != 0 || dofs[i + 1] != dofs[i] + 1 || dofs[i + 2] != dofs[i] + 2) {
          return false;
        }
      }
      return true;
    }
    // The offsets 3 slot(v, w) of a whole-node block's node pairs (-1 where a slot is empty), from
    // the memo of the block that came at the same place in the previous assembly when it had the
    // same nodes: the forms add the same blocks in the same order from one assembly to the next,
    // so the searches are made once per block and pattern (a deletion or a new contact pair
    // changes the blocks at and after it, which are searched again).
    const PetscInt* node_pair_offsets(const int* dofs, int n) {
      const int nn = n / 3;
      if (calls_ >= m_.memo.size()) m_.memo.resize(calls_ + 1);
      Impl::BlockMemo& b = m_.memo[calls_++];
      bool same = static_cast<int>(b.nodes.size()) == nn;
      for (int k = 0; same && k < nn; ++k) same = b.nodes[k] == dofs[3 * k];
      if (same) return b.off.data();
      b.nodes.resize(static_cast<std::size_t>(nn));
      b.off.resize(static_cast<std::size_t>(nn) * nn);
      for (int k = 0; k < nn; ++k) b.nodes[k] = dofs[3 * k];
      for (int i = 0; i < nn; ++i)
        for (int j = 0; j < nn; ++j)
          b.off[i * nn + j] = dofs[3 * i] < 0 || dofs[3 * j] < 0 ? -1 : 3 * slot(dofs[3 * i] / 3, dofs[3 * j] / 3);
      return b.off.data();
    }
    // position of node w among the sorted neighbours of node v
    PetscInt slot(int v, int w) const {
      const int* b = m_.node_nbr.data() + m_.node_ptr[v];
      const int* e = m_.node_nbr.data() + m_.node_ptr[v + 1];
      const int* it = std::lower_bound(b, e, w);
      if (it == e || *it != w)
        throw std::runtime_error("Hessian entry couples nodes " + std::to_string(v) + " and " + std::to_string(w) +
                                 ", outside the matrix's pattern (node adjacency)");
      return static_cast<PetscInt>(it - b);
    }
    Impl& m_;
    double* val_;
    const std::vector<char>& mask_;
    std::size_t calls_ = 0;  // whole-node blocks added so far in this assembly
  };

  // ---- contact look-ahead (NewtonOptions::contact_lookahead) ----
  // Adds sign * the terms' H into J's free rows (the node's own block is in the pattern).
  void add_model_terms(const std::vector<NodeModelTerm>& terms, double sign) {
    const auto& mask = problem->constrained();
    for (const NodeModelTerm& t : terms) {
      PetscInt rows[3], cols[3];
      PetscScalar vals[9];
      for (int i = 0; i < 3; ++i) {
        const int d = 3 * t.node + i;
        cols[i] = d;
        rows[i] = mask[d] ? -1 : d;
        for (int j = 0; j < 3; ++j) vals[3 * i + j] = sign * t.H(i, j);
      }
      check(MatSetValues(J, 3, rows, 3, cols, vals, ADD_VALUES), "MatSetValues");
    }
    check(MatAssemblyBegin(J, MAT_FINAL_ASSEMBLY), "MatAssemblyBegin");
    check(MatAssemblyEnd(J, MAT_FINAL_ASSEMBLY), "MatAssemblyEnd");
  }
  static bool same_nodes(const std::vector<NodeModelTerm>& a, const std::vector<NodeModelTerm>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (a[i].node != b[i].node) return false;
    return true;
  }
  // The direction Y (x_new = X - lambda Y) solved again with the penalty of the nodes it takes
  // into an obstacle, until the set of such nodes repeats (a primal active-set iteration on the
  // piecewise-quadratic model) or lookahead_max solves were made. J Y = F becomes
  // (J + sum H) Y = F + sum a (model m(d) = F.d + d^T J d / 2 + sum (a.d_v + d_v^T H d_v / 2),
  // d = -Y). J is restored; Y is replaced only by a direction of descent (F.Y > 0).
  void lookahead_direction(Vec X, Vec Y, PetscBool* changed) {
    Vec F = nullptr;
    check(SNESGetFunction(snes, &F, nullptr, nullptr), "SNESGetFunction");
    KSP ksp = nullptr;
    check(SNESGetKSP(snes, &ksp), "SNESGetKSP");
    gather(X);
    check(VecScatterBegin(scatter, Y, yall, INSERT_VALUES, SCATTER_FORWARD), "VecScatterBegin");
    check(VecScatterEnd(scatter, Y, yall, INSERT_VALUES, SCATTER_FORWARD), "VecScatterEnd");
    const auto read_all = [&](Vec all) {
      const PetscScalar* a = nullptr;
      check(VecGetArrayRead(all, &a), "VecGetArrayRead");
      for (int i = 0; i < n; ++i) ye[i] = -a[i];  // the step s = -Y
      check(VecRestoreArrayRead(all, &a), "VecRestoreArrayRead");
    };
    read_all(yall);
    const auto& mask = problem->constrained();
    std::vector<NodeModelTerm> in_model, next;
    bool solved = false;
    // GMRES keeps the ILU of the iteration's Jacobian: the terms change a few 3 x 3 diagonal blocks
    // (the LU would be refactorised)
    if (iterative) check(KSPSetReusePreconditioner(ksp, PETSC_TRUE), "KSPSetReusePreconditioner");
    for (int round = 0; round < lookahead_max; ++round) {
      next.clear();
      problem->model_terms(xe, ye, next);
      if (next.empty() || same_nodes(next, in_model)) break;  // nothing new: the set is settled
      if (!in_model.empty()) add_model_terms(in_model, -1.0);
      add_model_terms(next, 1.0);
      in_model = next;
      check(VecCopy(F, rhs), "VecCopy");
      for (const NodeModelTerm& t : in_model)
        for (int i = 0; i < 3; ++i) {
          const PetscInt d = 3 * t.node + i;
          if (!mask[d]) check(VecSetValue(rhs, d, t.a[i], ADD_VALUES), "VecSetValue");
        }
      check(VecAssemblyBegin(rhs), "VecAssemblyBegin");
      check(VecAssemblyEnd(rhs), "VecAssemblyEnd");
      check(KSPSolve(ksp, rhs, ynew), "KSPSolve");
      ++report->lookahead_solves;
      ++lookahead_solves_all;
      KSPConvergedReason kr = KSP_CONVERGED_ITERATING;
      check(KSPGetConvergedReason(ksp, &kr), "KSPGetConvergedReason");
      if (kr < 0) {  // keep the Newton direction
        solved = false;
        break;
      }
      solved = true;
      check(VecScatterBegin(scatter, ynew, yall, INSERT_VALUES, SCATTER_FORWARD), "VecScatterBegin");
      check(VecScatterEnd(scatter, ynew, yall, INSERT_VALUES, SCATTER_FORWARD), "VecScatterEnd");
      read_all(yall);
    }
    if (!in_model.empty()) add_model_terms(in_model, -1.0);  // J as the Jacobian callback left it
    if (iterative) check(KSPSetReusePreconditioner(ksp, PETSC_FALSE), "KSPSetReusePreconditioner");
    if (!solved) return;
    PetscScalar slope = 0;
    check(VecDot(ynew, F, &slope), "VecDot");
    if (!(slope > 0)) return;
    check(VecCopy(ynew, Y), "VecCopy");
    *changed = PETSC_TRUE;
    ++report->lookahead_directions;
    ++lookahead_directions_all;
  }
  static PetscErrorCode precheck(SNESLineSearch, Vec X, Vec Y, PetscBool* changed, void* ctx) {
    auto* self = static_cast<Impl*>(ctx);
    *changed = PETSC_FALSE;
    try {
      self->lookahead_direction(X, Y, changed);
    } catch (const std::exception& e) {
      KSP ksp = nullptr;
      if (SNESGetKSP(self->snes, &ksp) == 0) KSPSetReusePreconditioner(ksp, PETSC_FALSE);
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_LIB, "%s", e.what());
    }
    return 0;
  }

  static PetscErrorCode jacobian(SNES snes, Vec X, Mat, Mat P, void* ctx) {
    auto* self = static_cast<Impl*>(ctx);
    const double t0 = now_s();
    {
      NewtonProgress pr;
      PetscInt it = 0;
      PetscReal fnorm = 0, step = 1;
      SNESLineSearch ls = nullptr;
      PetscCall(SNESGetIterationNumber(snes, &it));
      PetscCall(SNESGetFunctionNorm(snes, &fnorm));
      PetscCall(SNESGetLineSearch(snes, &ls));
      if (it > 0) PetscCall(SNESLineSearchGetLambda(ls, &step));
      if (it == 0) self->fnorm0 = fnorm;
      pr.iteration = static_cast<int>(it);
      pr.fnorm = fnorm;
      pr.fnorm0 = self->fnorm0;
      pr.last_step = step;
      self->problem->before_hessian(pr);
    }
    PetscCall(MatZeroEntries(P));
    if (!self->row_ptr.empty()) {
      PetscScalar* val = nullptr;
      PetscCall(MatSeqAIJGetArray(P, &val));
      std::string err;
      try {
        self->gather(X);
        const auto& mask = self->problem->constrained();
        CsrSink sink(*self, val, mask);
        self->problem->hessian(self->xe, sink);
        for (int i = 0; i < self->n; ++i)
          if (mask[i]) sink.diagonal(i) += 1.0;
      } catch (const std::exception& e) {
        err = e.what();
      }
      PetscCall(MatSeqAIJRestoreArray(P, &val));
      if (!err.empty()) SETERRQ(PETSC_COMM_SELF, PETSC_ERR_LIB, "%s", err.c_str());
    } else {
      try {
        self->gather(X);
        const auto& mask = self->problem->constrained();
        MatSink sink(P, mask);
        self->problem->hessian(self->xe, sink);
        PetscInt lo = 0, hi = 0;
        PetscCall(MatGetOwnershipRange(P, &lo, &hi));
        for (PetscInt i = lo; i < hi; ++i)
          if (mask[i]) PetscCall(MatSetValue(P, i, i, 1.0, ADD_VALUES));
      } catch (const std::exception& e) {
        SETERRQ(PETSC_COMM_SELF, PETSC_ERR_LIB, "%s", e.what());
      }
    }
    PetscCall(MatAssemblyBegin(P, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(P, MAT_FINAL_ASSEMBLY));
    self->report->assembly_s += now_s() - t0;
    return 0;
  }
};

PetscNewton::PetscNewton(bool distributed, int nodes, const std::vector<std::vector<int>>& adj,
                         const NewtonOptions& opt)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.comm = distributed ? PETSC_COMM_WORLD : PETSC_COMM_SELF;
  MPI_Comm_rank(m.comm, &m.rank);
  MPI_Comm_size(m.comm, &m.size);
  m.n = 3 * nodes;
  m.nodes = nodes;
  m.base_adj = adj;
  m.adj = adj;
  const Partition part{m.rank, m.size};
  const auto [vlo, vhi] = part.range(nodes);
  check(VecCreateMPI(m.comm, 3 * (vhi - vlo), m.n, &m.x), "VecCreateMPI");
  check(VecDuplicate(m.x, &m.r), "VecDuplicate");
  check(VecScatterCreateToAll(m.x, &m.scatter, &m.xall), "VecScatterCreateToAll");
  m.create_matrix();
  m.lookahead = opt.contact_lookahead && m.size == 1;
  m.lookahead_max = std::max(1, opt.lookahead_max_solves);
  if (m.lookahead) {
    check(VecDuplicate(m.xall, &m.yall), "VecDuplicate");
    check(VecDuplicate(m.r, &m.rhs), "VecDuplicate");
    check(VecDuplicate(m.x, &m.ynew), "VecDuplicate");
    m.ye = Eigen::VectorXd::Zero(m.n);
  }
  m.xe = Eigen::VectorXd::Zero(m.n);
  m.ge = Eigen::VectorXd::Zero(m.n);
  m.all_idx.resize(static_cast<std::size_t>(m.n));
  for (int i = 0; i < m.n; ++i) m.all_idx[i] = i;

  check(SNESCreate(m.comm, &m.snes), "SNESCreate");
  check(SNESSetOptionsPrefix(m.snes, opt.prefix.c_str()), "SNESSetOptionsPrefix");
  check(SNESSetType(m.snes, SNESNEWTONLS), "SNESSetType");
  SNESLineSearch ls = nullptr;
  check(SNESGetLineSearch(m.snes, &ls), "SNESGetLineSearch");
  check(SNESLineSearchSetType(ls, SNESLINESEARCHBT), "SNESLineSearchSetType");
  PetscBool ksp_named = PETSC_FALSE, pc_named = PETSC_FALSE;
  check(PetscOptionsHasName(nullptr, opt.prefix.c_str(), "-ksp_type", &ksp_named), "PetscOptionsHasName");
  check(PetscOptionsHasName(nullptr, opt.prefix.c_str(), "-pc_type", &pc_named), "PetscOptionsHasName");
  m.iterative = opt.linear == LinearSolver::IluGmres && m.size == 1 && !ksp_named && !pc_named;
  if (m.iterative)
    m.set_ilu_gmres();
  else
    m.set_lu();
  check(SNESSetTolerances(m.snes, opt.atol, opt.rtol, 1e-14, opt.max_it, 10000), "SNESSetTolerances");
  check(SNESSetObjective(m.snes, Impl::objective, &m), "SNESSetObjective");
  check(SNESSetFunction(m.snes, m.r, Impl::function, &m), "SNESSetFunction");
  check(SNESSetJacobian(m.snes, m.J, m.J, Impl::jacobian, &m), "SNESSetJacobian");
  m.set_lu_scaling(opt);
  check(SNESSetFromOptions(m.snes), "SNESSetFromOptions");
  PetscBool named = PETSC_FALSE;
  check(PetscOptionsHasName(nullptr, opt.prefix.c_str(), "-snes_linesearch_type", &named), "PetscOptionsHasName");
  m.line_search_named = named == PETSC_TRUE;
}

void PetscNewton::set_line_search(LineSearch type) {
  if (impl_->line_search_named) return;  // the user's choice
  SNESLineSearch ls = nullptr;
  check(SNESGetLineSearch(impl_->snes, &ls), "SNESGetLineSearch");
  // unnamed, the type is the constructor's bt (SNESSetFromOptions changes it only when named)
  const SNESLineSearchType t = type == LineSearch::Residual   ? SNESLINESEARCHL2
                               : type == LineSearch::FullStep ? SNESLINESEARCHBASIC
                                                              : SNESLINESEARCHBT;
  check(SNESLineSearchSetType(ls, t), "SNESLineSearchSetType");
}

PetscNewton::~PetscNewton() {
  Impl& m = *impl_;
  SNESDestroy(&m.snes);
  MatDestroy(&m.J);
  VecScatterDestroy(&m.scatter);
  VecDestroy(&m.yall);
  VecDestroy(&m.rhs);
  VecDestroy(&m.ynew);
  VecDestroy(&m.xall);
  VecDestroy(&m.r);
  VecDestroy(&m.x);
}

bool PetscNewton::set_extra_couplings(std::vector<std::pair<int, int>> pairs) {
  Impl& m = *impl_;
  std::vector<std::pair<int, int>> extra;
  extra.reserve(pairs.size());
  for (auto [a, b] : pairs) {
    if (a < 0 || b < 0 || a >= m.nodes || b >= m.nodes)
      throw std::invalid_argument("PetscNewton::set_extra_couplings: node index out of range");
    if (a == b) continue;
    if (a > b) std::swap(a, b);
    const auto& row = m.base_adj[static_cast<std::size_t>(a)];
    if (!std::binary_search(row.begin(), row.end(), b)) extra.emplace_back(a, b);
  }
  std::sort(extra.begin(), extra.end());
  extra.erase(std::unique(extra.begin(), extra.end()), extra.end());
  if (extra == m.extra) return false;
  m.extra = std::move(extra);
  m.adj = m.base_adj;
  for (const auto& [a, b] : m.extra) {
    m.adj[static_cast<std::size_t>(a)].push_back(b);
    m.adj[static_cast<std::size_t>(b)].push_back(a);
  }
  for (auto& row : m.adj) std::sort(row.begin(), row.end());
  m.create_matrix();
  return true;
}

LinearSolver PetscNewton::linear_solver() const {
  return impl_->iterative ? LinearSolver::IluGmres : LinearSolver::Lu;
}
int PetscNewton::linear_fallbacks() const { return impl_->linear_fallbacks; }
bool PetscNewton::contact_lookahead() const { return impl_->lookahead; }
long PetscNewton::lookahead_directions() const { return impl_->lookahead_directions_all; }
long PetscNewton::lookahead_solves() const { return impl_->lookahead_solves_all; }
bool PetscNewton::lu_scaled() const { return impl_->lu_scaled; }

int PetscNewton::lu_control(int i) const {
  KSP ksp = nullptr;
  PC pc = nullptr;
  check(SNESGetKSP(impl_->snes, &ksp), "SNESGetKSP");
  check(KSPGetPC(ksp, &pc), "KSPGetPC");
  PetscBool lu = PETSC_FALSE;
  check(PetscObjectTypeCompare(reinterpret_cast<PetscObject>(pc), PCLU, &lu), "PetscObjectTypeCompare");
  MatSolverType type = nullptr;
  if (lu) check(PCFactorGetMatSolverType(pc, &type), "PCFactorGetMatSolverType");
  if (!lu || type == nullptr || std::string(type) != MATSOLVERMUMPS) return -1;
  Mat F = nullptr;
  // before the first factorisation PCFactorGetMatrix fails: quietly here
  check(PetscPushErrorHandler(PetscReturnErrorHandler, nullptr), "PetscPushErrorHandler");
  const PetscErrorCode got = PCFactorGetMatrix(pc, &F);
  check(PetscPopErrorHandler(), "PetscPopErrorHandler");
  if (got != 0 || F == nullptr) return -1;
  PetscInt v = -1;
  check(MatMumpsGetIcntl(F, i, &v), "MatMumpsGetIcntl");
  return static_cast<int>(v);
}

int PetscNewton::rank() const { return impl_->rank; }
int PetscNewton::size() const { return impl_->size; }

NewtonReport PetscNewton::solve(NonlinearProblem& p, Eigen::VectorXd& x) {
  Impl& m = *impl_;
  if (p.dofs() != m.n || x.size() != m.n) throw std::invalid_argument("PetscNewton::solve: size mismatch");
  if (m.size == 1 && m.row_ptr.empty()) m.build_pattern(p.constrained());
  NewtonReport rep;
  m.problem = &p;
  m.report = &rep;
  m.x_target = x;
  const double t0 = now_s();
  PetscInt lo = 0, hi = 0;
  check(VecGetOwnershipRange(m.x, &lo, &hi), "VecGetOwnershipRange");
  for (PetscInt i = lo; i < hi; ++i) check(VecSetValue(m.x, i, x[i], INSERT_VALUES), "VecSetValue");
  check(VecAssemblyBegin(m.x), "VecAssemblyBegin");
  check(VecAssemblyEnd(m.x), "VecAssemblyEnd");
  std::vector<PetscReal> hist(static_cast<std::size_t>(m.n > 0 ? 256 : 1));
  check(SNESSetConvergenceHistory(m.snes, hist.data(), nullptr, static_cast<PetscInt>(hist.size()), PETSC_TRUE),
        "SNESSetConvergenceHistory");
  if (m.lookahead) {
    // set before every solve: set_line_search changes the line search's type
    SNESLineSearch ls = nullptr;
    check(SNESGetLineSearch(m.snes, &ls), "SNESGetLineSearch");
    check(SNESLineSearchSetPreCheck(ls, Impl::precheck, &m), "SNESLineSearchSetPreCheck");
  }
  PetscErrorCode ierr = SNESSolve(m.snes, nullptr, m.x);
  SNESConvergedReason reason = SNES_CONVERGED_ITERATING;
  SNESGetConvergedReason(m.snes, &reason);
  if (ierr != 0) reason = SNES_DIVERGED_FUNCTION_DOMAIN;
  if (m.iterative && reason == SNES_DIVERGED_LINEAR_SOLVE) {
    // GMRES did not converge (or ILU met a zero pivot): the same solve again from its start with
    // the LU, whose iterations are the ones reported; the next solve tries GMRES again
    PetscInt its0 = 0;
    SNESGetIterationNumber(m.snes, &its0);
    ++m.linear_fallbacks;
    rep.lu_fallback_iterations = static_cast<int>(its0);
    for (PetscInt i = lo; i < hi; ++i) check(VecSetValue(m.x, i, x[i], INSERT_VALUES), "VecSetValue");
    check(VecAssemblyBegin(m.x), "VecAssemblyBegin");
    check(VecAssemblyEnd(m.x), "VecAssemblyEnd");
    m.set_lu();
    ierr = SNESSolve(m.snes, nullptr, m.x);
    SNESGetConvergedReason(m.snes, &reason);
    if (ierr != 0) reason = SNES_DIVERGED_FUNCTION_DOMAIN;
    m.set_ilu_gmres();
    KSP ksp = nullptr;
    check(SNESGetKSP(m.snes, &ksp), "SNESGetKSP");
    check(KSPSetFromOptions(ksp), "KSPSetFromOptions");  // the user's -<prefix>ksp_rtol etc. again
  }
  PetscInt its = 0, lits = 0, nh = 0;
  SNESGetIterationNumber(m.snes, &its);
  SNESGetLinearSolveIterations(m.snes, &lits);
  PetscReal* h = nullptr;
  SNESGetConvergenceHistory(m.snes, &h, nullptr, &nh);
  rep.residuals.assign(h, h + nh);
  rep.reason = static_cast<int>(reason);
  rep.reason_text = SNESConvergedReasons[reason];
  rep.converged = reason > 0;
  // A step too short to change x (stol) ends SNES "converged" wherever the line search stalled.
  // Taken as converged when the last step was a full Newton step (x at the round-off of the
  // solve: stiff shells stop there at |F| ~ 1e-5 |F_0|) or |F| is at the noise floor,
  // max(1e3 atol, 1e-6 |F_0|); not after a shortened step with |F| above it. (Measured on the
  // plastic D = 12 h cylinder: a step accepted at |F| = 4.96 from 6.21 put 0.13 E h^3 into
  // self-contact and opened the book by 0.30 E h^3.) Nor when the line search failed: PETSc 3.18's
  // Newton line-search loop (SNESSolve_NEWTONLS) ends CONVERGED_SNORM_RELATIVE when a search
  // fails with its step norm below stol |x|, before counting the iteration; a search that fails to
  // reduce does not update its norms, so the test can read an earlier solve's. The solve then ends
  // "converged" at iteration 0 with x at the predictor and |F| = |F_0|, whatever lambda reads.
  // (SNESConvergedDefault tests the step norm only from iteration 1, so a successful search never
  // ends a solve at iteration 0.) (Measured on the quick plastic D = 6 h cylinder with a random
  // band on its first stream, seed 3: accepted at |F| = 6.55, the slit mouth's corner node 0.11 h
  // inside a self-contact edge's range, 0.32 E h^3 in the term against 0.048 E h^3 of tool work,
  // and the energy guard stopped the run at 2.25 h of travel.)
  if (reason == SNES_CONVERGED_SNORM_RELATIVE && !rep.residuals.empty()) {
    PetscReal atol = 0, rtol = 0, stol = 0, lambda = 1;
    PetscInt maxit = 0, maxf = 0;
    SNESGetTolerances(m.snes, &atol, &rtol, &stol, &maxit, &maxf);
    SNESLineSearch ls = nullptr;
    SNESGetLineSearch(m.snes, &ls);
    SNESLineSearchGetLambda(ls, &lambda);
    SNESLineSearchReason ls_reason = SNES_LINESEARCH_SUCCEEDED;
    SNESLineSearchGetReason(ls, &ls_reason);
    const double f = rep.residuals.back(), f0 = rep.residuals.front();
    const bool at_floor = f <= std::max(1e3 * static_cast<double>(atol), 1e-6 * f0);
    if (!at_floor && (lambda < 1 || ls_reason != SNES_LINESEARCH_SUCCEEDED)) {
      rep.converged = false;
      rep.reason_text += fmt_residual(f, f0, lambda);
      if (ls_reason != SNES_LINESEARCH_SUCCEEDED) rep.reason_text += ", line search failed";
    }
  }
  rep.iterations = static_cast<int>(its);
  rep.linear_iterations = static_cast<int>(lits);
  m.gather(m.x);
  x = m.xe;
  rep.total_s = now_s() - t0;
  rep.solve_s = rep.total_s - rep.assembly_s;
  m.problem = nullptr;
  m.report = nullptr;
  return rep;
}

PetscSession::PetscSession(const std::string& options) {
  PetscBool init = PETSC_FALSE;
  PetscInitialized(&init);
  if (!init) {
    // A process not started by a launcher is an MPI singleton: it talks to nobody, yet Open MPI's
    // MPI_Init opens every point-to-point layer it has, and probing the fabric libraries (libfabric,
    // PSM) took 0.23 of its 0.36 s on this machine (a bare MPI_Init/MPI_Finalize program: 0.36 s,
    // 0.13 s with the ob1 layer named). So a singleton names it, unless the user set one. Of what
    // is left, most is Open MPI 4's singleton forking its own runtime daemon (orted), which only
    // MPI_Comm_spawn and connect/accept need, and tearlab uses neither: the singleton runs isolated
    // (ess_singleton_isolated; a bare MPI_Init with ob1 0.22 s, isolated 0.06 s, the other core
    // busy; docs/fem.md). Under mpiexec (OMPI_COMM_WORLD_SIZE or PMIX_RANK set) nothing is
    // changed; a value the user set is kept. Other MPIs ignore both.
    if (!std::getenv("OMPI_COMM_WORLD_SIZE") && !std::getenv("PMIX_RANK")) {
      setenv("OMPI_MCA_pml", "ob1", 0);
      setenv("OMPI_MCA_ess_singleton_isolated", "1", 0);
    }
    check(PetscInitializeNoArguments(), "PetscInitialize");
    owner_ = true;
  }
  if (!options.empty()) check(PetscOptionsInsertString(nullptr, options.c_str()), "PetscOptionsInsertString");
  // -log_view given here (solver.fem.petsc_options) rather than on the command line: PETSc reads it
  // at PetscInitialize to start its event log, and PetscFinalize refuses to print a log never begun
  PetscBool log_view = PETSC_FALSE;
  check(PetscOptionsHasName(nullptr, nullptr, "-log_view", &log_view), "PetscOptionsHasName");
  if (log_view && owner_) check(PetscLogDefaultBegin(), "PetscLogDefaultBegin");
}

PetscSession::~PetscSession() {
  if (owner_) PetscFinalize();
}

int PetscSession::world_rank() {
  int r = 0;
  MPI_Comm_rank(PETSC_COMM_WORLD, &r);
  return r;
}
int PetscSession::world_size() {
  int s = 1;
  MPI_Comm_size(PETSC_COMM_WORLD, &s);
  return s;
}
double PetscSession::sum_all(double v) {
  double t = 0;
  MPI_Allreduce(&v, &t, 1, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
  return t;
}
double PetscSession::max_all(double v) {
  double t = 0;
  MPI_Allreduce(&v, &t, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  return t;
}

}  // namespace tearlab::fem
