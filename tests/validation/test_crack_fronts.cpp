// Tests of validation/crack_fronts: clustering, noise filter, bins and bands, one or two cracks
// per cluster, crack length, main path. Synthetic broken-bond sets with known geometry are
// written to crack_path.csv and read back through read_crack_points.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "synthetic.hpp"
#include "validation/crack_fronts.hpp"

namespace tearlab::validation {
namespace {

using testing::add_band;
using testing::add_outliers;
using testing::cylinder_setup;
using testing::Geometry;
using testing::kPi;
using testing::write_crack_path;

class CrackFrontsTest : public testing::TempDirTest {};

TEST(ConnectedComponents, LinksWithinDistanceOnly) {
  // a chain 0-1-2 with spacing 2.9 (< 3), a point 3.1 beyond its end, a far pair
  const std::vector<Eigen::Vector2d> xy = {{0, 0}, {2.9, 0}, {5.8, 0}, {8.9, 0}, {100, 100}, {100, 102}};
  const auto c = connected_components(xy, 3.0);
  ASSERT_EQ(c.size(), xy.size());
  EXPECT_EQ(c[0], c[1]);
  EXPECT_EQ(c[1], c[2]);
  EXPECT_NE(c[2], c[3]);
  EXPECT_EQ(c[4], c[5]);
  EXPECT_NE(c[0], c[4]);
  EXPECT_EQ(*std::max_element(c.begin(), c.end()), 2);
  // cells are link-sized: neighbours across a cell boundary and at negative coordinates link
  const std::vector<Eigen::Vector2d> neg = {{-0.1, -0.1}, {0.1, 0.1}, {-2.95, -0.1}};
  const auto cn = connected_components(neg, 3.0);
  EXPECT_EQ(cn[0], cn[1]);
  EXPECT_EQ(cn[0], cn[2]);
  EXPECT_THROW(connected_components(neg, 0.0), std::invalid_argument);
}

TEST(Resolve, DefaultsFollowTheGeometry) {
  Geometry s = cylinder_setup();
  const Options o = resolve(Options{}, s, 250.0);
  EXPECT_DOUBLE_EQ(o.link_distance, 3.0);
  EXPECT_DOUBLE_EQ(o.bin_width, 2.5);        // max(2 h, D/10), D = 25
  EXPECT_DOUBLE_EQ(o.band_gap, 3.0);         // link distance
  EXPECT_DOUBLE_EQ(o.join_overlap, 5.0);     // 2 bins
  EXPECT_DOUBLE_EQ(o.transient_length, 25.0);
  EXPECT_DOUBLE_EQ(o.side_hysteresis, 1.25);  // max(h, D/20)
  EXPECT_DOUBLE_EQ(o.tongue_min_width, 6.0);
  EXPECT_DOUBLE_EQ(o.force_transient, 25.0);
  EXPECT_TRUE(std::isnan(o.tongue_origin));
  // lengths in Options are multiples of h
  s.thickness = 2.0;
  const Options o2 = resolve(Options{}, s, 250.0);
  EXPECT_DOUBLE_EQ(o2.link_distance, 6.0);
  EXPECT_DOUBLE_EQ(o2.bin_width, 4.0);
  EXPECT_DOUBLE_EQ(o2.side_hysteresis, 2.0);
  s.thickness = 0.0;
  EXPECT_THROW(resolve(Options{}, s), std::invalid_argument);
  // a short run: the force transient is at most half the travel
  EXPECT_DOUBLE_EQ(resolve(Options{}, cylinder_setup(), 30.0).force_transient, 15.0);
}

TEST(PathFrameTest, RotatedToolPath) {
  Geometry s;
  s.tool_start = Eigen::Vector3d(10.0, 5.0, 0.0);
  s.tool_direction = Eigen::Vector3d(0.0, 2.0, 0.0);  // along +y, not normalised
  const PathFrame f = path_frame(s);
  EXPECT_NEAR(f.s(10.0, 15.0), 10.0, 1e-12);
  EXPECT_NEAR(f.n(7.0, 5.0), 3.0, 1e-12);  // e_z × e_y = -e_x
  const Eigen::Vector2d p = f.xy(10.0, 3.0);
  EXPECT_NEAR(p.x(), 7.0, 1e-12);
  EXPECT_NEAR(p.y(), 15.0, 1e-12);
  s.tool_direction = Eigen::Vector3d(0.0, 0.0, -1.0);  // perforation: the frame falls back to +x
  EXPECT_NEAR(path_frame(s).direction.x(), 1.0, 1e-12);
}

TEST_F(CrackFrontsTest, StraightBandIsOneCrackWithItsLength) {
  std::mt19937 rng(11);
  std::vector<CrackPoint> pts;
  add_band(pts, rng, [](double) { return 0.7; }, 40.0, 300.0);
  add_outliers(pts, rng, 12, 30.0, 310.0, -38.0, -10.0);  // isolated bonds away from the crack
  write_crack_path(dir_ / "crack_path.csv", pts);
  const auto back = read_crack_points(dir_ / "crack_path.csv");
  ASSERT_EQ(back.size(), pts.size());
  EXPECT_DOUBLE_EQ(back[5].x, pts[5].x);
  EXPECT_EQ(back[5].mode, pts[5].mode);

  const Geometry s = cylinder_setup();
  const Options o = resolve(Options{}, s);
  const CrackFronts f = extract_crack_fronts(back, path_frame(s), o);
  EXPECT_EQ(f.clusters.size(), 1u);
  EXPECT_GE(f.noise_points, 10u);  // (two outliers may have landed next to each other)
  ASSERT_EQ(f.cracks.size(), 1u);
  const Crack& c = f.cracks[0];
  EXPECT_EQ(c.side, 0);
  EXPECT_NEAR(c.s_min, 40.0 - 24.0, 0.1);
  EXPECT_NEAR(c.s_max, 300.0 - 24.0, 0.5);  // last point in [299.5, 300)
  EXPECT_NEAR(c.length, 260.0, 0.02 * 260.0);
  EXPECT_NEAR(c.mean_n, 0.7, 0.1);
  // one front point per 2.5 h bin, each at the band's median, and in s order
  EXPECT_NEAR(static_cast<double>(c.path.size()), 260.0 / 2.5, 2.0);
  for (std::size_t i = 0; i < c.path.size(); ++i) {
    EXPECT_NEAR(c.path[i].n, 0.7, 1.0);  // median of ~10 points of U(-1, 1): σ ≈ 0.3
    EXPECT_NEAR(c.path[i].x, c.path[i].s + 24.0, 1e-9);
    EXPECT_NEAR(c.path[i].tool_displacement, c.path[i].s, 1.0);
    if (i) {
      EXPECT_GT(c.path[i].s, c.path[i - 1].s);
    }
  }
  // labels: kept points 0, outliers -1
  EXPECT_EQ(std::count(f.label.begin(), f.label.end(), -1), static_cast<long>(f.noise_points));
}

TEST_F(CrackFrontsTest, OnlyNoiseGivesNoCrack) {
  std::mt19937 rng(3);
  std::vector<CrackPoint> pts;
  add_outliers(pts, rng, 40, 30.0, 310.0, -38.0, 38.0);
  // a small damaged patch: 75 points within 3 h × 1 h
  add_band(pts, rng, [](double) { return 20.0; }, 100.0, 103.0, 0.2, 5, 0.5);
  const Geometry s = cylinder_setup();
  const CrackFronts f = extract_crack_fronts(pts, path_frame(s), resolve(Options{}, s));
  EXPECT_TRUE(f.cracks.empty());
  EXPECT_EQ(f.noise_points, pts.size());
  EXPECT_GE(f.clusters_found, 30u);
  EXPECT_TRUE(extract_crack_fronts({}, path_frame(s), resolve(Options{}, s)).cracks.empty());
}

TEST_F(CrackFrontsTest, DivergingCracksFromOnePointAreSplitIntoTwo) {
  // y = ±0.6 (x - 60)^{3/4}: one connected cluster (the fronts meet at the apex)
  std::mt19937 rng(5);
  std::vector<CrackPoint> pts;
  add_band(pts, rng, [](double x) { return 0.6 * std::pow(x - 60.0, 0.75); }, 60.0, 300.0);
  add_band(pts, rng, [](double x) { return -0.6 * std::pow(x - 60.0, 0.75); }, 60.0, 300.0);
  const Geometry s = cylinder_setup();
  const CrackFronts f = extract_crack_fronts(pts, path_frame(s), resolve(Options{}, s));
  ASSERT_EQ(f.clusters.size(), 1u);
  EXPECT_EQ(f.clusters[0].cracks, 2);
  EXPECT_EQ(f.clusters[0].max_bands, 2u);
  ASSERT_EQ(f.cracks.size(), 2u);
  const Crack& a = f.cracks[0].side > 0 ? f.cracks[0] : f.cracks[1];
  const Crack& b = f.cracks[0].side > 0 ? f.cracks[1] : f.cracks[0];
  EXPECT_EQ(a.side, 1);
  EXPECT_EQ(b.side, -1);
  for (const auto& p : a.path)
    if (p.s - 36.0 > 10.0) {
      EXPECT_NEAR(p.n, 0.6 * std::pow(p.s - 36.0, 0.75), 1.0) << "s = " << p.s;
    }
  for (const auto& p : b.path)
    if (p.s - 36.0 > 10.0) {
      EXPECT_NEAR(p.n, -0.6 * std::pow(p.s - 36.0, 0.75), 1.0) << "s = " << p.s;
    }
  // arc length of y = 0.6 x^{3/4} over [0, 240] is ~ 245.6 h (numerical quadrature)
  double arc = 0.0;
  for (int i = 0; i < 240000; ++i) {
    const double x = (i + 0.5) * 1e-3;
    const double dy = 0.45 * std::pow(x, -0.25);
    arc += std::sqrt(1.0 + dy * dy) * 1e-3;
  }
  EXPECT_NEAR(a.length, arc, 0.03 * arc);
  EXPECT_NEAR(b.length, arc, 0.03 * arc);
}

TEST_F(CrackFrontsTest, MainPathJoinsPiecesOfOneCrack) {
  // a sine path broken by a 6 h gap (a dynamic burst): two clusters, one main path
  std::mt19937 rng(7);
  auto g = [](double x) { return 15.0 * std::sin(2.0 * kPi * x / 80.0); };
  std::vector<CrackPoint> pts;
  add_band(pts, rng, g, 50.0, 150.0);
  add_band(pts, rng, g, 156.0, 300.0);
  const Geometry s = cylinder_setup();
  const Options o = resolve(Options{}, s);
  const CrackFronts f = extract_crack_fronts(pts, path_frame(s), o);
  ASSERT_EQ(f.cracks.size(), 2u);
  const auto mp = main_path(f.cracks, o.join_overlap);
  EXPECT_EQ(mp.size(), f.cracks[0].path.size() + f.cracks[1].path.size());
  EXPECT_NEAR(mp.front().s, 50.0 - 24.0, 2.5);
  EXPECT_NEAR(mp.back().s, 300.0 - 24.0, 2.5);
  for (std::size_t i = 1; i < mp.size(); ++i) {
    EXPECT_GT(mp[i].s, mp[i - 1].s);
  }
  // parallel cracks are not joined
  std::vector<CrackPoint> two;
  add_band(two, rng, [](double) { return 15.0; }, 50.0, 300.0);
  add_band(two, rng, [](double) { return -15.0; }, 50.0, 300.0);
  const CrackFronts f2 = extract_crack_fronts(two, path_frame(s), o);
  ASSERT_EQ(f2.cracks.size(), 2u);
  EXPECT_EQ(main_path(f2.cracks, o.join_overlap).size(), f2.cracks[0].path.size());
}

}  // namespace
}  // namespace tearlab::validation
