#pragma once
// tearlab::contact — broad phase for self-contact: all pairs of points closer than a cutoff,
// minus excluded (bonded) pairs, and a Verlet list with a skin. Shared by both solvers.
//
// Points: Eigen::Matrix3Xd X, 3 x N, column j = point j (world coordinates, finite).
// Output: std::vector<IndexPair>, each pair with i < j and |x_i - x_j| < cutoff (strict), every
// qualifying pair exactly once, sorted lexicographically by (i, j). The order and content are
// independent of the number of OpenMP threads (blocks are fixed, merged in block order).
//
// Algorithm (find_close_pairs / PairFinder): a sparse cell grid with cell edge = cutoff over
// the bounding box. Each point gets the linear key of its cell, ix + nx (iy + ny iz); points
// are sorted by key with a stable LSD radix sort (ties keep index order; a single counting pass
// when the keys span fewer than 4 N cells), runs of equal keys
// are the occupied cells, in ascending key order. Each occupied cell is paired with itself and
// its 13 "forward" neighbours (half of the 26, each at a fixed key offset > 0), so every
// candidate pair is visited once; the neighbour runs are found by 13 cursors that move forward
// through the sorted keys as the cells are visited in key order (a merge: no hashing, no random
// lookups). Accepted pairs are bucketed by i (counting sort) and each
// bucket sorted by j. Cost O(N + candidates); memory O(N + pairs). Only occupied cells are
// stored, so a crumpled or perforated sheet with a large bounding box costs no more.
//
// Exclusions: an ExclusionList (sorted CSR adjacency, e.g. the lattice bonds) is checked for
// every pair within the cutoff, O(degree); an optional predicate excluded(i, j) (i < j) is
// applied after it. Bonds that break can be removed from the list in place (remove()).
//
// Verlet list: VerletList keeps the pairs within cutoff + skin at the last build and rebuilds
// when some point has moved more than skin/2 since then (then no pair can have come within
// the cutoff unseen: each of the two points moved <= skin/2). Consumers must still test the
// actual distance of each listed pair.

#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

namespace tearlab::contact {

/// A pair of point indices, i < j.
struct IndexPair {
  int i = 0;
  int j = 0;
  friend bool operator==(const IndexPair& a, const IndexPair& b) { return a.i == b.i && a.j == b.j; }
  friend bool operator!=(const IndexPair& a, const IndexPair& b) { return !(a == b); }
  friend bool operator<(const IndexPair& a, const IndexPair& b) {
    return a.i < b.i || (a.i == b.i && a.j < b.j);
  }
};

/// Symmetric set of excluded pairs as a CSR adjacency with sorted rows.
///   row i holds the excluded partners of point i in ascending order:
///   adjacency[offsets[i] .. offsets[i] + count[i]); remove() shrinks count[i] in place.
/// Indices outside [0, num_points()) are never excluded. Not thread-safe while modified.
class ExclusionList {
 public:
  ExclusionList() = default;
  /// From a list of pairs (any order, either orientation, duplicates and i == j ignored);
  /// every index must be in [0, num_points). Throws std::out_of_range otherwise.
  static ExclusionList from_pairs(int num_points, const std::vector<IndexPair>& pairs);
  /// True when (i, j) (either orientation) is excluded. O(degree of i).
  bool excluded(int i, int j) const;
  /// Removes (i, j) from both rows; returns false when it was not excluded.
  bool remove(int i, int j);
  int num_points() const { return static_cast<int>(m_count.size()); }
  /// Number of excluded (unordered) pairs.
  std::int64_t num_pairs() const { return m_num_pairs; }
  /// Excluded partners of i: pointer to the first, and their number.
  const int* partners(int i) const { return m_adj.data() + m_offsets[static_cast<std::size_t>(i)]; }
  int degree(int i) const { return m_count[static_cast<std::size_t>(i)]; }
  /// Every excluded pair once, as (i, j) with i < j, sorted by (i, j). from_pairs() of this
  /// list gives an ExclusionList with the same excluded() answers (checkpoint/restart).
  std::vector<IndexPair> to_pairs() const;

 private:
  std::vector<std::int64_t> m_offsets;  // size num_points + 1 (row capacities)
  std::vector<int> m_count;             // size num_points (live entries)
  std::vector<int> m_adj;
  std::int64_t m_num_pairs = 0;
};

/// Optional extra exclusion predicate, called with i < j for pairs within the cutoff (and not
/// in the ExclusionList); true = exclude. It is called concurrently from OpenMP threads, so it
/// must be thread-safe (a pure function of i and j).
using PairPredicate = std::function<bool(int, int)>;

/// Cell-list pair search that keeps its scratch memory between calls (one per caller; not
/// thread-safe itself, it parallelises internally with OpenMP).
class PairFinder {
 public:
  /// All pairs (i < j) with |x_i - x_j| < cutoff, not excluded, sorted by (i, j).
  ///   X: 3 x N; cutoff > 0 (throws std::invalid_argument otherwise, and for non-finite
  ///   coordinates or a bounding box too large for 64-bit cell keys at this cutoff).
  std::vector<IndexPair> find(const Eigen::Matrix3Xd& X, double cutoff,
                              const ExclusionList* exclusion = nullptr,
                              const PairPredicate& excluded = {});

 private:
  std::vector<std::uint64_t> m_keys, m_keys_tmp;
  std::vector<int> m_order, m_order_tmp;
  std::vector<int> m_run_start;              // size cells + 1, into m_order
  std::vector<std::uint64_t> m_cell_keys;    // key of each run, ascending
  std::vector<double> m_sorted_x;            // 3 N coordinates in sorted order
  std::vector<std::int64_t> m_start, m_fill; // bucketing of the pairs by i
  std::vector<std::uint32_t> m_count;        // radix sort buckets
};

/// Convenience wrapper: PairFinder().find(...).
std::vector<IndexPair> find_close_pairs(const Eigen::Matrix3Xd& X, double cutoff,
                                        const ExclusionList* exclusion = nullptr,
                                        const PairPredicate& excluded = {});

/// Verlet neighbour list with skin (see the file comment).
class VerletList {
 public:
  /// cutoff > 0 (interaction range), skin >= 0. Throws std::invalid_argument.
  VerletList(double cutoff, double skin);

  /// Rebuilds if needs_rebuild(X); returns true when it rebuilt.
  bool update(const Eigen::Matrix3Xd& X, const ExclusionList* exclusion = nullptr,
              const PairPredicate& excluded = {});
  /// Unconditional rebuild: pairs within cutoff + skin, X stored as the reference.
  void rebuild(const Eigen::Matrix3Xd& X, const ExclusionList* exclusion = nullptr,
               const PairPredicate& excluded = {});
  /// True if never built, invalidated, the number of points changed, or
  /// max_displacement(X) > skin / 2.
  bool needs_rebuild(const Eigen::Matrix3Xd& X) const;
  /// max_j |x_j - x_j(at last build)| (0 if never built or sizes differ).
  double max_displacement(const Eigen::Matrix3Xd& X) const;
  /// update() for a caller that has measured max_j |x_j - reference_j|^2 itself, over every point
  /// of X, in a pass of its own (the lattice's drift pass): the same decision as update(X) without
  /// another pass over X. Rebuilds if never built, invalidated, the number of points changed, or
  /// sqrt(max_displacement2) > skin / 2.
  bool update_measured(double max_displacement2, const Eigen::Matrix3Xd& X, const ExclusionList* exclusion = nullptr,
                       const PairPredicate& excluded = {});
  /// True when built (and not invalidated) for n points: reference() is then the positions of the
  /// last build.
  bool built_for(Eigen::Index n) const { return m_valid && m_reference.cols() == n; }
  const Eigen::Matrix3Xd& reference() const { return m_reference; }
  /// Forces the next update() to rebuild (e.g. after the exclusions changed wholesale).
  void invalidate() { m_valid = false; }
  /// Adds pairs that are no longer excluded (bonds broke) without a rebuild, merged into the
  /// list so that it stays sorted by (i, j) (the lattice's force kernel splits it by i). Each
  /// pair requires i != j, is stored as (min, max), and must not be in the list already.
  /// O(pairs) per call: give all pairs of a step at once.
  void include_pairs(std::vector<IndexPair> add);
  void include_pair(int i, int j) { include_pairs({{i, j}}); }

  /// Pairs within cutoff + skin at the last build (plus included ones).
  const std::vector<IndexPair>& pairs() const { return m_pairs; }
  double cutoff() const { return m_cutoff; }
  double skin() const { return m_skin; }
  double list_radius() const { return m_cutoff + m_skin; }
  /// Number of rebuilds so far.
  std::int64_t rebuilds() const { return m_rebuilds; }

  /// The complete mutable state of the list (checkpoint/restart). A VerletList with the same
  /// cutoff and skin that restore()s it lists the same pairs in the same order and takes the
  /// same rebuild decisions as the original from then on.
  struct State {
    bool valid = false;            ///< built and not invalidated
    std::int64_t rebuilds = 0;     ///< rebuild count
    Eigen::Matrix3Xd reference;    ///< 3 x N positions at the last build
    std::vector<IndexPair> pairs;  ///< the listed pairs in list order (sorted ones, then included ones)
  };
  State state() const;
  /// Replaces the state by `s`. Throws std::invalid_argument (and keeps the old state) when a
  /// pair has i >= j or an index outside [0, reference.cols()), or rebuilds < 0.
  void restore(State s);

 private:
  /// The rebuild criterion of a built list: a point has moved more than skin / 2.
  bool beyond_half_skin(double max_displacement) const;

  double m_cutoff, m_skin;
  bool m_valid = false;
  std::int64_t m_rebuilds = 0;
  Eigen::Matrix3Xd m_reference;
  std::vector<IndexPair> m_pairs;
  PairFinder m_finder;
};

}  // namespace tearlab::contact
