// tearlab::contact — cell-list broad phase and Verlet list (algorithm in contact/broad_phase.hpp).
#include "contact/broad_phase.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace tearlab::contact {

// ------------------------------------------------------------------ ExclusionList

ExclusionList ExclusionList::from_pairs(int num_points, const std::vector<IndexPair>& pairs) {
  if (num_points < 0) throw std::out_of_range("ExclusionList: negative number of points");
  ExclusionList ex;
  const auto n = static_cast<std::size_t>(num_points);
  ex.m_offsets.assign(n + 1, 0);
  ex.m_count.assign(n, 0);
  for (const IndexPair& p : pairs) {
    if (p.i < 0 || p.j < 0 || p.i >= num_points || p.j >= num_points)
      throw std::out_of_range("ExclusionList: pair index out of range");
    if (p.i == p.j) continue;
    ++ex.m_offsets[static_cast<std::size_t>(p.i) + 1];
    ++ex.m_offsets[static_cast<std::size_t>(p.j) + 1];
  }
  for (std::size_t k = 0; k < n; ++k) ex.m_offsets[k + 1] += ex.m_offsets[k];
  ex.m_adj.assign(static_cast<std::size_t>(ex.m_offsets[n]), 0);
  std::vector<std::int64_t> fill(ex.m_offsets.begin(), ex.m_offsets.end() - 1);
  for (const IndexPair& p : pairs) {
    if (p.i == p.j) continue;
    ex.m_adj[static_cast<std::size_t>(fill[static_cast<std::size_t>(p.i)]++)] = p.j;
    ex.m_adj[static_cast<std::size_t>(fill[static_cast<std::size_t>(p.j)]++)] = p.i;
  }
  std::int64_t total = 0;
  for (std::size_t k = 0; k < n; ++k) {
    int* b = ex.m_adj.data() + ex.m_offsets[k];
    int* e = ex.m_adj.data() + ex.m_offsets[k + 1];
    std::sort(b, e);
    ex.m_count[k] = static_cast<int>(std::unique(b, e) - b);
    total += ex.m_count[k];
  }
  ex.m_num_pairs = total / 2;
  return ex;
}

bool ExclusionList::excluded(int i, int j) const {
  if (i < 0 || i >= num_points() || j < 0 || j >= num_points()) return false;
  const int* b = partners(i);
  const int* e = b + degree(i);
  if (degree(i) <= 16) {
    for (const int* p = b; p != e; ++p)
      if (*p == j) return true;
    return false;
  }
  return std::binary_search(b, e, j);
}

bool ExclusionList::remove(int i, int j) {
  if (!excluded(i, j)) return false;
  for (const auto& [a, b] : {std::pair<int, int>{i, j}, std::pair<int, int>{j, i}}) {
    int* first = m_adj.data() + m_offsets[static_cast<std::size_t>(a)];
    int* last = first + m_count[static_cast<std::size_t>(a)];
    int* hit = std::lower_bound(first, last, b);
    std::copy(hit + 1, last, hit);
    --m_count[static_cast<std::size_t>(a)];
  }
  --m_num_pairs;
  return true;
}

std::vector<IndexPair> ExclusionList::to_pairs() const {
  std::vector<IndexPair> out;
  out.reserve(static_cast<std::size_t>(m_num_pairs));
  for (int i = 0; i < num_points(); ++i) {
    const int* b = partners(i);
    for (const int* p = b; p != b + degree(i); ++p)
      if (*p > i) out.push_back({i, *p});  // rows are sorted: pairs come out sorted by (i, j)
  }
  return out;
}

// ------------------------------------------------------------------ PairFinder

namespace {

/// The 13 neighbour offsets (dx, dy, dz) with (dz, dy, dx) lexicographically > (0, 0, 0).
std::array<std::array<int, 3>, 13> forward_offsets() {
  std::array<std::array<int, 3>, 13> out{};
  int k = 0;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if (dz > 0 || (dz == 0 && (dy > 0 || (dy == 0 && dx > 0)))) out[k++] = {dx, dy, dz};
  return out;
}

/// Stable LSD radix sort of (keys, order) by keys, only as many passes as the largest key needs.
/// Digits of 11 bits, or a single pass over all the key's bits when the keys span fewer than 4 n
/// values (a counting sort: one scatter instead of two for the cell keys of a sheet).
void radix_sort(std::vector<std::uint64_t>& keys, std::vector<int>& order, std::vector<std::uint64_t>& keys_tmp,
                std::vector<int>& order_tmp, std::vector<std::uint32_t>& count, std::uint64_t max_key) {
  const std::size_t n = keys.size();
  int bits = 11;
  if (max_key < 4 * static_cast<std::uint64_t>(n)) {
    bits = 1;
    while ((max_key >> bits) != 0) ++bits;
  }
  const std::size_t buckets = std::size_t{1} << bits;
  keys_tmp.resize(n);
  order_tmp.resize(n);
  for (int shift = 0; shift < 64 && (max_key >> shift) != 0; shift += bits) {
    count.assign(buckets, 0);
    for (std::size_t k = 0; k < n; ++k) ++count[(keys[k] >> shift) & (buckets - 1)];
    std::uint32_t sum = 0;  // n < 2^31 (PairFinder::find checks)
    for (std::uint32_t& c : count) {
      const std::uint32_t x = c;
      c = sum;
      sum += x;
    }
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t pos = count[(keys[k] >> shift) & (buckets - 1)]++;
      keys_tmp[pos] = keys[k];
      order_tmp[pos] = order[k];
    }
    keys.swap(keys_tmp);
    order.swap(order_tmp);
  }
}

}  // namespace

std::vector<IndexPair> PairFinder::find(const Eigen::Matrix3Xd& X, double cutoff,
                                        const ExclusionList* exclusion,
                                        const PairPredicate& excluded) {
  if (!(cutoff > 0.0) || !std::isfinite(cutoff))
    throw std::invalid_argument("find_close_pairs: cutoff must be > 0");
  const Eigen::Index n = X.cols();
  if (n > std::numeric_limits<int>::max())
    throw std::invalid_argument("find_close_pairs: too many points");
  std::vector<IndexPair> result;
  if (n < 2) return result;
  if (!X.allFinite()) throw std::invalid_argument("find_close_pairs: non-finite coordinates");

  // 1. Cell keys over the bounding box.
  const Eigen::Vector3d lo = X.rowwise().minCoeff();
  const Eigen::Vector3d hi = X.rowwise().maxCoeff();
  std::array<std::uint64_t, 3> dims{};
  double cells_total = 1.0;
  for (int a = 0; a < 3; ++a) {
    const double na = std::floor((hi(a) - lo(a)) / cutoff) + 1.0;
    if (!(na < 4.0e18)) throw std::invalid_argument("find_close_pairs: bounding box too large");
    dims[static_cast<std::size_t>(a)] = static_cast<std::uint64_t>(na);
    cells_total *= na;
  }
  if (!(cells_total < 4.0e18))
    throw std::invalid_argument("find_close_pairs: bounding box too large for the cutoff");
  const std::uint64_t nx = dims[0], ny = dims[1], nz = dims[2];
  const double inv = 1.0 / cutoff;
  const auto un = static_cast<std::size_t>(n);
  m_keys.resize(un);
  m_order.resize(un);
  // the cell of a point (the same function of its coordinates wherever it is called)
  const auto cell_of = [&](const double* x, std::array<std::uint64_t, 3>& c) {
    for (int a = 0; a < 3; ++a) {
      const auto ua = static_cast<std::size_t>(a);
      const auto ca = static_cast<std::uint64_t>((x[a] - lo(a)) * inv);
      c[ua] = std::min(ca, dims[ua] - 1);
    }
  };
  const bool parallel = n > 65536;
  std::uint64_t max_key = 0;
#pragma omp parallel for schedule(static) reduction(max : max_key) if (parallel)
  for (std::size_t k = 0; k < un; ++k) {
    std::array<std::uint64_t, 3> c{};
    cell_of(X.col(static_cast<Eigen::Index>(k)).data(), c);
    m_keys[k] = c[0] + nx * (c[1] + ny * c[2]);
    max_key = std::max(max_key, m_keys[k]);
    m_order[k] = static_cast<int>(k);
  }

  // 2. Sort points by cell (stable), find the runs (occupied cells).
  radix_sort(m_keys, m_order, m_keys_tmp, m_order_tmp, m_count, max_key);
  m_run_start.clear();
  for (std::size_t k = 0; k < un; ++k)
    if (k == 0 || m_keys[k] != m_keys[k - 1]) m_run_start.push_back(static_cast<int>(k));
  const auto ncells = m_run_start.size();
  m_run_start.push_back(static_cast<int>(un));

  // The coordinates in sorted order: the pair loop reads them contiguously.
  m_sorted_x.resize(3 * un);
#pragma omp parallel for schedule(static) if (parallel)
  for (std::size_t k = 0; k < un; ++k)
    for (int a = 0; a < 3; ++a) m_sorted_x[3 * k + static_cast<std::size_t>(a)] = X(a, m_order[k]);

  // 3. The key of each run (ascending).
  m_cell_keys.resize(ncells);
  for (std::size_t c = 0; c < ncells; ++c) m_cell_keys[c] = m_keys[static_cast<std::size_t>(m_run_start[c])];
  // 4. Candidate pairs, cell by cell, in fixed blocks of cells.
  const double cut2 = cutoff * cutoff;
  const auto offsets = forward_offsets();
  std::array<std::uint64_t, 13> delta{};  // key(neighbour) - key(cell), > 0 for forward offsets
  for (std::size_t o = 0; o < offsets.size(); ++o)
    delta[o] = static_cast<std::uint64_t>(offsets[o][0] + static_cast<std::int64_t>(nx) *
                                                             (offsets[o][1] + static_cast<std::int64_t>(ny) * offsets[o][2]));
  constexpr std::size_t kCellsPerBlock = 2048;
  const std::size_t nblocks = (ncells + kCellsPerBlock - 1) / kCellsPerBlock;
  std::vector<std::vector<IndexPair>> block_pairs(nblocks);
  const bool has_pred = static_cast<bool>(excluded);

#pragma omp parallel for schedule(dynamic, 1) if (nblocks > 1)
  for (std::size_t b = 0; b < nblocks; ++b) {
    std::vector<IndexPair>& out = block_pairs[b];
    // p, q: positions in the sorted order (coordinates read from the sorted copy)
    const auto accept = [&](int p, int q) {
      const double* xp = &m_sorted_x[3 * static_cast<std::size_t>(p)];
      const double* xq = &m_sorted_x[3 * static_cast<std::size_t>(q)];
      const double dx = xp[0] - xq[0], dy = xp[1] - xq[1], dz = xp[2] - xq[2];
      if (dx * dx + dy * dy + dz * dz >= cut2) return;
      const int u = m_order[static_cast<std::size_t>(p)], v = m_order[static_cast<std::size_t>(q)];
      const int i = std::min(u, v), j = std::max(u, v);
      if (exclusion && exclusion->excluded(i, j)) return;
      if (has_pred && excluded(i, j)) return;
      out.push_back({i, j});
    };
    const std::size_t c0 = b * kCellsPerBlock, c1 = std::min(ncells, (b + 1) * kCellsPerBlock);
    // One cursor per forward offset o into the sorted run keys: the neighbour of cell key k in
    // direction o has key k + delta[o] > k (when inside the grid), so over the cells of the
    // block, visited in ascending key order, each cursor only moves forward (a merge, no lookups).
    std::array<std::size_t, 13> cursor{};
    for (std::size_t o = 0; o < offsets.size(); ++o)
      cursor[o] = static_cast<std::size_t>(
          std::lower_bound(m_cell_keys.begin(), m_cell_keys.end(), m_cell_keys[c0] + delta[o]) - m_cell_keys.begin());
    for (std::size_t c = c0; c < c1; ++c) {
      const int s0 = m_run_start[c], e0 = m_run_start[c + 1];
      for (int p = s0; p < e0; ++p)
        for (int q = p + 1; q < e0; ++q)
          accept(p, q);
      const std::uint64_t key = m_cell_keys[c];
      // the cell's coordinates from its first point (no 64-bit divisions of the key)
      std::array<std::uint64_t, 3> cc{};
      cell_of(&m_sorted_x[3 * static_cast<std::size_t>(s0)], cc);
      const std::uint64_t ix = cc[0], iy = cc[1], iz = cc[2];
      for (std::size_t o = 0; o < offsets.size(); ++o) {
        const std::uint64_t target = key + delta[o];
        std::size_t& run = cursor[o];
        while (run < ncells && m_cell_keys[run] < target) ++run;
        if (run == ncells || m_cell_keys[run] != target) continue;
        // a key at delta[o] is also reached by wrapping past an edge of the grid: keep it only
        // when the neighbour is inside the grid
        const std::int64_t jx = static_cast<std::int64_t>(ix) + offsets[o][0];
        const std::int64_t jy = static_cast<std::int64_t>(iy) + offsets[o][1];
        const std::int64_t jz = static_cast<std::int64_t>(iz) + offsets[o][2];
        if (jx < 0 || jy < 0 || jx >= static_cast<std::int64_t>(nx) || jy >= static_cast<std::int64_t>(ny) ||
            jz >= static_cast<std::int64_t>(nz))
          continue;
        const int s1 = m_run_start[run];
        const int e1 = m_run_start[run + 1];
        for (int p = s0; p < e0; ++p)
          for (int q = s1; q < e1; ++q)
            accept(p, q);
      }
    }
  }

  // 5. Bucket by i (counting sort, block order), then sort each bucket by j.
  std::vector<std::int64_t>& start = m_start;  // scratch kept between calls (no page faults)
  start.assign(un + 1, 0);
  for (const auto& v : block_pairs)
    for (const IndexPair& p : v) ++start[static_cast<std::size_t>(p.i) + 1];
  for (std::size_t k = 0; k < un; ++k) start[k + 1] += start[k];
  result.resize(static_cast<std::size_t>(start[un]));
  {
    std::vector<std::int64_t>& fill = m_fill;
    fill.assign(start.begin(), start.end() - 1);
    for (const auto& v : block_pairs)
      for (const IndexPair& p : v)
        result[static_cast<std::size_t>(fill[static_cast<std::size_t>(p.i)]++)] = p;
  }
  const auto ni = static_cast<std::int64_t>(un);
#pragma omp parallel for schedule(static) if (ni > 65536)
  for (std::int64_t i = 0; i < ni; ++i) {
    auto b = result.begin() + start[static_cast<std::size_t>(i)];
    auto e = result.begin() + start[static_cast<std::size_t>(i) + 1];
    if (e - b > 1) std::sort(b, e);
  }
  return result;
}

std::vector<IndexPair> find_close_pairs(const Eigen::Matrix3Xd& X, double cutoff,
                                        const ExclusionList* exclusion,
                                        const PairPredicate& excluded) {
  PairFinder finder;
  return finder.find(X, cutoff, exclusion, excluded);
}

// ------------------------------------------------------------------ VerletList

VerletList::VerletList(double cutoff, double skin) : m_cutoff(cutoff), m_skin(skin) {
  if (!(cutoff > 0.0) || !std::isfinite(cutoff))
    throw std::invalid_argument("VerletList: cutoff must be > 0");
  if (!(skin >= 0.0) || !std::isfinite(skin))
    throw std::invalid_argument("VerletList: skin must be >= 0");
}

void VerletList::rebuild(const Eigen::Matrix3Xd& X, const ExclusionList* exclusion,
                         const PairPredicate& excluded) {
  m_pairs = m_finder.find(X, m_cutoff + m_skin, exclusion, excluded);
  m_reference = X;
  m_valid = true;
  ++m_rebuilds;
}

double VerletList::max_displacement(const Eigen::Matrix3Xd& X) const {
  if (!m_valid || X.cols() != m_reference.cols()) return 0.0;
  const Eigen::Index n = X.cols();
  double max2 = 0.0;
#pragma omp parallel for reduction(max : max2) schedule(static) if (n > 65536)
  for (Eigen::Index j = 0; j < n; ++j)
    max2 = std::max(max2, (X.col(j) - m_reference.col(j)).squaredNorm());
  return std::sqrt(max2);
}

bool VerletList::beyond_half_skin(double max_displacement) const { return max_displacement > 0.5 * m_skin; }

bool VerletList::needs_rebuild(const Eigen::Matrix3Xd& X) const {
  return !built_for(X.cols()) || beyond_half_skin(max_displacement(X));
}

bool VerletList::update(const Eigen::Matrix3Xd& X, const ExclusionList* exclusion,
                        const PairPredicate& excluded) {
  if (!needs_rebuild(X)) return false;
  rebuild(X, exclusion, excluded);
  return true;
}

bool VerletList::update_measured(double max_displacement2, const Eigen::Matrix3Xd& X,
                                 const ExclusionList* exclusion, const PairPredicate& excluded) {
  if (built_for(X.cols()) && !beyond_half_skin(std::sqrt(max_displacement2))) return false;
  rebuild(X, exclusion, excluded);
  return true;
}

void VerletList::include_pairs(std::vector<IndexPair> add) {
  for (IndexPair& p : add) {
    if (p.i == p.j) throw std::invalid_argument("VerletList::include_pairs: i == j");
    p = {std::min(p.i, p.j), std::max(p.i, p.j)};
  }
  if (add.empty()) return;
  std::sort(add.begin(), add.end());
  const auto mid = static_cast<std::ptrdiff_t>(m_pairs.size());
  m_pairs.insert(m_pairs.end(), add.begin(), add.end());
  std::inplace_merge(m_pairs.begin(), m_pairs.begin() + mid, m_pairs.end());
}

VerletList::State VerletList::state() const {
  State s;
  s.valid = m_valid;
  s.rebuilds = m_rebuilds;
  s.reference = m_reference;
  s.pairs = m_pairs;
  return s;
}

void VerletList::restore(State s) {
  if (s.rebuilds < 0) throw std::invalid_argument("VerletList::restore: negative rebuild count");
  const Eigen::Index n = s.reference.cols();
  for (const IndexPair& p : s.pairs)
    if (p.i < 0 || p.i >= p.j || p.j >= n)
      throw std::invalid_argument("VerletList::restore: pair (" + std::to_string(p.i) + ", " +
                                  std::to_string(p.j) + ") is not i < j within " + std::to_string(n) +
                                  " points");
  m_valid = s.valid;
  m_rebuilds = s.rebuilds;
  m_reference = std::move(s.reference);
  m_pairs = std::move(s.pairs);
  // sorted by (i, j) as include_pairs() keeps it (a state saved by an older build may have its
  // included pairs appended at the end)
  if (!std::is_sorted(m_pairs.begin(), m_pairs.end())) std::sort(m_pairs.begin(), m_pairs.end());
}

}  // namespace tearlab::contact
