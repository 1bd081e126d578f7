// Broad phase: cell list against brute force, exclusions (CSR and predicate), determinism,
// the Verlet-list rebuild criterion, and the rebuild time for a 400 000-point sheet.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <vector>

#include <gtest/gtest.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "contact/broad_phase.hpp"

namespace tearlab::contact {
namespace {

std::vector<IndexPair> brute_force(const Eigen::Matrix3Xd& X, double cutoff) {
  std::vector<IndexPair> out;
  const int n = static_cast<int>(X.cols());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if ((X.col(i) - X.col(j)).squaredNorm() < cutoff * cutoff) out.push_back({i, j});
  return out;  // already sorted by (i, j)
}

Eigen::Matrix3Xd random_box(int n, const Eigen::Vector3d& size, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  Eigen::Matrix3Xd X(3, n);
  for (int j = 0; j < n; ++j)
    for (int a = 0; a < 3; ++a) X(a, j) = size(a) * uni(rng);
  return X;
}

/// A crumpled-looking "sheet": jittered square lattice of spacing a in z = 0 with a random
/// out-of-plane bump field, nx * ny points.
Eigen::Matrix3Xd jittered_sheet(int nx, int ny, double a, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jit(-0.2 * a, 0.2 * a);
  Eigen::Matrix3Xd X(3, static_cast<Eigen::Index>(nx) * ny);
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix) {
      const Eigen::Index j = static_cast<Eigen::Index>(iy) * nx + ix;
      const double x = ix * a + jit(rng), y = iy * a + jit(rng);
      X.col(j) = Eigen::Vector3d(x, y, 2.0 * std::sin(0.05 * x) * std::cos(0.07 * y) + jit(rng));
    }
  return X;
}

TEST(BroadPhase, MatchesBruteForceOnRandomPoints) {
  struct Case {
    int n;
    Eigen::Vector3d size;
    double cutoff;
  };
  const std::vector<Case> cases{{1500, {10, 10, 10}, 1.0},
                                {1500, {30, 30, 0.5}, 1.3},   // thin slab: nz = 1
                                {800, {5, 5, 5}, 2.7},        // many points per cell
                                {1000, {1e3, 1e3, 1e3}, 0.5}, // very sparse: almost no pairs
                                {2000, {20, 3, 3}, 0.75}};
  unsigned seed = 100;
  for (const Case& c : cases) {
    const Eigen::Matrix3Xd X = random_box(c.n, c.size, ++seed);
    const auto ref = brute_force(X, c.cutoff);
    const auto got = find_close_pairs(X, c.cutoff);
    EXPECT_EQ(got.size(), ref.size()) << "n " << c.n << " cutoff " << c.cutoff;
    EXPECT_TRUE(got == ref);
  }
}

TEST(BroadPhase, OutliersAndDegenerateInputs) {
  // Two clusters far apart: the sparse cell hash keeps memory O(N).
  Eigen::Matrix3Xd X = random_box(600, {4, 4, 4}, 7);
  for (int j = 300; j < 600; ++j) X.col(j) += Eigen::Vector3d(1e6, -2e6, 5e5);
  EXPECT_TRUE(find_close_pairs(X, 0.9) == brute_force(X, 0.9));
  // Identical points: every pair.
  const Eigen::Matrix3Xd same = Eigen::Matrix3Xd::Constant(3, 50, 1.5);
  EXPECT_EQ(find_close_pairs(same, 0.1).size(), 50u * 49u / 2u);
  // Points exactly on cell boundaries, at exactly the cutoff (strict <: excluded).
  Eigen::Matrix3Xd grid(3, 27);
  for (int k = 0; k < 27; ++k) grid.col(k) = Eigen::Vector3d(k % 3, (k / 3) % 3, k / 9);
  EXPECT_TRUE(find_close_pairs(grid, 1.0).empty());
  EXPECT_TRUE(find_close_pairs(grid, 1.0 + 1e-12) == brute_force(grid, 1.0 + 1e-12));
  EXPECT_EQ(find_close_pairs(grid, 1.0 + 1e-12).size(), 54u);
  // Trivial sizes and bad input.
  EXPECT_TRUE(find_close_pairs(Eigen::Matrix3Xd(3, 0), 1.0).empty());
  EXPECT_TRUE(find_close_pairs(Eigen::Matrix3Xd::Zero(3, 1), 1.0).empty());
  EXPECT_THROW(find_close_pairs(grid, 0.0), std::invalid_argument);
  Eigen::Matrix3Xd bad = grid;
  bad(1, 3) = std::nan("");
  EXPECT_THROW(find_close_pairs(bad, 1.0), std::invalid_argument);
}

TEST(BroadPhase, ExclusionListAndPredicate) {
  const Eigen::Matrix3Xd X = random_box(1200, {8, 8, 8}, 9);
  const double cutoff = 1.1;
  const auto all = brute_force(X, cutoff);
  // Exclude every third close pair plus some far pairs (never listed anyway), in mixed
  // orientation and with duplicates.
  std::vector<IndexPair> bonds;
  std::set<std::pair<int, int>> excluded;
  for (std::size_t k = 0; k < all.size(); k += 3) {
    bonds.push_back(k % 2 ? IndexPair{all[k].j, all[k].i} : all[k]);
    bonds.push_back(all[k]);
    excluded.insert({all[k].i, all[k].j});
  }
  bonds.push_back({0, 1199});
  bonds.push_back({5, 5});  // ignored
  ExclusionList ex = ExclusionList::from_pairs(1200, bonds);
  EXPECT_EQ(ex.num_pairs(), static_cast<std::int64_t>(excluded.size()) +
                                (excluded.count({0, 1199}) ? 0 : 1));
  for (int i = 0; i < 1200; ++i)
    EXPECT_TRUE(std::is_sorted(ex.partners(i), ex.partners(i) + ex.degree(i)));
  std::vector<IndexPair> expect;
  for (const IndexPair& p : all)
    if (!excluded.count({p.i, p.j})) expect.push_back(p);
  EXPECT_TRUE(find_close_pairs(X, cutoff, &ex) == expect);
  EXPECT_TRUE(ex.excluded(all[0].j, all[0].i));
  EXPECT_FALSE(ex.excluded(-1, 3));
  EXPECT_FALSE(ex.excluded(3, 5000));

  // A broken bond: removed from the list, the pair is found again.
  ASSERT_TRUE(ex.remove(all[0].j, all[0].i));
  EXPECT_FALSE(ex.remove(all[0].i, all[0].j));
  EXPECT_FALSE(ex.excluded(all[0].i, all[0].j));
  const auto after = find_close_pairs(X, cutoff, &ex);
  EXPECT_EQ(after.size(), expect.size() + 1);
  EXPECT_TRUE(std::binary_search(after.begin(), after.end(), all[0]));

  // Predicate on top of the list.
  const PairPredicate odd_sum = [](int i, int j) { return (i + j) % 2 == 1; };
  std::vector<IndexPair> expect2;
  for (const IndexPair& p : after)
    if ((p.i + p.j) % 2 == 0) expect2.push_back(p);
  EXPECT_TRUE(find_close_pairs(X, cutoff, &ex, odd_sum) == expect2);
  EXPECT_THROW(ExclusionList::from_pairs(10, {{0, 10}}), std::out_of_range);
}

TEST(BroadPhase, DeterministicAcrossThreadCountsAndReuse) {
  const Eigen::Matrix3Xd X = jittered_sheet(300, 200, 1.0, 13);
  PairFinder finder;
#ifdef _OPENMP
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto one = finder.find(X, 1.2);
  omp_set_num_threads(2);
  const auto two = finder.find(X, 1.2);
  omp_set_num_threads(saved);
  EXPECT_TRUE(one == two);
#else
  const auto one = finder.find(X, 1.2);
#endif
  EXPECT_TRUE(std::is_sorted(one.begin(), one.end()));
  EXPECT_TRUE(std::adjacent_find(one.begin(), one.end()) == one.end());
  EXPECT_TRUE(finder.find(X, 1.2) == one);  // scratch reuse gives the same answer
  EXPECT_GT(one.size(), 100000u);
}

TEST(VerletList, RebuildCriterionIsHalfTheSkin) {
  const Eigen::Matrix3Xd X0 = random_box(500, {6, 6, 6}, 17);
  VerletList v(1.0, 0.4);
  EXPECT_TRUE(v.needs_rebuild(X0));
  EXPECT_TRUE(v.update(X0));
  EXPECT_EQ(v.rebuilds(), 1);
  EXPECT_TRUE(v.pairs() == brute_force(X0, 1.4));
  EXPECT_FALSE(v.update(X0));
  Eigen::Matrix3Xd X = X0;
  X(0, 42) += 0.19;  // below skin/2
  EXPECT_NEAR(v.max_displacement(X), 0.19, 1e-15);
  EXPECT_FALSE(v.update(X));
  X(1, 7) -= 0.21;  // beyond skin/2
  EXPECT_TRUE(v.needs_rebuild(X));
  EXPECT_TRUE(v.update(X));
  EXPECT_EQ(v.rebuilds(), 2);
  EXPECT_NEAR(v.max_displacement(X), 0.0, 0.0);
  v.invalidate();
  EXPECT_TRUE(v.update(X));
  Eigen::Matrix3Xd smaller = X.leftCols(400);
  EXPECT_TRUE(v.needs_rebuild(smaller));
  EXPECT_THROW(VerletList(0.0, 0.1), std::invalid_argument);
  EXPECT_THROW(VerletList(1.0, -0.1), std::invalid_argument);
}

TEST(VerletList, MeasuredUpdateTakesTheSameDecisionsAsUpdate) {
  // a random walk followed by two lists: one measures the displacement itself (update), the other
  // is told the caller's measurement (update_measured); they rebuild at the same steps
  Eigen::Matrix3Xd X = random_box(600, {6, 6, 6}, 29);
  VerletList a(1.0, 0.3), b(1.0, 0.3);
  EXPECT_FALSE(b.built_for(X.cols()));
  EXPECT_TRUE(b.update_measured(0.0, X));  // never built: rebuilds whatever it is told
  EXPECT_TRUE(a.update(X));
  std::mt19937 rng(31);
  std::normal_distribution<double> g(0.0, 0.03);
  int rebuilds = 0;
  for (int step = 0; step < 80; ++step) {
    for (Eigen::Index k = 0; k < X.cols(); ++k)
      for (int c = 0; c < 3; ++c) X(c, k) += g(rng);
    ASSERT_TRUE(b.built_for(X.cols()));
    const double max2 = (X - b.reference()).colwise().squaredNorm().maxCoeff();
    const bool ra = a.update(X);
    ASSERT_EQ(ra, b.update_measured(max2, X)) << "step " << step;
    ASSERT_TRUE(a.pairs() == b.pairs());
    rebuilds += ra ? 1 : 0;
  }
  EXPECT_GT(rebuilds, 3);  // the walk crossed the criterion several times
  EXPECT_LT(rebuilds, 80);
  b.invalidate();
  EXPECT_FALSE(b.built_for(X.cols()));
  EXPECT_TRUE(b.update_measured(0.0, X));
  EXPECT_TRUE(b.update_measured(0.0, X.leftCols(500)));  // another number of points
}

TEST(VerletList, NeverMissesAPairBetweenRebuilds) {
  // Random walk of all points; at every step each true pair within the cutoff is listed.
  Eigen::Matrix3Xd X = random_box(800, {7, 7, 7}, 19);
  const double cutoff = 1.0, skin = 0.3;
  VerletList v(cutoff, skin);
  std::mt19937 rng(23);
  std::normal_distribution<double> g(0.0, 0.02);
  for (int step = 0; step < 60; ++step) {
    v.update(X);
    const auto truth = brute_force(X, cutoff);
    const auto& listed = v.pairs();
    for (const IndexPair& p : truth)
      ASSERT_TRUE(std::binary_search(listed.begin(), listed.end(), p)) << "step " << step;
    for (Eigen::Index j = 0; j < X.cols(); ++j)
      for (int a = 0; a < 3; ++a) X(a, j) += g(rng);
  }
  EXPECT_GT(v.rebuilds(), 2);
  EXPECT_LT(v.rebuilds(), 60);
}

TEST(VerletList, BrokenBondIsIncludedWithoutRebuild) {
  Eigen::Matrix3Xd X(3, 3);
  X << 0.0, 0.5, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0;
  ExclusionList ex = ExclusionList::from_pairs(3, {{0, 1}});
  VerletList v(1.0, 0.2);
  v.update(X, &ex);
  EXPECT_TRUE(v.pairs().empty());
  ASSERT_TRUE(ex.remove(0, 1));
  v.include_pair(1, 0);
  ASSERT_EQ(v.pairs().size(), 1u);
  EXPECT_EQ(v.pairs()[0], (IndexPair{0, 1}));
  EXPECT_FALSE(v.update(X, &ex));  // no rebuild needed
  v.invalidate();
  v.update(X, &ex);                // and a rebuild now finds it by itself
  ASSERT_EQ(v.pairs().size(), 1u);
  EXPECT_THROW(v.include_pair(2, 2), std::invalid_argument);
}

// Included pairs are merged in order: the list stays sorted by (i, j), which the lattice's
// owner-computes force kernel relies on (lattice/forces.hpp).
TEST(VerletList, IncludedPairsKeepTheListSorted) {
  Eigen::Matrix3Xd X(3, 6);
  X << 0.0, 0.4, 0.8, 1.2, 1.6, 2.0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0;
  // a chain of bonds 0-1-2-3-4-5 excluded; non-bonded neighbours within 1.2 listed
  ExclusionList ex = ExclusionList::from_pairs(6, {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 5}});
  VerletList v(1.0, 0.2);
  v.update(X, &ex);
  ASSERT_FALSE(v.pairs().empty());
  ASSERT_TRUE(ex.remove(3, 4));
  ASSERT_TRUE(ex.remove(0, 1));
  v.include_pairs({{4, 3}, {0, 1}});
  EXPECT_TRUE(std::is_sorted(v.pairs().begin(), v.pairs().end()));
  EXPECT_TRUE(std::binary_search(v.pairs().begin(), v.pairs().end(), IndexPair{0, 1}));
  EXPECT_TRUE(std::binary_search(v.pairs().begin(), v.pairs().end(), IndexPair{3, 4}));
  v.include_pair(2, 1);
  EXPECT_TRUE(std::is_sorted(v.pairs().begin(), v.pairs().end()));
  // a saved state with pairs out of order is put in order on restore
  VerletList::State st = v.state();
  std::reverse(st.pairs.begin(), st.pairs.end());
  VerletList w(1.0, 0.2);
  w.restore(st);
  EXPECT_EQ(w.pairs(), v.pairs());
}

TEST(BroadPhase, RebuildOf400kPointSheetIsFast) {
  // 1000 x 400 points at spacing 1 (a 1000h x 400h sheet at ~1 site per h^2), cutoff h + skin.
  const Eigen::Matrix3Xd X = jittered_sheet(1000, 400, 1.0, 29);
  // Bonds: the 4 lattice neighbours, excluded as in the lattice solver.
  std::vector<IndexPair> bonds;
  for (int iy = 0; iy < 400; ++iy)
    for (int ix = 0; ix < 1000; ++ix) {
      const int j = iy * 1000 + ix;
      if (ix + 1 < 1000) bonds.push_back({j, j + 1});
      if (iy + 1 < 400) bonds.push_back({j, j + 1000});
    }
  const ExclusionList ex = ExclusionList::from_pairs(400000, bonds);
  VerletList v(1.0, 0.2);
  v.update(X, &ex);  // warm-up (first touch of the scratch memory)
  v.invalidate();
  const auto t0 = std::chrono::steady_clock::now();
  v.update(X, &ex);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[ info ] 400k-point rebuild: %.3f s, %zu pairs\n", secs, v.pairs().size());
  EXPECT_LT(secs, 1.0);
  // Spot check against brute force for a sample of points.
  std::mt19937 rng(31);
  std::uniform_int_distribution<int> pick(0, 399999);
  const double r2 = 1.2 * 1.2;
  for (int s = 0; s < 20; ++s) {
    const int i = pick(rng);
    std::vector<int> truth, listed;
    for (int j = 0; j < 400000; ++j)
      if (j != i && (X.col(i) - X.col(j)).squaredNorm() < r2 && !ex.excluded(i, j)) truth.push_back(j);
    for (const IndexPair& p : v.pairs()) {
      if (p.i == i) listed.push_back(p.j);
      if (p.j == i) listed.push_back(p.i);
    }
    std::sort(listed.begin(), listed.end());
    EXPECT_TRUE(truth == listed) << "point " << i;
  }
}

}  // namespace
}  // namespace tearlab::contact
