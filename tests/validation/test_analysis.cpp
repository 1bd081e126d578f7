// End-to-end tests of validation/analysis and validation/morphology: synthetic run directories
// (crack_path.csv + history.csv in the solvers' formats) analysed by analyse_run, one per
// morphology label, and the JSON and flat-CSV outputs read back.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "io/csv_writer.hpp"
#include "io/json_summary.hpp"
#include "synthetic.hpp"
#include "validation/analysis.hpp"

namespace tearlab::validation {
namespace {

using nlohmann::json;
using testing::add_band;
using testing::add_outliers;
using testing::cylinder_setup;
using testing::Geometry;
using testing::kPi;
using testing::write_crack_path;
using testing::write_history;

class AnalysisTest : public testing::TempDirTest {
 protected:
  void write_run(const std::vector<CrackPoint>& pts, const std::function<Eigen::Vector3d(double)>& force,
                 double E_fracture, double W_plastic, double travel = 250.0) {
    write_crack_path(dir_ / "crack_path.csv", pts);
    write_history(dir_ / "history.csv", travel, 0.5, force, E_fracture, W_plastic);
  }
};

TEST_F(AnalysisTest, OscillatingCrackIsLabelledOscillatory) {
  std::mt19937 rng(21);
  std::vector<CrackPoint> pts;
  add_band(pts, rng, [](double x) { return 15.0 * std::sin(2.0 * kPi * x / 80.0); }, 50.0, 300.0);
  add_outliers(pts, rng, 20, 0.0, 320.0, -40.0, 40.0);
  write_run(pts, testing::sawtooth_force(80.0, 0.02, 1), 30.0, 0.0);
  const json j = analyse_run(dir_, cylinder_setup());
  EXPECT_EQ(j["morphology"]["label"], "oscillatory");
  EXPECT_EQ(j["morphology"]["code"], static_cast<int>(Morphology::oscillatory));
  EXPECT_NEAR(j["oscillation"]["wavelength"].get<double>(), 80.0, 1.6);
  EXPECT_NEAR(j["oscillation"]["amplitude"].get<double>(), 15.0, 0.6);
  EXPECT_EQ(j["oscillation"]["side_changes"], 6);
  EXPECT_EQ(j["cracks"]["count"], 1);
  EXPECT_TRUE(j["petals"].is_null());
  // the brittle force is a sawtooth of period λ/V in time, λ in tool travel
  EXPECT_NEAR(j["force"]["period"].get<double>(), 80.0, 1.6);
  EXPECT_EQ(j["force"]["period_method"], "autocorrelation of the pushing force vs tool displacement");
  // polylines: [x, y] pairs in the reference configuration
  const auto& poly = j["cracks"]["list"][0]["polyline"];
  ASSERT_GT(poly.size(), 50u);
  for (const auto& p : poly) {
    const double x = p[0].get<double>(), y = p[1].get<double>();
    EXPECT_NEAR(y, 15.0 * std::sin(2.0 * kPi * x / 80.0), 1.6) << "x = " << x;
  }
  // Γ = E_fracture / (ℓ h), ℓ = arc length of the sine (~ 1.29 × 250 h; polyline noise adds a few %)
  const double ell = j["toughness"]["crack_length"].get<double>();
  EXPECT_GT(ell, 1.25 * 250.0);
  EXPECT_LT(ell, 1.40 * 250.0);
  EXPECT_NEAR(j["toughness"]["Gamma"].get<double>(), 30.0 / ell, 1e-12);
}

TEST_F(AnalysisTest, StraightCrackIsLabelledStraight) {
  std::mt19937 rng(22);
  std::vector<CrackPoint> pts;
  add_band(pts, rng, [](double x) { return 0.8 + 0.05 * (x - 40.0) / 26.0; }, 40.0, 300.0);  // slight drift
  add_outliers(pts, rng, 20, 0.0, 320.0, -40.0, 40.0);
  write_run(pts, testing::flat_force, 26.0, 0.0);
  const json j = analyse_run(dir_, cylinder_setup());
  EXPECT_EQ(j["morphology"]["label"], "straight") << j["morphology"]["reason"];
  EXPECT_EQ(j["cracks"]["count"], 1);
  EXPECT_FALSE(j["oscillation"]["valid"].get<bool>());
  EXPECT_TRUE(j["oscillation"]["wavelength"].is_null());  // NaN is written as null
  EXPECT_NEAR(j["toughness"]["Gamma"].get<double>(), 0.1, 0.003);
  EXPECT_FALSE(j["force"]["periodic"].get<bool>());
}

TEST_F(AnalysisTest, SmallToolWiggleIsStillStraight) {
  // D = 10 h: a wiggle of amplitude 0.8 h that crosses the centre line is below max(0.1 D, δ)
  std::mt19937 rng(23);
  std::vector<CrackPoint> pts;
  add_band(pts, rng, [](double x) { return 1.6 * std::sin(2.0 * kPi * x / 30.0); }, 40.0, 300.0, 0.5, 2, 0.3);
  write_run(pts, testing::flat_force, 26.0, 0.0);
  Geometry s = cylinder_setup();
  s.tool_diameter = 10.0;
  Options o;
  o.side_hysteresis = 0.5;  // count the side changes, so that the amplitude rule decides
  const RunMetrics m = analyse_directory(dir_, s, o);
  EXPECT_GE(m.oscillation.side_changes, 10);
  EXPECT_NEAR(m.oscillation.amplitude, 1.6, 0.4);
  o.oscillation_min_amplitude = 0.2;  // A >= 2 h needed
  EXPECT_EQ(analyse_directory(dir_, s, o).morphology.label, Morphology::straight);
  o.oscillation_min_amplitude = 0.1;  // A >= 1 h: now it oscillates
  EXPECT_EQ(analyse_directory(dir_, s, o).morphology.label, Morphology::oscillatory);
}

TEST_F(AnalysisTest, TwoCracksAreATongueOrAConcertina) {
  std::mt19937 rng(24);
  std::vector<CrackPoint> pts;
  add_band(pts, rng, [](double x) { return 0.6 * std::pow(x - 40.0, 0.75); }, 40.0, 280.0);
  add_band(pts, rng, [](double x) { return -0.6 * std::pow(x - 40.0, 0.75); }, 40.0, 280.0);
  add_outliers(pts, rng, 20, 0.0, 320.0, -40.0, 40.0);

  // brittle-like budget and a flat force: a tongue
  write_run(pts, testing::flat_force, 40.0, 10.0);
  json j = analyse_run(dir_, cylinder_setup());
  EXPECT_EQ(j["morphology"]["label"], "two_crack_tongue") << j["morphology"]["reason"];
  EXPECT_EQ(j["cracks"]["count"], 2);
  EXPECT_NEAR(j["tongue"]["exponent"].get<double>(), 0.75, 0.02);
  EXPECT_NEAR(j["tongue"]["prefactor_34"].get<double>(), 1.2, 0.03);
  EXPECT_NEAR(j["tongue"]["c_theta"].get<double>(), 1.2, 0.03);
  EXPECT_GT(j["tongue"]["two_front_fraction"].get<double>(), 0.9);

  // plastic-dominated with a periodic force: a concertina; its fold numbers
  const double P = 12.8;
  write_run(pts, testing::sawtooth_force(P, 0.02, 3), 10.0, 40.0);
  const RunMetrics m = analyse_directory(dir_, cylinder_setup());
  EXPECT_EQ(m.morphology.label, Morphology::concertina) << m.morphology.reason;
  EXPECT_NEAR(m.concertina.fold_period_tool_travel, P, 0.02 * P);
  EXPECT_NEAR(m.concertina.tip_advance_ratio, 1.0, 0.05);  // the tips keep pace with the tool here
  EXPECT_NEAR(m.concertina.fold_wavelength, P, 0.06 * P);
  const double wbar = m.tongue.mean_width;
  EXPECT_NEAR(m.concertina.c_lambda, m.concertina.fold_wavelength / std::pow(wbar, 2.0 / 3.0), 1e-9);

  // periodic force but brittle budget: still a tongue
  write_run(pts, testing::sawtooth_force(P, 0.02, 3), 40.0, 5.0);
  EXPECT_EQ(analyse_directory(dir_, cylinder_setup()).morphology.label, Morphology::two_crack_tongue);
}

TEST_F(AnalysisTest, RadialCracksAreLabelledPetals) {
  const Eigen::Vector2d a(50.0, 0.0);
  std::mt19937 rng(25);
  std::uniform_real_distribution<double> uj(-0.6, 0.6);
  std::vector<CrackPoint> pts;
  for (int k = 0; k < 4; ++k) {
    const double th = (45.0 + 90.0 * k) * kPi / 180.0;
    const Eigen::Vector2d e(std::cos(th), std::sin(th)), t(-std::sin(th), std::cos(th));
    for (double r = 1.0; r < 30.0; r += 0.3) {
      const Eigen::Vector2d q = a + r * e + uj(rng) * t;
      pts.push_back(CrackPoint{q.x(), q.y(), 0.0, 0.0, r, 1});
    }
  }
  write_run(pts, [](double) { return Eigen::Vector3d(0.0, 0.0, 1.0); }, 20.0, 30.0, 40.0);
  Geometry s;
  s.sheet_length = s.sheet_width = 100.0;
  s.tool_start = Eigen::Vector3d(50.0, 0.0, 5.0);
  s.tool_direction = Eigen::Vector3d(0.0, 0.0, -1.0);
  const json j = analyse_run(dir_, s);
  EXPECT_EQ(j["morphology"]["label"], "petals");
  EXPECT_EQ(j["petals"]["count"], 4);
  ASSERT_EQ(j["petals"]["angles_deg"].size(), 4u);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(j["petals"]["angles_deg"][k].get<double>(), 45.0 + 90.0 * k, 2.0);
  EXPECT_TRUE(j["oscillation"].is_null());
  EXPECT_TRUE(j["tongue"].is_null());
  // ℓ = Σ tip radii ≈ 4 × 29.8; pushing force along -z = +F_z
  EXPECT_NEAR(j["toughness"]["crack_length"].get<double>(), 4 * 29.8, 2.0);
  EXPECT_NEAR(j["force"]["mean_push"].get<double>(), 1.0, 0.05);
}

TEST_F(AnalysisTest, NoCrackAndMissingFiles) {
  std::mt19937 rng(26);
  std::vector<CrackPoint> pts;
  add_outliers(pts, rng, 30, 0.0, 320.0, -40.0, 40.0);
  write_run(pts, testing::flat_force, 0.01, 0.0);
  EXPECT_EQ(analyse_run(dir_, cylinder_setup())["morphology"]["label"], "no_crack");
  std::filesystem::remove(dir_ / "crack_path.csv");  // no broken bond at all
  const json j = analyse_run(dir_, cylinder_setup());
  EXPECT_EQ(j["morphology"]["label"], "no_crack");
  EXPECT_EQ(j["cracks"]["points"], 0);
  EXPECT_TRUE(j["toughness"]["Gamma"].is_null());
  std::filesystem::remove(dir_ / "history.csv");
  EXPECT_THROW(analyse_run(dir_, cylinder_setup()), std::runtime_error);
}

TEST_F(AnalysisTest, JsonAndFlatCsvOutputs) {
  std::mt19937 rng(27);
  std::vector<CrackPoint> pts;
  add_band(pts, rng, [](double x) { return 12.0 * std::sin(2.0 * kPi * x / 70.0); }, 50.0, 300.0);
  write_run(pts, testing::flat_force, 30.0, 3.0);
  const RunMetrics m = analyse_directory(dir_, cylinder_setup());
  ASSERT_EQ(m.morphology.label, Morphology::oscillatory);

  write_metrics_json(dir_ / "metrics.json", m);
  const json j = io::read_json_file(dir_ / "metrics.json");
  for (const char* key :
       {"units", "setup", "options", "cracks", "oscillation", "tongue", "petals", "force", "toughness", "concertina",
        "morphology"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_NEAR(j["oscillation"]["wavelength"].get<double>(), m.oscillation.wavelength, 1e-9);
  EXPECT_DOUBLE_EQ(j["options"]["bin_width"].get<double>(), 2.5);
  EXPECT_FALSE(to_json(m, false)["cracks"]["list"][0].contains("polyline"));

  write_metrics_csv(dir_ / "metrics.csv", m);
  const io::CsvTable t = io::read_csv(dir_ / "metrics.csv");
  const auto flat = flat_metrics(m);
  ASSERT_EQ(t.data.rows(), 1);
  ASSERT_EQ(t.names.size(), flat.size());
  EXPECT_EQ(t.data(0, static_cast<Eigen::Index>(t.index_of("morphology_code"))), 2.0);
  EXPECT_NEAR(t.data(0, static_cast<Eigen::Index>(t.index_of("oscillation.wavelength"))), m.oscillation.wavelength,
              1e-9);
  EXPECT_EQ(t.units[t.index_of("force.mean_push")], "E h^2");
  EXPECT_TRUE(std::isnan(t.data(0, static_cast<Eigen::Index>(t.index_of("petals.spacing_deviation")))));
  bool has_label = false;
  for (const auto& c : t.comments) has_label = has_label || c == "morphology: oscillatory (2)";
  EXPECT_TRUE(has_label);
}

TEST(Morphology, DecisionRule) {
  const Options o = resolve(Options{}, testing::cylinder_setup());
  MorphologyInputs in;
  in.tool_diameter = 25.0;
  in.side_hysteresis = o.side_hysteresis;
  in.cracks = 1;
  in.side_changes = 4;
  in.amplitude = 3.0;  // >= 0.1 D = 2.5
  EXPECT_EQ(classify(in, o).label, Morphology::oscillatory);
  in.amplitude = 2.0;
  EXPECT_EQ(classify(in, o).label, Morphology::straight);
  in.amplitude = 3.0;
  in.side_changes = 1;
  EXPECT_EQ(classify(in, o).label, Morphology::straight);
  in.two_front_fraction = 0.6;
  EXPECT_EQ(classify(in, o).label, Morphology::two_crack_tongue);
  in.force_periodic = true;
  EXPECT_EQ(classify(in, o).label, Morphology::two_crack_tongue);  // plastic fraction NaN
  in.plastic_fraction = 0.8;
  EXPECT_EQ(classify(in, o).label, Morphology::concertina);
  in.cracks = 0;
  EXPECT_EQ(classify(in, o).label, Morphology::no_crack);
  in.tool_direction = Eigen::Vector3d(0.3, 0.0, -0.95);
  EXPECT_EQ(classify(in, o).label, Morphology::no_crack);
  in.petal_count = 4;
  const MorphologyDecision d = classify(in, o);
  EXPECT_EQ(d.label, Morphology::petals);
  EXPECT_NE(d.reason.find("rule 1"), std::string::npos);
  EXPECT_STREQ(to_string(Morphology::two_crack_tongue), "two_crack_tongue");
}

}  // namespace
}  // namespace tearlab::validation
