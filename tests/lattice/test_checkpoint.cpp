// Checkpoint and restart (lattice/checkpoint.hpp): a run split by a checkpoint and continued in a
// fresh Model/Dynamics is bitwise identical to the uninterrupted run; unusable checkpoints are
// refused with a message naming the file, and leave the dynamics untouched.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>

#include "io/json_summary.hpp"
#include "io/scenario.hpp"
#include "lattice/checkpoint.hpp"
#include "lattice/solver.hpp"
#include "meshing/random_lattice.hpp"

using namespace tearlab;
using namespace tearlab::lattice;
namespace fs = std::filesystem;

namespace {

// A 40 h x 16 h sheet with an 8 h slit, torn by a cylinder of D = 8 h pushed through it fast
// enough to break a few hundred bonds within 1600 steps; finite yield (plastic flow, rotated
// directors) and a substrate (a second contact history) so that every piece of state matters.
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
)";

io::Scenario scenario(std::uint64_t seed = 3) {
  return io::parse_scenario(kScenario, "checkpoint_test.toml", {"sheet.seed=" + std::to_string(seed)});
}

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

// A model with its dynamics, built from a scenario as run_lattice builds them.
struct Sim {
  Model m;
  std::unique_ptr<Dynamics> d;
  std::vector<BreakEvent> breaks;
  explicit Sim(const io::Scenario& s) : m(model_from_scenario(s, lattice_of(s))) {
    d = std::make_unique<Dynamics>(m, dynamics_from_scenario(s, m));
  }
  void run(int steps) {
    for (int k = 0; k < steps; ++k) {
      d->step();
      for (const BreakEvent& e : d->take_breaks()) breaks.push_back(e);
    }
  }
};

// FNV-1a over the bytes of the state that defines the trajectory.
struct Hasher {
  std::uint64_t h = 14695981039346656037ull;
  void add(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < n; ++k) h = (h ^ b[k]) * 1099511628211ull;
  }
  template <class M>
  void mat(const M& a) {
    add(a.data(), static_cast<std::size_t>(a.size()) * sizeof(double));
  }
};

std::uint64_t state_hash(const Dynamics& d) {
  const Model& m = d.model();
  Hasher h;
  h.mat(m.X);
  h.mat(m.V);
  h.mat(m.W);
  h.mat(m.Q);
  for (std::size_t k = 0; k < m.bonds.size(); ++k) {
    const Bond b = m.bond(k);
    for (double x : {b.L0, b.plastic_work, b.break_time}) h.add(&x, sizeof x);
    for (const Vec3* v : {&b.d_i, &b.d_j, &b.e_i, &b.e_j}) h.mat(*v);
    h.add(&b.mode, sizeof b.mode);
  }
  h.mat(d.forces());
  const EnergyBudget e = d.budget();
  for (double x : {e.tool_work, e.plastic, e.fracture, e.damping, e.friction, e.elastic.total(), e.repulsion})
    h.add(&x, sizeof x);
  return h.h;
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("tearlab_test_ckpt_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

constexpr int kSteps = 1600;
constexpr std::uint64_t kHash = 0x5eed;  // any scenario hash; tested for equality only

// max |a - b| (0 means bitwise equal up to the sign of zero)
double max_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  double m = 0;
  for (Eigen::Index k = 0; k < a.size(); ++k) m = std::max(m, std::abs(a.data()[k] - b.data()[k]));
  return m;
}

}  // namespace

TEST(Checkpoint, RestartContinuesBitwiseIdentically) {
  const io::Scenario s = scenario();
  Sim whole(s);
  whole.run(kSteps);
  ASSERT_GT(whole.d->broken_count(), 50) << "the test scenario should tear";
  ASSERT_GT(whole.d->budget().plastic, 0) << "the test scenario should yield";

  const fs::path file = scratch("split.bin");
  Sim first(s);
  first.run(kSteps / 2);
  RunLoopState loop{1.5, 2.5, 3.5, 12345};
  ASSERT_GT(first.m.bond_frames.size(), 0u) << "plastic flow should have moved some bonds' directors";
  write_checkpoint(file, kHash, *first.d, loop);
  const std::uint64_t at_half = state_hash(*first.d);

  Sim second(s);  // fresh model and dynamics from the scenario
  RunLoopState back;
  const CheckpointInfo info = load_checkpoint(file, kHash, *second.d, back);
  EXPECT_EQ(info.steps, kSteps / 2);
  EXPECT_EQ(info.sites, second.m.n);
  EXPECT_EQ(back.next_history, 1.5);
  EXPECT_EQ(back.next_frame, 2.5);
  EXPECT_EQ(back.next_checkpoint, 3.5);
  EXPECT_EQ(back.intact_bond_updates, 12345);
  EXPECT_EQ(second.d->time(), first.d->time());
  EXPECT_EQ(second.d->neighbour_rebuilds(), first.d->neighbour_rebuilds());
  EXPECT_EQ(state_hash(*second.d), at_half);
  EXPECT_EQ(second.m.reduced_range, first.m.reduced_range);

  second.run(kSteps - kSteps / 2);
  EXPECT_EQ(second.d->steps(), kSteps);
  EXPECT_EQ(max_diff(second.m.X, whole.m.X), 0.0);
  EXPECT_EQ(max_diff(second.m.V, whole.m.V), 0.0);
  EXPECT_EQ(max_diff(second.m.Q, whole.m.Q), 0.0);
  EXPECT_EQ(second.d->broken_count(), whole.d->broken_count());
  EXPECT_EQ(second.d->neighbour_rebuilds(), whole.d->neighbour_rebuilds());
  EXPECT_EQ(state_hash(*second.d), state_hash(*whole.d));
  // the crack: the same bonds at the same times
  std::vector<BreakEvent> split = first.breaks;
  split.insert(split.end(), second.breaks.begin(), second.breaks.end());
  ASSERT_EQ(split.size(), whole.breaks.size());
  for (std::size_t k = 0; k < split.size(); ++k) {
    EXPECT_EQ(split[k].bond, whole.breaks[k].bond) << k;
    EXPECT_EQ(split[k].time, whole.breaks[k].time) << k;
  }
  // the energy budget, cumulative from t = 0
  const EnergyBudget a = second.d->budget(), b = whole.d->budget();
  EXPECT_EQ(a.tool_work, b.tool_work);
  EXPECT_EQ(a.balance_error(), b.balance_error());
  fs::remove(file);
}

TEST(Checkpoint, HeaderAndVerification) {
  const io::Scenario s = scenario();
  Sim sim(s);
  sim.run(50);
  const fs::path file = scratch("header.bin");
  write_checkpoint(file, kHash, *sim.d, RunLoopState{});
  const CheckpointInfo h = read_checkpoint_info(file);
  EXPECT_EQ(h.version, kCheckpointVersion);
  EXPECT_EQ(h.scenario_hash, kHash);
  EXPECT_EQ(h.reference_fingerprint, reference_fingerprint(sim.m));
  EXPECT_EQ(h.sites, sim.m.n);
  EXPECT_EQ(h.bonds, static_cast<std::int64_t>(sim.m.bonds.size()));
  EXPECT_EQ(h.steps, 50);
  EXPECT_EQ(h.time, sim.d->time());
  EXPECT_EQ(h.dt, sim.d->params().dt);
  EXPECT_NO_THROW(verify_checkpoint(file));
  // no temporary file is left next to it
  for (const auto& e : fs::directory_iterator(file.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  // the scenario hash is the FNV-1a 64 of the text (reference value of the empty string)
  EXPECT_EQ(checkpoint_hash(""), 14695981039346656037ull);
  EXPECT_NE(checkpoint_hash("a = 1\n"), checkpoint_hash("a = 2\n"));
  fs::remove(file);
}

namespace {
// Expects `f` to throw a CheckpointError whose message names `file` and contains `words`.
template <class F>
void expect_refused(F f, const fs::path& file, const std::string& words) {
  try {
    f();
    ADD_FAILURE() << "no error for " << file << " (expected: " << words << ")";
  } catch (const CheckpointError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(file.string() + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find(words), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}
}  // namespace

TEST(Checkpoint, CorruptTruncatedOrMismatchingCheckpointsAreRefused) {
  const io::Scenario s = scenario();
  Sim sim(s);
  sim.run(200);
  const fs::path good = scratch("good.bin");
  write_checkpoint(good, kHash, *sim.d, RunLoopState{});
  const std::string bytes = io::read_file_bytes(good);

  Sim target(s);
  target.run(10);
  const std::uint64_t before = state_hash(*target.d);
  RunLoopState loop{7, 8, 9, 10};
  auto load = [&](const fs::path& p, std::uint64_t hash = kHash) {
    return [&, p, hash] { load_checkpoint(p, hash, *target.d, loop); };
  };

  // truncated: every cut is refused, by the full load and by verify_checkpoint
  const fs::path cut = scratch("cut.bin");
  for (std::size_t len : {std::size_t{0}, std::size_t{10}, std::size_t{40}, bytes.size() / 2, bytes.size() - 1}) {
    SCOPED_TRACE(len);
    io::atomic_write_file(cut, std::string_view(bytes.data(), len));
    expect_refused(load(cut), cut, len < 16 ? "not a tearlab lattice checkpoint" : "truncated");
    expect_refused([&] { verify_checkpoint(cut); }, cut, len < 16 ? "not a tearlab" : "truncated");
  }
  // a flipped bit in the positions is caught by the checksum
  const fs::path flip = scratch("flip.bin");
  std::string b2 = bytes;
  b2[bytes.size() / 3] = static_cast<char>(b2[bytes.size() / 3] ^ 0x10);
  io::atomic_write_file(flip, b2);
  expect_refused(load(flip), flip, "checksum");
  expect_refused([&] { verify_checkpoint(flip); }, flip, "checksum");
  // not a checkpoint at all, another format version
  const fs::path junk = scratch("junk.bin");
  io::atomic_write_file(junk, std::string(4096, 'x'));
  expect_refused(load(junk), junk, "wrong magic");
  std::string b3 = bytes;
  b3[20] = 99;  // version field (after magic and byte-order mark)
  io::atomic_write_file(flip, b3);
  expect_refused(load(flip), flip, "format version 99");
  // written for another scenario (hash) or another lattice (seed)
  expect_refused(load(good, kHash + 1), good, "another scenario");
  const io::Scenario other = scenario(4);
  Sim elsewhere(other);
  expect_refused([&] { load_checkpoint(good, kHash, *elsewhere.d, loop); }, good, "lattice");
  // a missing file
  expect_refused(load(scratch("none.bin")), scratch("none.bin"), "no checkpoint file");

  // nothing of the target was touched by the refused loads
  EXPECT_EQ(state_hash(*target.d), before);
  EXPECT_EQ(target.d->steps(), 10);
  EXPECT_EQ(loop.next_history, 7);
  // and the good file still loads
  EXPECT_NO_THROW(load_checkpoint(good, kHash, *target.d, loop));
  EXPECT_EQ(state_hash(*target.d), state_hash(*sim.d));
  for (const fs::path& p : {good, cut, flip, junk}) fs::remove(p);
}
