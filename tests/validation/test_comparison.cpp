// Tests of validation/comparison (crack-path distances on geometry with known answers, force and
// energy ratios of two synthetic run directories, the comparison outputs), validation/reference
// (golden files: format, checks), validation/report (power-law fits, the perforation force, the
// summary table with a solver that did not run) and validation/plan.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "io/csv_writer.hpp"
#include "io/json_summary.hpp"
#include "io/scenario.hpp"
#include "synthetic.hpp"
#include "validation/comparison.hpp"
#include "validation/plan.hpp"
#include "validation/reference.hpp"
#include "validation/report.hpp"

namespace tearlab::validation {
namespace {

using nlohmann::json;
using testing::add_band;
using testing::kPi;
using testing::write_crack_path;
using testing::write_history;
namespace fs = std::filesystem;

Polyline segment(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y1}}; }

// ---------------------------------------------------------------- distances, known geometry

TEST(PathDistance, ParallelSegmentsAreTheirOffsetApart) {
  const PathDistance d = path_distance({segment(0, 0, 50, 0)}, {segment(0, 3, 50, 3)}, 0.1);
  EXPECT_NEAR(d.mean, 3.0, 1e-12);
  EXPECT_NEAR(d.hausdorff, 3.0, 1e-12);
  EXPECT_NEAR(d.mean_ab, 3.0, 1e-12);
  EXPECT_NEAR(d.mean_ba, 3.0, 1e-12);
  EXPECT_NEAR(d.length_a, 50.0, 1e-12);
  // the same polyline against itself, cut at other vertices: distance 0
  const PathDistance z = path_distance({{{0, 0}, {20, 0}, {50, 0}}}, {{{0, 0}, {35, 0}, {50, 0}}}, 0.1);
  EXPECT_NEAR(z.mean, 0.0, 1e-12);
  EXPECT_NEAR(z.hausdorff, 0.0, 1e-12);
}

TEST(PathDistance, ShiftedCollinearSegments) {
  // A = [0, L], B = [a, L + a] on one line: d_H = a, m(A→B) = m(B→A) = a² / (2 L)
  const double L = 40.0, a = 6.0;
  const PathDistance d = path_distance({segment(0, 0, L, 0)}, {segment(a, 0, L + a, 0)}, 0.05);
  EXPECT_NEAR(d.hausdorff, a, 1e-9);
  EXPECT_NEAR(d.mean_ab, a * a / (2.0 * L), 1e-4);
  EXPECT_NEAR(d.mean, a * a / (2.0 * L), 1e-4);
  EXPECT_NEAR(d.max_ab, a, 1e-9);
}

TEST(PathDistance, SegmentAgainstAPointIsTheIntegralOfTheDistance) {
  // A = segment y = 0, x ∈ [-5, 5]; B = the point (0, 3):
  //   m(A→B) = (1/10) ∫ sqrt(x² + 9) dx over [-5, 5] = [x s + 9 ln(x + s)] / 20 |_{-5}^{5}, s = sqrt(x² + 9)
  //   H(A→B) = sqrt(34), m(B→A) = H(B→A) = 3
  const double s = std::sqrt(34.0);
  const double expected = ((5.0 * s + 9.0 * std::log(5.0 + s)) - (-5.0 * s + 9.0 * std::log(-5.0 + s))) / 20.0;
  const PathDistance d = path_distance({segment(-5, 0, 5, 0)}, {{{0.0, 3.0}}}, 0.01);
  EXPECT_NEAR(d.mean_ab, expected, 1e-5);
  EXPECT_NEAR(d.max_ab, s, 1e-9);
  EXPECT_NEAR(d.mean_ba, 3.0, 1e-12);
  EXPECT_NEAR(d.hausdorff, s, 1e-9);
  EXPECT_NEAR(d.mean, 0.5 * (expected + 3.0), 1e-5);
}

TEST(PathDistance, CircleAndItsCentre) {
  Polyline circle;
  const double R = 7.0;
  for (int k = 0; k <= 720; ++k) circle.emplace_back(R * std::cos(2 * kPi * k / 720), R * std::sin(2 * kPi * k / 720));
  const PathDistance d = path_distance({circle}, {{{0.0, 0.0}}}, 0.1);
  EXPECT_NEAR(d.mean_ab, R, 1e-3);  // chords: R cos(π/720) <= distance <= R
  EXPECT_NEAR(d.hausdorff, R, 1e-9);
  EXPECT_NEAR(d.mean_ba, R, 1e-3);
}

TEST(PathDistance, EmptyTracesAndBadSpacing) {
  const PathDistance both = path_distance({}, {}, 0.1);
  EXPECT_EQ(both.mean, 0.0);
  EXPECT_EQ(both.hausdorff, 0.0);
  const PathDistance one = path_distance({segment(0, 0, 1, 0)}, {}, 0.1);
  EXPECT_TRUE(std::isnan(one.mean));
  EXPECT_TRUE(std::isnan(one.hausdorff));
  EXPECT_THROW(path_distance({}, {}, 0.0), std::invalid_argument);
  EXPECT_TRUE(std::isinf(distance_to_trace({0, 0}, {})));
  EXPECT_NEAR(distance_to_trace({2, 5}, {segment(0, 0, 10, 0), segment(0, 6, 10, 6)}), 1.0, 1e-12);
  EXPECT_NEAR(distance_to_trace({-3, 4}, {segment(0, 0, 10, 0)}), 5.0, 1e-12);  // nearest: the end point
}

TEST(Ratio, UndefinedWhereTheReferenceIsZeroOrMissing) {
  EXPECT_DOUBLE_EQ(ratio(3.0, 2.0), 1.5);
  EXPECT_TRUE(std::isnan(ratio(1.0, 0.0)));
  EXPECT_TRUE(std::isnan(ratio(kNaN, 1.0)));
  EXPECT_TRUE(std::isnan(ratio(1.0, kNaN)));
}

// ---------------------------------------------------------------- two synthetic run directories

// The geometry of testing::cylinder_setup() as a scenario file (scenario.resolved.toml).
constexpr const char* kScenario = R"(
[sheet]
length = 320.0
width = 80.0
thickness = 1.0
notch_length = 37.5
notch_width = 27.0
clamped = ["y0", "y1"]
[material]
yield_strain = 0.1
fracture_strain = 0.4
[tool]
shape = "cylinder"
diameter = 25.0
start = [24.0, 0.0, 0.0]
direction = [1.0, 0.0, 0.0]
speed = 0.02
travel = 250.0
friction = 0.25
)";

class ComparisonTest : public testing::TempDirTest {
 protected:
  // A run directory: one crack band along y = offset + 10 sin(2πx/80), a constant pushing force,
  // and summary.json with an energy object.
  fs::path write_run(const std::string& name, const std::string& solver, double offset, double push,
                     double E_fracture, double W_plastic, unsigned seed) {
    const fs::path d = dir_ / name;
    fs::create_directories(d);
    const io::Scenario s = io::parse_scenario(kScenario, (d / "scenario.toml").string());
    io::atomic_write_file(d / "scenario.resolved.toml", io::resolved_toml(s));
    std::mt19937 rng(seed);
    std::vector<CrackPoint> pts;
    add_band(pts, rng, [&](double x) { return offset + 10.0 * std::sin(2.0 * kPi * x / 80.0); }, 50.0, 290.0);
    write_crack_path(d / "crack_path.csv", pts);
    write_history(d / "history.csv", 250.0, 0.5, [&](double) { return Eigen::Vector3d(-push, 0.0, 0.0); },
                  E_fracture, W_plastic);
    json summary = {{"solver", solver},
                    {"exit_status", "ok"},
                    {"scenario", "scenarios/synthetic_cylinder.toml"},
                    {"wall_time_s", 12.5},
                    {"energy", {{"tool_work", 100.0 * push}, {"fracture", E_fracture}, {"plastic", W_plastic}}}};
    io::write_json_summary(d / "summary.json", summary);
    return d;
  }
};

TEST_F(ComparisonTest, OffsetCrackAndScaledForces) {
  const fs::path a = write_run("lat", "lattice", 0.0, 1.0, 30.0, 10.0, 1);
  const fs::path b = write_run("fem", "fem", 2.0, 1.5, 20.0, 40.0, 2);
  const RunRecord ra = load_run(a), rb = load_run(b);
  EXPECT_EQ(ra.solver, "lattice");
  EXPECT_EQ(rb.solver, "fem");
  EXPECT_EQ(ra.name, "synthetic_cylinder");
  EXPECT_EQ(ra.exit_status, "ok");
  EXPECT_DOUBLE_EQ(ra.wall_time_s, 12.5);
  const Comparison c = compare_runs(ra, rb);
  EXPECT_EQ(c.a.label, "lattice");
  EXPECT_EQ(c.b.label, "fem");
  EXPECT_EQ(c.scenario, "synthetic_cylinder");
  EXPECT_EQ(c.a.crack_count, 1u);
  EXPECT_EQ(c.b.crack_count, 1u);
  EXPECT_EQ(c.a.morphology, Morphology::oscillatory);
  // y-offset 2 between two sines of amplitude 10 and slope up to 0.79: the normal distance lies in
  // [2 cos(atan 0.79), 2] = [1.57, 2]; band medians add ~0.3 h of noise
  EXPECT_GT(c.path.mean, 1.4);
  EXPECT_LT(c.path.mean, 2.3);
  EXPECT_LT(c.path.hausdorff, 6.0);
  EXPECT_GT(c.path.hausdorff, c.path.mean);
  EXPECT_NEAR(c.peak_force_ratio, 1.5, 1e-12);
  EXPECT_NEAR(c.mean_force_ratio, 1.5, 1e-12);
  EXPECT_NEAR(c.dissipated_ratio, 60.0 / 40.0, 1e-12);
  EXPECT_NEAR(c.a.dissipated, 40.0, 1e-9);

  write_comparison(dir_, c);
  const json j = io::read_json_file(dir_ / "comparison.json");
  EXPECT_EQ(j["a"]["morphology"], "oscillatory");
  EXPECT_NEAR(j["peak_force_ratio"].get<double>(), 1.5, 1e-12);
  EXPECT_NEAR(j["path_distance"]["mean"].get<double>(), c.path.mean, 1e-12);
  bool plastic = false;
  for (const auto& e : j["energies"])
    if (e["name"] == "plastic") {
      plastic = true;
      EXPECT_NEAR(e["ratio"].get<double>(), 4.0, 1e-12);
    }
  EXPECT_TRUE(plastic);
  ASSERT_FALSE(j["a"]["trace"].empty());
  const io::CsvTable t = io::read_csv(dir_ / "comparison.csv");
  ASSERT_EQ(t.data.rows(), 1);
  EXPECT_NEAR(t.column("dissipated_ratio")(0), 1.5, 1e-12);
  EXPECT_NEAR(t.column("path.mean_distance")(0), c.path.mean, 1e-12);
  EXPECT_EQ(t.units[t.index_of("path.hausdorff_distance")], "h");
  const std::string md = io::read_file_bytes(dir_ / "comparison.md");
  EXPECT_NE(md.find("| peak force [E h²] |"), std::string::npos);
  EXPECT_NE(md.find("| Hausdorff |"), std::string::npos);
  EXPECT_NE(md.find("| plastic | 10 | 40 | 4.000 |"), std::string::npos) << md;
}

TEST_F(ComparisonTest, SameSolverGetsDirectoryLabelsAndIdenticalRunsAreZeroApart) {
  const fs::path a = write_run("seed1", "lattice", 0.0, 1.0, 30.0, 0.0, 1);
  const Comparison c = compare_runs(load_run(a), load_run(a));
  EXPECT_EQ(c.a.label, "lattice (seed1) A");
  EXPECT_EQ(c.b.label, "lattice (seed1) B");
  EXPECT_NEAR(c.path.mean, 0.0, 1e-12);
  EXPECT_NEAR(c.path.hausdorff, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(c.peak_force_ratio, 1.0);
  const fs::path b = write_run("seed2", "lattice", 0.0, 1.0, 30.0, 0.0, 1);
  const Comparison c2 = compare_runs(load_run(a), load_run(b));
  EXPECT_EQ(c2.a.label, "lattice (seed1)");
  EXPECT_EQ(c2.b.label, "lattice (seed2)");
}

TEST_F(ComparisonTest, MissingFilesAreNamed) {
  EXPECT_THROW(load_run(dir_ / "nothing"), std::runtime_error);
  fs::create_directories(dir_ / "empty");
  try {
    load_run(dir_ / "empty");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("scenario.resolved.toml"), std::string::npos) << e.what();
  }
}

TEST(CrackTrace, PetalRaysForPerforation) {
  RunMetrics m;
  m.perforation = true;
  m.setup.tool_start = Eigen::Vector3d(50.0, 0.0, 5.0);
  m.petals.r_min = 3.0;
  m.petals.angles_deg = {0.0, 90.0};
  m.petals.tip_radius = {20.0, 10.0};
  const auto t = crack_trace(m);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_NEAR((t[0][0] - Eigen::Vector2d(53.0, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((t[0][1] - Eigen::Vector2d(70.0, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((t[1][1] - Eigen::Vector2d(50.0, 10.0)).norm(), 0.0, 1e-12);
}

// ---------------------------------------------------------------- golden reference files

TEST(Reference, ParseFormatAndCheck) {
  const std::string text =
      "# a comment\n"
      "case = cylinder_D12_rinf\n"
      "sets = a=1 b=2\n"
      "\n"
      "morphology = oscillatory exact\n"
      "crack.count = 1 abs 0\n"
      "oscillation.wavelength = 30 rel 0.1\n"
      "tongue.mean_width = none rel 0.3\n";
  const Reference r = parse_reference(text, "x.ref");
  ASSERT_EQ(r.entries.size(), 6u);
  EXPECT_EQ(r.value("case"), "cylinder_D12_rinf");
  EXPECT_EQ(r.value("sets"), "a=1 b=2");
  EXPECT_EQ(r.entries[2].kind, ToleranceKind::exact);
  EXPECT_EQ(r.entries[4].kind, ToleranceKind::relative);
  EXPECT_DOUBLE_EQ(r.entries[4].tolerance, 0.1);
  ASSERT_EQ(r.comments.size(), 1u);
  // round trip
  const Reference r2 = parse_reference(format_reference(r), "y.ref");
  ASSERT_EQ(r2.entries.size(), r.entries.size());
  for (std::size_t i = 0; i < r.entries.size(); ++i) {
    EXPECT_EQ(r2.entries[i].key, r.entries[i].key);
    EXPECT_EQ(r2.entries[i].value, r.entries[i].value);
    EXPECT_EQ(r2.entries[i].kind, r.entries[i].kind);
  }

  RunMetrics m;
  m.morphology.label = Morphology::oscillatory;
  m.crack_count = 1;
  m.oscillation.wavelength = 32.9;  // within 10 % of 30
  ReferenceCheck c = check_reference(r, m);
  EXPECT_TRUE(c.ok);
  EXPECT_EQ(c.lines.size(), 4u);  // metadata is not checked
  m.oscillation.wavelength = 33.1;  // outside
  c = check_reference(r, m);
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.failures(), 1u);
  EXPECT_EQ(c.lines[2].key, "oscillation.wavelength");
  EXPECT_EQ(c.lines[2].measured, "33.1");
  m.oscillation.wavelength = 30.0;
  m.tongue.mean_width = 5.0;  // expected undefined
  EXPECT_FALSE(check_reference(r, m).ok);
  m.tongue.mean_width = kNaN;
  m.morphology.label = Morphology::straight;
  c = check_reference(r, m);
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.lines[0].measured, "straight");
  m.morphology.label = Morphology::oscillatory;
  m.crack_count = 2;
  EXPECT_FALSE(check_reference(r, m).ok);
  // an unknown key never passes
  EXPECT_FALSE(check_reference(parse_reference("no.such.metric = 1 abs 5\n", "z.ref"), m).ok);
}

TEST(Reference, MalformedLinesNameFileAndLine) {
  for (const char* bad : {"just words\n", "= 3 abs 1\n", "k = 3 abs -1\n", "k = 3 rel x\n", "k = a b exact\n",
                          "k = abc abs 1\n", "k =\n"}) {
    try {
      parse_reference(std::string("# header\n") + bad, "bad.ref");
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("bad.ref:2: ", 0), 0u) << e.what();
    }
  }
}

TEST(Reference, MadeFromMetricsByMorphology) {
  RunMetrics m;
  m.morphology.label = Morphology::petals;
  m.perforation = true;
  m.petals.count = 4;
  m.crack_count = 4;
  m.total_crack_length = 80.0;
  m.force.peak_push = 2.0;
  m.force.mean_push = 1.0;
  const Reference r = make_reference(m, {{"case", "cone_r0.05"}, {"solver", "lattice"}});
  EXPECT_EQ(r.value("case"), "cone_r0.05");
  EXPECT_EQ(r.value("morphology"), "petals");
  EXPECT_EQ(r.value("petals.count"), "4");
  EXPECT_EQ(r.value("crack.total_length"), "80");
  EXPECT_EQ(r.value("toughness.Gamma"), "none");
  EXPECT_EQ(r.value("force.peak_push"), "2");
  EXPECT_TRUE(r.value("oscillation.wavelength").empty());
  EXPECT_TRUE(check_reference(r, m).ok);
  const Reference back = parse_reference(format_reference(r), "r.ref");
  EXPECT_TRUE(check_reference(back, m).ok);
  m.petals.count = 3;
  EXPECT_FALSE(check_reference(back, m).ok);

  RunMetrics o;
  o.morphology.label = Morphology::oscillatory;
  o.crack_count = 1;
  std::vector<std::string> keys;
  o.oscillation.side_changes = 3;
  std::vector<double> tol;
  for (const auto& e : reference_keys(o)) {
    keys.push_back(e.key);
    tol.push_back(e.tolerance);
  }
  EXPECT_EQ(keys, (std::vector<std::string>{"morphology", "crack.count", "crack.total_length", "oscillation.wavelength",
                                            "oscillation.amplitude", "force.peak_push", "force.mean_push",
                                            "toughness.Gamma"}));
  EXPECT_EQ(tol[1], 0.0);   // one crack: the count is exact
  EXPECT_EQ(tol[3], 1.0);   // wavelength from 3 side changes: loose
  o.oscillation.side_changes = 6;
  o.crack_count = 2;
  const auto k2 = reference_keys(o);
  EXPECT_EQ(k2[1].tolerance, 1.0);
  EXPECT_EQ(k2[3].tolerance, 0.5);
}

// ---------------------------------------------------------------- report pieces

TEST(PowerLawFit, ExactPowerLaws) {
  std::vector<double> x, y;
  for (double v : {10.0, 15.0, 20.0, 30.0}) {
    x.push_back(v);
    y.push_back(2.1 * std::pow(v, 2.0 / 3.0));
  }
  PowerLawFit f = power_law_fit(x, y, 2.0 / 3.0);
  EXPECT_EQ(f.points, 4u);
  EXPECT_NEAR(f.exponent, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(f.prefactor, 2.1, 1e-12);
  EXPECT_NEAR(f.prefactor_fixed, 2.1, 1e-12);
  EXPECT_NEAR(f.r2, 1.0, 1e-12);
  // fixed exponent 3/4 on data of exponent 2/3: prefactor = geometric mean of y / x^{3/4}
  f = power_law_fit(x, y, 0.75);
  double lm = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) lm += std::log(y[i] / std::pow(x[i], 0.75)) / 4.0;
  EXPECT_NEAR(f.prefactor_fixed, std::exp(lm), 1e-12);
  // one point: no exponent, a prefactor; non-positive points are skipped
  f = power_law_fit({10.0, -1.0, 5.0}, {5.0, 2.0, 0.0}, 0.5);
  EXPECT_EQ(f.points, 1u);
  EXPECT_TRUE(std::isnan(f.exponent));
  EXPECT_NEAR(f.prefactor_fixed, 5.0 / std::sqrt(10.0), 1e-12);
}

TEST(PerforationForce, ConstantForceAfterContact) {
  History h;
  for (int i = 0; i <= 100; ++i) {
    const double u = 0.25 * i;
    h.tool_displacement.push_back(u);
    h.time.push_back(u / 0.02);
    const double P = u < 5.0 ? 0.0 : (u < 10.0 ? 3.0 * (u - 5.0) / 5.0 : 3.0);
    h.force.emplace_back(0.0, 0.0, P);  // the tool moves along -z: the reaction points along +z
  }
  testing::Geometry s;
  s.tool_direction = Eigen::Vector3d(0.0, 0.0, -1.0);
  const PerforationForce p = perforation_force(h, s, 45.0);
  EXPECT_NEAR(p.contact_displacement, 5.25, 1e-12);  // first row above 1 % of the peak
  EXPECT_NEAR(p.mean_push, 3.0, 1e-12);              // second half of the travel after contact
  EXPECT_NEAR(p.radial_force, 3.0, 1e-9);
  EXPECT_NEAR(perforation_force(h, s, 30.0).radial_force, 3.0 / std::tan(kPi / 6.0), 1e-9);
  History none;
  EXPECT_TRUE(std::isnan(perforation_force(none, s, 45.0).radial_force));
}

TEST(Plan, QuickPlanCoversEveryMorphologyWithGoldenCases) {
  const Plan p = validation_plan(true);
  std::vector<std::string> ids;
  int golden = 0, cyl = 0, blades = 0, cones = 0;
  for (const auto& c : p.cases) {
    EXPECT_EQ(std::count(ids.begin(), ids.end(), c.id), 0) << c.id;
    ids.push_back(c.id);
    golden += c.golden;
    cyl += c.kind == CaseKind::cylinder;
    blades += c.kind == CaseKind::blade;
    cones += c.kind == CaseKind::cone;
    EXPECT_FALSE(c.sets.empty());
    EXPECT_FALSE(c.paper_morphology.empty()) << c.id;
  }
  EXPECT_EQ(golden, 6);
  EXPECT_EQ(cyl, 6);  // 3 morphology cases + 3 new cells of the 2 x 2 grid (one is shared)
  EXPECT_EQ(blades, 2);
  EXPECT_EQ(cones, 2);
  EXPECT_EQ(p.cases.front().id, "cylinder_D12_rinf");
  EXPECT_TRUE(p.cases.front().phase_cell == false);
  const Plan full = validation_plan(false);
  EXPECT_EQ(full.phase_D.size() * full.phase_ratio.size(), 24u);
  for (const auto& c : full.cases) EXPECT_FALSE(c.golden);
  EXPECT_EQ(paper_cylinder_morphology(6.0, 1.0), Morphology::straight);
  EXPECT_EQ(paper_cylinder_morphology(25.0, std::numeric_limits<double>::infinity()), Morphology::oscillatory);
  EXPECT_EQ(paper_cylinder_morphology(25.0, 0.5), Morphology::oscillatory);
  EXPECT_EQ(paper_cylinder_morphology(25.0, 0.25), Morphology::two_crack_tongue);
  EXPECT_EQ(paper_cylinder_morphology(25.0, 0.025), Morphology::concertina);
}

TEST(Plan, SeedsCopyEveryCylinderCaseAndTheGridCanBeReplaced) {
  PlanOptions o;
  o.seeds = 3;
  o.phase_D = {12.0};
  o.phase_ratio = {std::numeric_limits<double>::infinity(), 0.5, 1.0 / 3.0};
  const Plan p = validation_plan(true, o);
  EXPECT_EQ(p.seeds, 3);
  int cyl = 0, copies = 0, golden = 0;
  for (const auto& c : p.cases) {
    golden += c.golden;
    if (c.kind != CaseKind::cylinder) {
      EXPECT_EQ(c.seed, 1) << c.id;
      continue;
    }
    ++cyl;
    if (c.seed > 1) {
      ++copies;
      EXPECT_FALSE(c.golden) << c.id;
      EXPECT_FALSE(c.morphology_case) << c.id;
      EXPECT_EQ(c.sets.back(), "sheet.seed=" + std::to_string(c.seed)) << c.id;
      EXPECT_EQ(c.id.substr(c.id.size() - 6), "_seed" + std::to_string(c.seed)) << c.id;
    }
  }
  // 3 morphology cases (D = 12 h: r = inf, 1/4, 1/40) + 2 new cells (1/2, 1/3), each on 3 seeds
  EXPECT_EQ(cyl, 15);
  EXPECT_EQ(copies, 10);
  EXPECT_EQ(golden, 3 + 2);  // the D = 12 h morphology cases, the blade, the cone: seed 1 only
  const CaseSpec* third = nullptr;
  for (const auto& c : p.cases)
    if (c.id == "cylinder_D12_r0.333333") third = &c;
  ASSERT_NE(third, nullptr);
  EXPECT_TRUE(third->phase_cell);
  EXPECT_EQ(third->paper_morphology, "two_crack_tongue");
  std::size_t matched = 0;
  for (const auto& c : p.cases) matched += case_matches(c, "cylinder_D12_rinf");
  EXPECT_EQ(matched, 3u);  // the case and its two seed copies, not cylinder_D12_rinf_seed2's neighbours
  EXPECT_FALSE(case_matches(p.cases.front(), "cylinder_D12"));
  // the quick sheet is 120 h long: D = 25 h leaves the tool 11.5 h past the slit's tip
  EXPECT_NEAR(cylinder_crack_run(25.0, true), 11.5, 1e-12);
  PlanOptions big;
  big.phase_D = {25.0};
  EXPECT_THROW(validation_plan(true, big), io::SpecError);
  EXPECT_NO_THROW(validation_plan(false, big));
  PlanOptions bad;
  bad.phase_ratio = {0.0};
  EXPECT_THROW(validation_plan(true, bad), io::SpecError);
  bad = {};
  bad.seeds = 0;
  EXPECT_THROW(validation_plan(true, bad), io::SpecError);
}

TEST_F(ComparisonTest, PhaseDiagramCellCountsTheLabelsOfItsSeeds) {
  const fs::path a = write_run("lat", "lattice", 0.0, 1.0, 30.0, 0.0, 1);
  PlanOptions o;
  o.seeds = 3;
  Plan plan = validation_plan(true, o);
  std::vector<CaseOutcome> cs;
  for (const auto& c : plan.cases)
    if (c.kind == CaseKind::cylinder && c.D == 12.0 && std::isinf(c.yield_ratio)) {
      CaseOutcome co;
      co.spec = c;
      SolverOutcome lat;
      lat.solver = "lattice";
      lat.status = c.seed == 3 ? SolverOutcome::Status::failed : SolverOutcome::Status::ok;
      if (c.seed != 3) lat.run = load_run(a);
      co.solvers = {lat};
      cs.push_back(std::move(co));
    }
  ASSERT_EQ(cs.size(), 3u);
  const ValidationReport r = build_report(plan, {"lattice"}, std::move(cs));
  const std::string md = report_markdown(r, {}, {});
  EXPECT_NE(md.find("| 12 | oscillatory 2, failed 1 / oscillatory |"), std::string::npos) << md;
  EXPECT_NE(md.find("over its 3 seeds"), std::string::npos) << md;
  const json j = report_json(r);
  EXPECT_EQ(j["seeds"], 3);
  const json& cells = j["derived"]["solvers"]["lattice"]["phase_diagram"];
  ASSERT_EQ(cells.size(), 3u);
  EXPECT_EQ(cells[2]["seed"], 3);
  EXPECT_TRUE(cells[2]["label"].is_null());
}

TEST_F(ComparisonTest, ReportTableWithASolverThatDidNotRun) {
  const fs::path a = write_run("lat", "lattice", 0.0, 1.0, 30.0, 0.0, 1);
  Plan plan = validation_plan(true);
  plan.cases.resize(1);  // cylinder_D12_rinf: Fig. 2a
  CaseOutcome co;
  co.spec = plan.cases[0];
  SolverOutcome lat;
  lat.solver = "lattice";
  lat.status = SolverOutcome::Status::ok;
  lat.run = load_run(a);
  SolverOutcome fem;
  fem.solver = "fem";
  fem.status = SolverOutcome::Status::not_run;
  fem.reason = "the \"fem\" solver is not part of this build";
  co.solvers = {lat, fem};
  const ValidationReport r = build_report(plan, {"lattice", "fem"}, {co});
  ASSERT_FALSE(r.table.empty());
  const TableRow& fig2a = r.table[0];
  EXPECT_EQ(fig2a.paper, "oscillatory");
  ASSERT_EQ(fig2a.cells.size(), 2u);
  EXPECT_EQ(fig2a.cells[0].text, "oscillatory");
  EXPECT_EQ(fig2a.cells[0].verdict, "yes");
  EXPECT_EQ(fig2a.cells[1].verdict, "not run");
  EXPECT_EQ(fig2a.cells[1].text, "not run: the \"fem\" solver is not part of this build");
  // the Fig. 2b case is not in this plan: not run, no case
  EXPECT_EQ(r.table[1].cells[0].verdict, "not run");
  // transition: D = 12 h, brittle: one oscillatory crack agrees
  bool transition = false;
  for (const auto& row : r.table)
    if (row.quantity.rfind("transition: one crack", 0) == 0) {
      transition = true;
      EXPECT_EQ(row.cells[0].text, "1/1 cases agree");
      EXPECT_EQ(row.cells[0].verdict, "yes");
    }
  EXPECT_TRUE(transition);
  const std::string md = report_markdown(r, {}, {"header line"});
  EXPECT_NE(md.find("| Fig. 2a: brittle sheet, cylinder D = 12 h | oscillatory | oscillatory | not run: the \"fem\""),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("## Where a solver misses"), std::string::npos);
  const json j = report_json(r);
  EXPECT_EQ(j["cases"][0]["runs"]["fem"]["status"], "not run");
  EXPECT_EQ(j["cases"][0]["runs"]["lattice"]["morphology"], "oscillatory");
  const std::string csv = table_csv(r);
  EXPECT_NE(csv.find("quantity,paper,tolerance,lattice,lattice_within_tolerance,fem,fem_within_tolerance"),
            std::string::npos);
}

// With both solvers' runs of a case, the report sets them side by side (the figures of tearlab
// compare): the offset crack and scaled forces of OffsetCrackAndScaledForces; without the FEM's
// run, no pair.
TEST_F(ComparisonTest, ReportPairsTheLatticeAndTheFemRunOfACase) {
  const fs::path a = write_run("lat", "lattice", 0.0, 1.0, 30.0, 10.0, 1);
  const fs::path b = write_run("fem", "fem", 2.0, 1.5, 20.0, 40.0, 2);
  Plan plan = validation_plan(true);
  plan.cases.resize(1);  // cylinder_D12_rinf
  CaseOutcome co;
  co.spec = plan.cases[0];
  SolverOutcome lat, fem;
  lat.solver = "lattice";
  lat.status = SolverOutcome::Status::ok;
  lat.run = load_run(a);
  fem.solver = "fem";
  fem.status = SolverOutcome::Status::ok;
  fem.run = load_run(b);
  co.solvers = {lat, fem};
  const ValidationReport r = build_report(plan, {"lattice", "fem"}, {co});
  const std::string md = report_markdown(r, {}, {});
  EXPECT_NE(md.find("## Lattice against FEM, case by case"), std::string::npos) << md;
  EXPECT_NE(md.find("| cylinder_D12_rinf | oscillatory / oscillatory | "), std::string::npos) << md;
  EXPECT_NE(md.find(" | 1.5 | 1.5 | 1.5 | 12.5 / 12.5 |"), std::string::npos) << md;
  const json j = report_json(r);
  const json& p = j["cases"][0]["paired"];
  EXPECT_NEAR(p["mean_force_ratio"].get<double>(), 1.5, 1e-12);
  EXPECT_NEAR(p["peak_force_ratio"].get<double>(), 1.5, 1e-12);
  EXPECT_NEAR(p["dissipated_ratio"].get<double>(), 60.0 / 40.0, 1e-12);
  EXPECT_GT(p["path_mean"].get<double>(), 1.4);
  EXPECT_LT(p["path_mean"].get<double>(), 2.3);
  EXPECT_TRUE(p["same_morphology"].get<bool>());

  co.solvers[1].status = SolverOutcome::Status::failed;
  co.solvers[1].run.reset();
  const ValidationReport r2 = build_report(plan, {"lattice", "fem"}, {co});
  EXPECT_EQ(report_markdown(r2, {}, {}).find("## Lattice against FEM"), std::string::npos);
  EXPECT_FALSE(report_json(r2)["cases"][0].contains("paired"));
}

// A case on three seeds: the lattice's three runs offset by 0, 1 and 2 h, the FEM's by 4 and 6 h
// (its third seed failed). Each solver's seed-to-seed distances are those of its own offsets, the
// lattice-to-FEM distances those of every lattice seed against every FEM seed, forces and
// energies are listed per seed. A plan of one seed has no ensemble.
TEST_F(ComparisonTest, ReportSetsEachSolversSeedsAgainstEachOther) {
  PlanOptions po;
  po.seeds = 3;
  const Plan plan = validation_plan(true, po);
  std::vector<CaseOutcome> cases;
  const double lat_offset[] = {0.0, 1.0, 2.0}, lat_push[] = {1.0, 1.2, 1.4};
  for (const auto& spec : plan.cases) {
    if (!case_matches(spec, "cylinder_D12_rinf")) continue;
    const int k = spec.seed - 1;
    CaseOutcome co;
    co.spec = spec;
    SolverOutcome lat, fem;
    lat.solver = "lattice";
    lat.status = SolverOutcome::Status::ok;
    lat.run = load_run(write_run(spec.id + "_lat", "lattice", lat_offset[k], lat_push[k], 30.0, 10.0, 10 + spec.seed));
    fem.solver = "fem";
    if (spec.seed < 3) {
      fem.status = SolverOutcome::Status::ok;
      fem.run = load_run(write_run(spec.id + "_fem", "fem", 4.0 + 2.0 * k, 1.8, 20.0, 40.0, 20 + spec.seed));
    } else {
      fem.status = SolverOutcome::Status::failed;
      fem.reason = "exit status 1";
    }
    co.solvers = {lat, fem};
    cases.push_back(std::move(co));
  }
  ASSERT_EQ(cases.size(), 3u);
  std::swap(cases[0], cases[2]);  // the report orders the seeds itself
  const ValidationReport r = build_report(plan, {"lattice", "fem"}, cases);
  ASSERT_EQ(r.ensembles.size(), 1u);
  const SeedEnsemble& e = r.ensembles[0];
  EXPECT_EQ(e.case_id, "cylinder_D12_rinf");
  ASSERT_EQ(e.solvers.size(), 2u);
  const SolverEnsemble& l = e.solvers[0];
  const SolverEnsemble& f = e.solvers[1];
  EXPECT_EQ(l.solver, "lattice");
  EXPECT_EQ(l.seeds, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(f.seeds, (std::vector<int>{1, 2}));
  EXPECT_EQ(f.cases, (std::vector<std::string>{"cylinder_D12_rinf", "cylinder_D12_rinf_seed2"}));
  EXPECT_EQ(l.labels, (std::vector<std::string>{"oscillatory", "oscillatory", "oscillatory"}));
  ASSERT_EQ(l.mean_force.size(), 3u);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(l.mean_force[k], lat_push[k], 1e-9) << k;
  EXPECT_NEAR(f.dissipated[1], 60.0, 1e-9);
  // offsets 0-1, 0-2, 1-2 (OffsetCrackAndScaledForces: an offset d reads as 0.79 d .. d, plus
  // ~0.3 h of the band medians' noise)
  ASSERT_EQ(l.path_pairs.size(), 3u);
  const double lat_d[] = {1.0, 2.0, 1.0};
  for (int p = 0; p < 3; ++p) {
    EXPECT_GT(l.path_pairs[p], 0.7 * lat_d[p]) << p;
    EXPECT_LT(l.path_pairs[p], lat_d[p] + 0.4) << p;
  }
  ASSERT_EQ(f.path_pairs.size(), 1u);
  EXPECT_GT(f.path_pairs[0], 1.4);
  EXPECT_LT(f.path_pairs[0], 2.4);
  // lattice 0, 1, 2 against FEM 4, 6: offsets 4, 6, 3, 5, 2, 4
  ASSERT_EQ(e.cross_pairs.size(), 6u);
  const double cross_d[] = {4.0, 6.0, 3.0, 5.0, 2.0, 4.0};
  for (int p = 0; p < 6; ++p) {
    EXPECT_GT(e.cross_pairs[p], 0.7 * cross_d[p]) << p;
    EXPECT_LT(e.cross_pairs[p], cross_d[p] + 0.4) << p;
  }

  const std::string md = report_markdown(r, {}, {});
  EXPECT_NE(md.find("## Seed to seed"), std::string::npos) << md;
  EXPECT_NE(md.find("| cylinder_D12_rinf | oscillatory 3 | "), std::string::npos) << md;
  // mean forces 1.2 ± 0.2 (lattice) and 1.8 (FEM, two equal seeds: sd 0): FEM / lattice 1.5
  EXPECT_NE(md.find("| 1.2 ± 0.2 | 1.8 ± 0 | 1.5 |"), std::string::npos) << md;
  const json j = report_json(r);
  ASSERT_TRUE(j.contains("ensembles"));
  EXPECT_EQ(j["ensembles"][0]["case"], "cylinder_D12_rinf");
  EXPECT_EQ(j["ensembles"][0]["solvers"]["fem"]["seeds"], (std::vector<int>{1, 2}));
  EXPECT_EQ(j["ensembles"][0]["solvers"]["lattice"]["cases"][2], "cylinder_D12_rinf_seed3");
  EXPECT_EQ(j["ensembles"][0]["cross_pairs"].size(), 6u);

  // one seed: no ensemble, no section
  std::vector<CaseOutcome> one;
  for (const auto& c : cases)
    if (c.spec.seed == 1) one.push_back(c);
  const ValidationReport r1 = build_report(plan, {"lattice", "fem"}, one);
  EXPECT_TRUE(r1.ensembles.empty());
  EXPECT_EQ(report_markdown(r1, {}, {}).find("## Seed to seed"), std::string::npos);
  EXPECT_FALSE(report_json(r1).contains("ensembles"));
}

}  // namespace
}  // namespace tearlab::validation
