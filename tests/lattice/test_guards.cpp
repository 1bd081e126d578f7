// Blow-up guards (lattice/guards.hpp) and the last good frame of lattice/solver.cpp: each guard
// fires on its own fault with a message that names the step, the quantity, its value and the
// site; a run stopped by one throws BlowUpError and leaves the frame of the last state that
// passed; a tearing run with brittle bursts never trips the energy-jump check.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "io/run_log.hpp"
#include "io/scenario.hpp"
#include "lattice/guards.hpp"
#include "lattice/solver.hpp"
#include "meshing/random_lattice.hpp"

using namespace tearlab;
using namespace tearlab::lattice;
namespace fs = std::filesystem;

namespace {

// The small tearing scenario of test_checkpoint.cpp: a 40 h x 16 h sheet torn by a cylinder of
// D = 8 h (a few hundred bonds break within 1600 steps), plasticity and a substrate.
const char* kScenario = R"(
[sheet]
length = 40.0
width = 16.0
notch_length = 8.0
clamped = ["y0", "y1"]
seed = 3
[material]
yield_strain = 0.08
fracture_strain = 0.25
[tool]
diameter = 8.0
start = [-4.5, 0.0, 0.0]
speed = 0.1
travel = 30.0
[substrate]
enabled = true
height = -0.6
[output]
frame_interval = 5.0
history_interval = 0.5
checkpoint_interval = 0
)";

meshing::Lattice lattice_of(const io::Scenario& s) {
  meshing::SheetGeometry g;
  g.length = s.sheet.length;
  g.width = s.sheet.width;
  g.notch_length = s.sheet.notch_length;
  g.notch_width = s.sheet.notch_width;
  g.notch_y = s.sheet.notch_y;
  meshing::LatticeOptions opt;
  opt.min_spacing = s.sheet.min_spacing;
  return meshing::make_random_lattice(g, s.sheet.thickness, s.sheet.seed, opt);
}

struct Sim {
  io::Scenario s;
  Model m;
  std::unique_ptr<Dynamics> d;
  explicit Sim(const io::Scenario& sc) : s(sc), m(model_from_scenario(sc, lattice_of(sc))) {
    d = std::make_unique<Dynamics>(m, dynamics_from_scenario(sc, m));
  }
  void run(int steps) {
    for (int k = 0; k < steps; ++k) {
      d->step();
      d->take_breaks();
    }
  }
  BlowUpGuard guard() const { return BlowUpGuard(default_guard_limits(m, s.sheet.length, s.sheet.width)); }
};

io::Scenario small(const std::vector<std::string>& extra = {}) {
  return io::parse_scenario(kScenario, "guards_test.toml", extra);
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("tearlab_test_guards_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

io::RunLogOptions silent() {
  io::RunLogOptions lo;
  lo.quiet = true;
  lo.console = nullptr;
  lo.error_console = nullptr;
  return lo;
}

int free_site_near_middle(const Model& m) {
  for (int k = m.n / 2; k < m.n; ++k)
    if (!m.fixed[static_cast<std::size_t>(k)]) return k;
  return -1;
}

}  // namespace

TEST(Guards, TearingRunPassesEveryCheck) {
  Sim sim(small());
  BlowUpGuard g = sim.guard();
  ASSERT_FALSE(g.check(*sim.d, sim.d->budget()));
  for (int c = 0; c < 40; ++c) {
    sim.run(40);
    const auto bad = g.check(*sim.d, sim.d->budget());
    ASSERT_FALSE(bad) << bad->message;
  }
  EXPECT_GT(sim.d->broken_count(), 50) << "the scenario should tear";
  EXPECT_EQ(g.energy_stats().checks, 40);
  EXPECT_LT(g.energy_stats().max_ratio, 1.0);
  EXPECT_EQ(g.last_good_step(), 1600);
}

TEST(Guards, EnergyFromNowhereIsAnEnergyJumpAtTheSiteOfLargestKineticEnergy) {
  Sim sim(small());
  sim.run(400);
  BlowUpGuard g = sim.guard();
  ASSERT_FALSE(g.check(*sim.d, sim.d->budget()));
  sim.run(40);
  // kick one site: its kinetic energy alone is 100 times the mechanical energy of the sheet
  const int k = free_site_near_middle(sim.m);
  const double e = sim.d->budget().stored();
  sim.m.V(2, k) += std::sqrt(2 * 100 * e / sim.m.mass[k]);
  const auto bad = g.check(*sim.d, sim.d->budget());
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->quantity, "mechanical energy");
  EXPECT_EQ(bad->site, k);
  EXPECT_EQ(bad->step, 440);
  EXPECT_GT(bad->value, 90 * e);
  EXPECT_GT(bad->value, bad->limit);
  EXPECT_EQ(bad->position, Vec3(sim.m.X.col(k)));
  const std::string& msg = bad->message;
  EXPECT_EQ(msg.rfind("blow-up at step 440 (t = ", 0), 0u) << msg;
  EXPECT_TRUE(contains(msg, "mechanical energy rose by")) << msg;
  EXPECT_TRUE(contains(msg, "since step 400")) << msg;
  EXPECT_TRUE(contains(msg, "site " + std::to_string(k) + ": position (")) << msg;
  EXPECT_FALSE(contains(msg, "\n"));
  EXPECT_EQ(g.last_good_step(), 400);  // the failed state did not become the reference
}

TEST(Guards, NonFiniteVelocityAndRunawayDisplacement) {
  Sim sim(small());
  sim.run(100);
  const int k = free_site_near_middle(sim.m);
  {
    BlowUpGuard g = sim.guard();
    const double v = sim.m.V(1, k);
    sim.m.V(1, k) = std::numeric_limits<double>::infinity();
    const auto bad = g.check(*sim.d, sim.d->budget());
    sim.m.V(1, k) = v;
    ASSERT_TRUE(bad);
    EXPECT_EQ(bad->quantity, "velocity");
    EXPECT_EQ(bad->site, k);
    EXPECT_TRUE(contains(bad->message, "velocity (")) << bad->message;
    EXPECT_TRUE(contains(bad->message, "inf")) << bad->message;
    EXPECT_TRUE(contains(bad->message, "site " + std::to_string(k))) << bad->message;
    EXPECT_EQ(g.last_good_step(), -1);
  }
  {
    BlowUpGuard g = sim.guard();
    ASSERT_FALSE(g.check(*sim.d, sim.d->budget()));
    // a site far away, with the energy check blind to it (the first check of a fresh guard)
    BlowUpGuard fresh = sim.guard();
    sim.m.X(0, k) += 1000;
    const auto bad = fresh.check(*sim.d, sim.d->budget());
    ASSERT_TRUE(bad);
    EXPECT_EQ(bad->quantity, "displacement");
    EXPECT_EQ(bad->site, k);
    EXPECT_GT(bad->value, 999);
    EXPECT_EQ(bad->limit, 10 * (40.0 + 16.0));
    EXPECT_TRUE(contains(bad->message, "exceeds the bound 560 h")) << bad->message;
  }
}

TEST(Guards, FaultInjectionSyntax) {
  EXPECT_EQ(parse_fault_injection("dt_scale=3.5").kind, FaultInjection::Kind::dt_scale);
  EXPECT_EQ(parse_fault_injection("dt_scale=3.5").dt_scale, 3.5);
  EXPECT_EQ(parse_fault_injection("energy@120").step, 120);
  EXPECT_EQ(parse_fault_injection("nan@0").kind, FaultInjection::Kind::nan_velocity);
  for (const char* bad : {"", "dt_scale=", "dt_scale=-1", "dt_scale=x", "energy@", "energy@-3", "nan@1.5", "boom"})
    EXPECT_THROW(parse_fault_injection(bad), std::invalid_argument) << bad;
}

// A run stopped by a guard: BlowUpError naming step, quantity and site; the last good frame is
// a complete VTK file of the last state that passed; a later run of the directory removes it.
TEST(Guards, BlownUpRunWritesTheLastGoodFrame) {
  const io::Scenario s = small();
  const meshing::Lattice lat = lattice_of(s);
  const fs::path out = scratch("nan");
  LatticeRunOptions opt;
  opt.fault = parse_fault_injection("nan@300");
  const io::RunLogOptions lo = silent();
  std::string what;
  fs::path frame;
  std::int64_t good_step = -1;
  {
    io::RunLog log(out / "log.txt", lo);
    try {
      run_lattice(s, lat, out, log, opt);
      ADD_FAILURE() << "the run did not stop";
    } catch (const BlowUpError& e) {
      what = e.what();
      frame = e.last_good_frame();
      good_step = e.last_good_step();
      EXPECT_EQ(e.blow_up().quantity, "velocity");
      EXPECT_GE(e.blow_up().step, 300);
      EXPECT_LT(good_step, 300);
      EXPECT_GT(good_step, 250);  // the history check before step 300 (one every ~26 steps)
    }
  }
  EXPECT_EQ(what.rfind("blow-up at step ", 0), 0u) << what;
  EXPECT_TRUE(contains(what, "velocity (nan")) << what;
  EXPECT_TRUE(contains(what, "site ")) << what;
  EXPECT_TRUE(contains(what, "position (")) << what;
  EXPECT_TRUE(contains(what, "last_good_")) << what;
  EXPECT_FALSE(contains(what, "\n"));
  ASSERT_FALSE(frame.empty());
  EXPECT_EQ(frame.parent_path(), out / "frames");
  char name[64];
  std::snprintf(name, sizeof name, "last_good_%06lld.vtu", static_cast<long long>(good_step));
  EXPECT_EQ(frame.filename().string(), name);
  const std::string vtu = slurp(frame);
  EXPECT_EQ(vtu.rfind("<?xml", 0) == 0 || vtu.rfind("<VTKFile", 0) == 0, true);
  EXPECT_NE(vtu.find("</VTKFile>"), std::string::npos) << "incomplete VTK file";
  EXPECT_TRUE(contains(slurp(out / "log.txt"), frame.string()));
  // a fresh run of the directory removes it
  {
    io::RunLog log(out / "log2.txt", lo);
    io::Scenario shorter = small({"tool.travel=2.0"});
    EXPECT_NO_THROW(run_lattice(shorter, lat, out, log, {}));
  }
  EXPECT_FALSE(fs::exists(frame));
  fs::remove_all(out);
}

TEST(Guards, InjectedEnergyStopsTheRunAtTheNextCheck) {
  const io::Scenario s = small();
  const fs::path out = scratch("energy");
  LatticeRunOptions opt;
  opt.fault = parse_fault_injection("energy@500");
  const io::RunLogOptions lo = silent();
  io::RunLog log(out / "log.txt", lo);
  try {
    run_lattice(s, lattice_of(s), out, log, opt);
    ADD_FAILURE() << "the run did not stop";
  } catch (const BlowUpError& e) {
    EXPECT_EQ(e.blow_up().quantity, "mechanical energy") << e.what();
    EXPECT_GE(e.blow_up().step, 500);
    EXPECT_LT(e.blow_up().step, 530);
    EXPECT_TRUE(fs::exists(e.last_good_frame()));
    EXPECT_TRUE(contains(e.what(), "mechanical energy rose by")) << e.what();
  }
  fs::remove_all(out);
}

// The brittle small scenario (scenarios/brittle_cylinder_small.toml) through its first brittle
// bursts (~20 bonds within 4 h of travel, twice), with the tool 5 times faster than in the file
// so that this takes ~1400 steps: the energy check passes every time, with a wide margin. (The
// whole scenario at its own speed runs in tests/app/test_scenarios.cpp, label scenario.) Under
// the sanitizers (50 times slower) only through the first burst.
TEST(Guards, BrittleBurstsNeverTripTheEnergyCheck) {
#ifdef TEARLAB_SANITIZE
  const char* travel = "10";
  const std::int64_t min_broken = 10, min_checks = 19;
#else
  const char* travel = "26";
  const std::int64_t min_broken = 20, min_checks = 50;
#endif
  const io::Scenario s = io::load_scenario(std::string(TEARLAB_SOURCE_DIR) + "/scenarios/brittle_cylinder_small.toml",
                                           {"tool.speed=0.1", std::string("tool.travel=") + travel,
                                            "output.checkpoint_interval=0", std::string("output.frame_interval=") + travel});
  const fs::path out = scratch("brittle");
  const io::RunLogOptions lo = silent();
  io::RunLog log(out / "log.txt", lo);
  const LatticeRunResult r = run_lattice(s, lattice_of(s), out, log, {});
  EXPECT_GT(r.broken, min_broken) << "no brittle bursts within the run";
  EXPECT_GE(r.energy_guard.checks, min_checks);
  EXPECT_LT(r.energy_guard.max_ratio, 0.1);
  RecordProperty("energy_guard_max_ratio", std::to_string(r.energy_guard.max_ratio));
  fs::remove_all(out);
}
