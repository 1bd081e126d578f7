// Tests of validation/path_metrics and validation/force_metrics on synthetic inputs with known
// answers: a noisy sine path (wavelength, amplitude, side changes), a triangle-wave path, two
// diverging cracks w = c x^p (width and power-law fit), n radial cracks (petals and angles), a
// sawtooth force (period), and Γ from an energy budget. Inputs go through the CSV files.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "synthetic.hpp"
#include "validation/crack_fronts.hpp"
#include "validation/force_metrics.hpp"
#include "validation/path_metrics.hpp"

namespace tearlab::validation {
namespace {

using testing::add_band;
using testing::add_outliers;
using testing::cylinder_setup;
using testing::Geometry;
using testing::kPi;
using testing::write_crack_path;
using testing::write_history;

class MetricsTest : public testing::TempDirTest {
 protected:
  /// Write `pts` to crack_path.csv, read them back, extract the fronts.
  CrackFronts fronts_via_csv(const std::vector<CrackPoint>& pts, const Geometry& s, const Options& o) {
    write_crack_path(dir_ / "crack_path.csv", pts);
    return extract_crack_fronts(read_crack_points(dir_ / "crack_path.csv"), path_frame(s), o);
  }
};

TEST_F(MetricsTest, NoisySinePathGivesWavelengthAmplitudeAndSideChanges) {
  const double A = 15.0, lambda = 80.0;
  std::mt19937 rng(2024);
  std::vector<CrackPoint> pts;
  add_band(pts, rng, [&](double x) { return A * std::sin(2.0 * kPi * x / lambda); }, 50.0, 300.0);
  add_outliers(pts, rng, 15, 0.0, 320.0, -40.0, 40.0);
  const Geometry s = cylinder_setup();
  const Options o = resolve(Options{}, s);
  const CrackFronts f = fronts_via_csv(pts, s, o);
  ASSERT_GE(f.cracks.size(), 1u);
  const auto mp = main_path(f.cracks, o.join_overlap);
  const OscillationMetrics m = oscillation_metrics(mp, o.transient_length, o.side_hysteresis, s.tool_diameter);
  ASSERT_TRUE(m.valid);
  // zero crossings of the sine in (50, 300): x = 80, 120, ..., 280, i.e. s = x - 24
  EXPECT_EQ(m.side_changes_total, 6);
  EXPECT_EQ(m.side_changes, 6);  // window starts at s_first + D = 51
  ASSERT_EQ(m.crossings.size(), 6u);
  for (std::size_t k = 0; k < m.crossings.size(); ++k)
    EXPECT_NEAR(m.crossings[k], 80.0 + 40.0 * static_cast<double>(k) - 24.0, 1.0) << "crossing " << k;
  EXPECT_NEAR(m.wavelength, lambda, 0.02 * lambda);
  EXPECT_NEAR(m.amplitude, A, 0.04 * A);
  EXPECT_NEAR(m.wavelength_over_D, lambda / 25.0, 0.02 * lambda / 25.0);
  EXPECT_NEAR(m.amplitude_over_D, A / 25.0, 0.04 * A / 25.0);
  ASSERT_EQ(m.peaks.size(), 5u);
  for (std::size_t k = 1; k < m.peaks.size(); ++k) EXPECT_LT(m.peaks[k] * m.peaks[k - 1], 0.0);  // alternating
  EXPECT_NEAR(m.rms_offset, A / std::sqrt(2.0), 0.05 * A);
  EXPECT_NEAR(m.mean_offset, 0.0, 1.5);
}

TEST_F(MetricsTest, TriangleWavePathAmplitudeWithinBinResolution) {
  // sawtooth-like crack path (ARR 2005): triangle wave of amplitude 10, wavelength 60
  const double A = 10.0, lambda = 60.0;
  auto tri = [&](double x) {
    const double ph = x / lambda - std::floor(x / lambda);  // [0, 1)
    return A * (ph < 0.25 ? 4.0 * ph : ph < 0.75 ? 2.0 - 4.0 * ph : 4.0 * ph - 4.0);
  };
  std::mt19937 rng(99);
  std::vector<CrackPoint> pts;
  add_band(pts, rng, tri, 45.0, 300.0);
  const Geometry s = cylinder_setup();
  const Options o = resolve(Options{}, s);
  const auto mp = main_path(fronts_via_csv(pts, s, o).cracks, o.join_overlap);
  const OscillationMetrics m = oscillation_metrics(mp, o.transient_length, o.side_hysteresis, s.tool_diameter);
  ASSERT_TRUE(m.valid);
  // crossings at x = 60, 90, ..., 300 minus the end: 60k + {0, 30}; window s >= 21 + 25 -> x >= 70
  EXPECT_EQ(m.side_changes_total, 8);  // x = 60, 90, ..., 270
  EXPECT_EQ(m.side_changes, 7);        // x = 90, ..., 270
  EXPECT_NEAR(m.wavelength, lambda, 0.02 * lambda);
  // a sharp peak is cut by the bin median by up to slope × bin/4 = (4A/λ)(2.5/4) = 0.42
  EXPECT_NEAR(m.amplitude, A, 0.08 * A);
}

TEST_F(MetricsTest, StraightPathHasNoSideChanges) {
  std::mt19937 rng(1);
  std::vector<CrackPoint> pts;
  add_band(pts, rng, [](double x) { return 0.6 + 0.4 * std::sin(x / 7.0); }, 40.0, 300.0);  // wiggle < δ
  const Geometry s = cylinder_setup();
  const Options o = resolve(Options{}, s);
  const auto mp = main_path(fronts_via_csv(pts, s, o).cracks, o.join_overlap);
  const OscillationMetrics m = oscillation_metrics(mp, o.transient_length, o.side_hysteresis, s.tool_diameter);
  EXPECT_FALSE(m.valid);
  EXPECT_EQ(m.side_changes_total, 0);
  EXPECT_TRUE(std::isnan(m.wavelength));
  EXPECT_LT(m.max_offset, 2.0);
  EXPECT_NEAR(m.mean_offset, 0.6, 0.3);
}

TEST_F(MetricsTest, DivergingCracksGiveTongueWidthAndPowerLaw) {
  // y = ±(c/2) x'^p with x' = x - 60: w = c x'^p, c = 1.2, p = 3/4 (the PRL's law)
  const double c = 1.2, p = 0.75, x0 = 60.0;
  std::mt19937 rng(8);
  std::vector<CrackPoint> pts;
  add_band(pts, rng, [&](double x) { return 0.5 * c * std::pow(x - x0, p); }, x0, 300.0);
  add_band(pts, rng, [&](double x) { return -0.5 * c * std::pow(x - x0, p); }, x0, 300.0);
  add_outliers(pts, rng, 10, 0.0, 320.0, -40.0, 40.0);
  const Geometry s = cylinder_setup();
  const Options o = resolve(Options{}, s);
  const CrackFronts f = fronts_via_csv(pts, s, o);
  const TongueMetrics t = tongue_metrics(f.cracks, o.tongue_origin, o.tongue_min_width);
  ASSERT_TRUE(t.valid);
  EXPECT_NEAR(t.origin, x0 - 24.0, 0.3);
  EXPECT_GT(t.two_front_fraction, 0.9);
  EXPECT_GT(f.cracks[static_cast<std::size_t>(t.upper)].mean_n, f.cracks[static_cast<std::size_t>(t.lower)].mean_n);
  ASSERT_EQ(t.x.size(), t.w.size());
  ASSERT_GT(t.x.size(), 80u);
  for (std::size_t k = 0; k < t.x.size(); ++k)
    if (t.x[k] > 10.0) {
      EXPECT_NEAR(t.w[k], c * std::pow(t.x[k], p), 1.2) << "x = " << t.x[k];
    }
  EXPECT_NEAR(t.exponent, p, 0.02);
  EXPECT_NEAR(t.prefactor, c, 0.10 * c);  // log c = mean(log w) - p mean(log x): δc/c ≈ 4.5 δp
  EXPECT_GT(t.r2, 0.999);
  EXPECT_NEAR(t.prefactor_34, c, 0.02 * c);
  EXPECT_NEAR(t.max_width, c * std::pow(240.0, p), 2.0);
  // a given origin is used as is
  const TongueMetrics t2 = tongue_metrics(f.cracks, 20.0, o.tongue_min_width);
  EXPECT_DOUBLE_EQ(t2.origin, 20.0);
  EXPECT_NEAR(t2.x.front(), t.x.front() + t.origin - 20.0, 1e-9);
}

TEST_F(MetricsTest, CracksFromNotchCornersAreTwoClusters) {
  // two cracks from the corners of a 27 h notch, w = 27 + 0.5 x', as two separate clusters
  std::mt19937 rng(4);
  std::vector<CrackPoint> pts;
  add_band(pts, rng, [](double x) { return 13.5 + 0.25 * (x - 37.5); }, 37.5, 150.0);
  add_band(pts, rng, [](double x) { return -13.5 - 0.25 * (x - 37.5); }, 37.5, 150.0);
  const Geometry s = cylinder_setup();
  const Options o = resolve(Options{}, s);
  const CrackFronts f = fronts_via_csv(pts, s, o);
  EXPECT_EQ(f.clusters.size(), 2u);
  ASSERT_EQ(f.cracks.size(), 2u);
  EXPECT_EQ(f.cracks[0].side, 0);
  const TongueMetrics t = tongue_metrics(f.cracks, o.tongue_origin, o.tongue_min_width);
  ASSERT_TRUE(t.valid);
  EXPECT_GT(t.two_front_fraction, 0.95);
  EXPECT_NEAR(t.width_at_start, 27.0 + 0.5 * t.x.front(), 1.0);
  for (std::size_t k = 0; k < t.x.size(); ++k) EXPECT_NEAR(t.w[k], 27.0 + 0.5 * t.x[k], 1.0);
}

class PetalTest : public testing::TempDirTest, public ::testing::WithParamInterface<int> {};

TEST_P(PetalTest, RadialLinesGivePetalsAndAngles) {
  const int n = GetParam();
  const double offset = 20.0, R = 35.0;
  const Eigen::Vector2d a(50.0, 0.0);
  std::mt19937 rng(100 + static_cast<unsigned>(n));
  std::uniform_real_distribution<double> u01(0.0, 1.0), uj(-0.7, 0.7);
  std::vector<CrackPoint> pts;
  std::vector<double> expected;
  for (int k = 0; k < n; ++k) {
    const double th = (offset + 360.0 * k / n) * kPi / 180.0;
    expected.push_back(offset + 360.0 * k / n);
    const Eigen::Vector2d e(std::cos(th), std::sin(th)), t(-std::sin(th), std::cos(th));
    for (double r = 2.0; r < R; r += 0.25) {
      const Eigen::Vector2d q = a + (r + 0.25 * u01(rng)) * e + uj(rng) * t;
      pts.push_back(CrackPoint{q.x(), q.y(), 0.0, r / 0.02, r, 1});
    }
  }
  for (int i = 0; i < 60; ++i) {  // the central hole, all broken
    const double r = 4.0 * std::sqrt(u01(rng)), th = 2.0 * kPi * u01(rng);
    pts.push_back(CrackPoint{a.x() + r * std::cos(th), a.y() + r * std::sin(th), 0.0, 0.0, 0.0, 2});
  }
  testing::add_outliers(pts, rng, 8, 0.0, 100.0, -50.0, 50.0);
  write_crack_path(dir_ / "crack_path.csv", pts);
  const auto back = read_crack_points(dir_ / "crack_path.csv");

  Geometry s;
  s.sheet_length = s.sheet_width = 100.0;
  s.tool_start = Eigen::Vector3d(50.0, 0.0, 5.0);
  s.tool_direction = Eigen::Vector3d(0.0, 0.0, -1.0);
  const Options o = resolve(Options{}, s);
  const PetalMetrics pm = petal_metrics(back, a, s.thickness, o);
  ASSERT_TRUE(pm.valid);
  ASSERT_EQ(pm.count, n);
  EXPECT_GT(pm.r_min, 4.0);  // the hole is left out
  for (int k = 0; k < n; ++k) {
    EXPECT_NEAR(pm.angles_deg[static_cast<std::size_t>(k)], expected[static_cast<std::size_t>(k)], 2.0);
    // the tip is the outermost linked point: a stray bond within link_distance of it extends it
    EXPECT_GT(pm.tip_radius[static_cast<std::size_t>(k)], R - 1.0);
    EXPECT_LT(pm.tip_radius[static_cast<std::size_t>(k)], R + 0.25 + o.link_distance);
  }
  EXPECT_LT(pm.spacing_deviation_deg, 3.0);
}

INSTANTIATE_TEST_SUITE_P(Counts, PetalTest, ::testing::Values(3, 4, 5, 6));

TEST(TipLead, TipAheadOfTheToolAndDamageAtTheClampsIgnored) {
  // a tool of D = 10 h from s = 0; its leading edge at u + 5. Bonds break 3 h ahead of it
  // (three a step, across the path), and one bond at the clamp far ahead breaks first
  PathFrame frame;
  const double D = 10.0;
  std::vector<CrackPoint> pts;
  pts.push_back(CrackPoint{150.0, 20.0, 0.0, 0.0, 0.0, 1});  // |n| = 20 > D: not the tip
  for (int u = 0; u <= 100; ++u)
    for (double n : {-1.0, 0.0, 1.0}) pts.push_back(CrackPoint{u + 5.0 + 3.0 + 0.1 * n, n, 0.0, u / 0.02, double(u), 1});
  const TipLead t = tip_lead(pts, frame, D);
  ASSERT_TRUE(t.valid);
  // each step's three bonds lead by 2.9, 3.0, 3.1 h (the last step's tip is 1 h behind theirs)
  EXPECT_NEAR(t.median, 3.0, 1e-12);
  EXPECT_NEAR(t.p10, 2.9, 1e-12);
  EXPECT_NEAR(t.p90, 3.1, 1e-12);
  EXPECT_NEAR(t.median_over_D, 0.3, 1e-12);
  EXPECT_GE(t.samples, 180u);  // the last 60 % of the travel
  EXPECT_LE(t.samples, 186u);
  // a tip that lags: the tool's flank cuts (lead -4 h)
  for (auto& p : pts) p.x -= 7.0;
  EXPECT_NEAR(tip_lead(pts, frame, D).median, -4.0, 1e-12);
  EXPECT_FALSE(tip_lead(pts, frame, 0.0).valid);
  EXPECT_FALSE(tip_lead({}, frame, D).valid);
}

TEST(Period, SawtoothForceGivesItsPeriod) {
  const double P = 12.8;
  std::vector<double> u, f;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> un(-0.03, 0.03);
  for (int i = 0; i <= 400; ++i) {
    u.push_back(0.5 * i);
    const double ph = u.back() / P - std::floor(u.back() / P);
    f.push_back(1.0 + 0.01 * u.back() + 0.5 * ph + un(rng));  // with a slow rise (detrended)
  }
  const PeriodEstimate pe = dominant_period(u, f, 10.0, 0.3, 3.0);
  EXPECT_NEAR(pe.period, P, 0.02 * P);
  EXPECT_TRUE(pe.periodic);
  EXPECT_GT(pe.periodicity, 0.7);
  EXPECT_NEAR(pe.spacing, 0.5, 1e-12);
  EXPECT_NEAR(pe.window, 190.0, 1e-9);
  EXPECT_NEAR(pe.periods_in_window, 190.0 / P, 0.5);
}

TEST(Period, SineIrregularSamplingAndNoise) {
  const double P = 17.3;
  std::vector<double> u, f;
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> ud(0.3, 0.7), un(-1.0, 1.0);
  for (double x = 0.0; x < 300.0; x += ud(rng)) {
    u.push_back(x);
    f.push_back(std::sin(2.0 * kPi * x / P));
  }
  EXPECT_NEAR(dominant_period(u, f, 0.0, 0.3, 3.0).period, P, 0.01 * P);
  // white noise: no periodic signal
  std::vector<double> noise;
  for (std::size_t i = 0; i < u.size(); ++i) noise.push_back(un(rng));
  EXPECT_FALSE(dominant_period(u, noise, 0.0, 0.3, 3.0).periodic);
  // too few samples, or a constant: undefined
  EXPECT_TRUE(std::isnan(dominant_period({0, 1, 2, 3}, {0, 1, 0, 1}, 0.0, 0.3, 3.0).period));
  EXPECT_TRUE(std::isnan(dominant_period(u, std::vector<double>(u.size(), 2.0), 0.0, 0.3, 3.0).period));
  // a single period in the window: found but not "periodic"
  std::vector<double> us, fs;
  for (int i = 0; i < 60; ++i) {
    us.push_back(0.5 * i);
    fs.push_back(std::sin(2.0 * kPi * us.back() / 12.0));
  }
  const PeriodEstimate short_run = dominant_period(us, fs, 0.0, 0.3, 3.0);
  EXPECT_FALSE(short_run.periodic);
}

class ForceTest : public testing::TempDirTest {};

TEST_F(ForceTest, SawtoothHistoryThroughCsv) {
  const double P = 12.8;
  write_history(dir_ / "history.csv", 200.0, 0.5, testing::sawtooth_force(P, 0.02, 9), 10.0, 5.0);
  const History h = read_history(dir_ / "history.csv");
  ASSERT_EQ(h.rows(), 401u);
  EXPECT_DOUBLE_EQ(h.E_fracture_end, 10.0);
  EXPECT_DOUBLE_EQ(h.W_plastic_end, 5.0);
  const ForceMetrics fm = force_metrics(h, Eigen::Vector3d::UnitX(), 25.0, 0.3, 3.0);
  EXPECT_NEAR(fm.window_from, 25.0, 1e-9);
  EXPECT_NEAR(fm.window_to, 200.0, 1e-9);
  EXPECT_NEAR(fm.mean_push, 1.25, 0.02);          // pushing force is positive (reaction -F·d)
  EXPECT_NEAR(fm.peak_push, 1.5, 0.03);
  EXPECT_NEAR(fm.min_push, 1.0, 0.03);
  EXPECT_NEAR(fm.std_push, 0.5 / std::sqrt(12.0), 0.01);  // sawtooth: (range)/sqrt(12)
  EXPECT_NEAR(fm.mean_magnitude, 1.25, 0.02);
  EXPECT_NEAR(fm.period.period, P, 0.02 * P);
  EXPECT_TRUE(fm.period.periodic);
  // the pushing force of a tool moving along -z is +F_z
  const ForceMetrics down = force_metrics(h, -Eigen::Vector3d::UnitZ(), 0.0, 0.3, 3.0);
  EXPECT_NEAR(down.mean_push, 0.0, 1e-12);
}

TEST_F(ForceTest, MissingColumnsAreReported) {
  {
    io::CsvWriter w(dir_ / "history.csv", {{"time", "h/c"}, {"force_x", "E h^2"}});
    w.write_row({0.0, 1.0});
  }
  EXPECT_THROW(read_history(dir_ / "history.csv"), std::runtime_error);
  {
    io::CsvWriter w(dir_ / "history.csv",
                    {{"tool_displacement", "h"}, {"force_x", "E h^2"}, {"force_y", "E h^2"}, {"force_z", "E h^2"}});
    w.write_row({0.0, -1.0, 0.0, 0.0});
  }
  const History h = read_history(dir_ / "history.csv");
  EXPECT_TRUE(std::isnan(h.E_fracture_end));
  const Toughness t = toughness(h, 100.0, 1.0);
  EXPECT_TRUE(std::isnan(t.Gamma));
  {  // the FEM's history names its fracture account E_deleted
    io::CsvWriter w(dir_ / "history.csv", {{"tool_displacement", "h"},
                                          {"force_x", "E h^2"},
                                          {"force_y", "E h^2"},
                                          {"force_z", "E h^2"},
                                          {"E_deleted", "E h^3"}});
    w.write_row({0.0, -1.0, 0.0, 0.0, 0.0});
    w.write_row({1.0, -1.0, 0.0, 0.0, 7.5});
  }
  EXPECT_DOUBLE_EQ(read_history(dir_ / "history.csv").E_fracture_end, 7.5);
  EXPECT_NEAR(toughness(read_history(dir_ / "history.csv"), 100.0, 1.0).Gamma, 0.075, 1e-12);
}

TEST_F(ForceTest, ToughnessFromEnergyBudgetAndCrackLength) {
  // a straight crack 200 h long; E_fracture = 24, W_plastic = 6 -> Γ = 30 / (200 h) = 0.15 E h
  std::mt19937 rng(12);
  std::vector<CrackPoint> pts;
  add_band(pts, rng, [](double) { return 0.3; }, 40.0, 240.0);
  write_crack_path(dir_ / "crack_path.csv", pts);
  write_history(dir_ / "history.csv", 216.0, 0.5, testing::flat_force, 24.0, 6.0);
  const Geometry s = cylinder_setup();
  const Options o = resolve(Options{}, s);
  const CrackFronts f = extract_crack_fronts(read_crack_points(dir_ / "crack_path.csv"), path_frame(s), o);
  ASSERT_EQ(f.cracks.size(), 1u);
  const Toughness t = toughness(read_history(dir_ / "history.csv"), f.cracks[0].length, s.thickness);
  EXPECT_NEAR(t.crack_length, 200.0, 0.02 * 200.0);
  EXPECT_NEAR(t.Gamma, 0.15, 0.03 * 0.15);
  EXPECT_NEAR(t.Gamma_fracture, 0.12, 0.03 * 0.12);
  EXPECT_NEAR(t.plastic_fraction, 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(t.dissipated, 30.0);
  // Γ per unit area: a sheet twice as thick halves it
  EXPECT_NEAR(toughness(read_history(dir_ / "history.csv"), 200.0, 2.0).Gamma, 0.075, 1e-12);
}

}  // namespace
}  // namespace tearlab::validation
