// Lattice solver throughput on the paper's sheet (1280h x 320h, ~411 000 sites, ~1.23 M bonds).
//
//   build/bench/bench_lattice                          all benchmarks
//   build/bench/bench_lattice --benchmark_out=lattice.json --benchmark_out_format=json
//
// BM_BondForces/threads:T/vector:V   bond kernel (every intact bond: strains, fracture check,
//                             return mapping, loads, energies) plus the force reduction; counter
//                             bond_updates_per_second. vector:0 the scalar kernel (bond_update()
//                             for every bond, the reference), vector:1 the vector kernel of
//                             lattice/bond_block.hpp (the default of the runs), in the same run.
// BM_Step/threads:T/skin10:S/rebuilds:R  one full time step (kicks, drift, rotations, bonds,
//                             self-contact, tool contact) with a Verlet skin of S/10 h; counters
//                             bond_updates_per_second, steps_per_second,
//                             seconds_per_h_of_tool_travel (tool at 0.01 c). R = 1: plus the
//                             neighbour-list rebuilds of a tearing run at that skin, amortised (the
//                             full step).
// BM_BroadPhaseRebuild/threads:T/skin10:S  the self-contact neighbour list rebuild (cutoff h +
//                             S/10 h).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cmath>
#include <tuple>
#include <vector>

#include "contact/broad_phase.hpp"
#include "lattice/dynamics.hpp"
#include "lattice/forces.hpp"
#include "meshing/random_lattice.hpp"

using namespace tearlab;
using namespace tearlab::lattice;

namespace {

const meshing::Lattice& paper_lattice() {
  static const meshing::Lattice lat = [] {
    meshing::SheetGeometry g;
    g.length = 1280;
    g.width = 320;
    g.notch_length = 150;
    g.notch_width = 102;
    return meshing::make_random_lattice(g, 1.0, 1);
  }();
  return lat;
}

Model deformed_model() {
  SheetMaterial mat;
  mat.yield_strain = 0.02;
  mat.fracture_strain = 0.4;
  Model m = build_model(paper_lattice(), mat, 4 | 8);
  apply_imperfection(m, 0.02, 1);
  // a small smooth deformation so that every branch of the bond law does real work
  for (int k = 0; k < m.n; ++k) {
    const double x = m.X(0, k), y = m.X(1, k);
    m.X(2, k) += 0.5 * std::sin(x / 40) * std::cos(y / 30);
    m.X(0, k) *= 1.002;
  }
  return m;
}

void BM_BondForces(benchmark::State& st) {
  omp_set_num_threads(static_cast<int>(st.range(0)));
  Model m = deformed_model();
  ForceWorkspace ws;
  ws.scalar_kernel = st.range(1) == 0;
  Eigen::Matrix3Xd F(3, m.n), T(3, m.n);
  for (auto _ : st) {
    ForceSummary s = compute_forces(m, 0, {}, 1.0, ws, F, T);
    benchmark::DoNotOptimize(s.bond_energy.axial);
  }
  st.counters["bonds"] = static_cast<double>(m.bonds.size());
  st.counters["bond_updates_per_second"] =
      benchmark::Counter(static_cast<double>(m.bonds.size()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_BondForces)
    ->ArgsProduct({{1, 2}, {0, 1}})
    ->ArgNames({"threads", "vector"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_Step(benchmark::State& st) {
  omp_set_num_threads(static_cast<int>(st.range(0)));
  Model m = deformed_model();
  DynamicsParams p;
  contact::ToolSpec ts;
  ts.shape = "cylinder";
  ts.diameter = 100;
  ts.start = Eigen::Vector3d(99, 0, 0);
  ts.speed = 0.01;
  ts.travel = 1000;
  p.tool = contact::make_tool(ts);
  p.tool_contact.kn = 1;
  p.tool_contact.kt = 0.5;
  p.tool_contact.mu = 0.25;
  p.dt = 0.5 * critical_time_step(m, 6 + 1);
  p.skin = 0.1 * static_cast<double>(st.range(1));
  Dynamics d(m, p);
  // rebuilds:1 adds one neighbour-list rebuild of this sheet (the same work as the step's own:
  // cutoff h + skin, the intact bonds excluded) every K steps. The bench's sheet barely moves, so
  // its own list is rarely rebuilt; a tearing run rebuilds every K steps, K measured on
  // brittle_cylinder_small to the end (67 413 steps, 1 thread): 6 071 rebuilds at skin 0.3 h
  // (K = 11.1), 3 956 at 0.45 h (17.0), 2 846 at 0.6 h (23.7).
  const int skin10 = static_cast<int>(st.range(1));
  if (st.range(2) != 0 && skin10 != 3 && skin10 != 6) {
    st.SkipWithError("rebuilds:1 needs a skin whose rebuild interval was measured (skin10 3 or 6)");
    return;
  }
  const int every = st.range(2) == 0 ? 0 : skin10 == 3 ? 11 : 24;
  std::vector<contact::IndexPair> bonds;
  for (const BondRecord& b : m.bonds) bonds.push_back({b.i, b.j});
  const auto excl = contact::ExclusionList::from_pairs(m.n, bonds);
  contact::VerletList v(m.material.h, p.skin);
  // per_call: steps per Dynamics::advance call, one call an iteration (the run loop takes up to
  // 16: the closing kick of one step and the drift of the next in one pass; 1: step by step)
  const int per_call = static_cast<int>(st.range(3));
  int k = 0;
  for (auto _ : st) {
    d.advance(per_call);
    for (k += per_call; every > 0 && k >= every; k -= every) {
      v.rebuild(m.X, &excl);
      benchmark::DoNotOptimize(v.pairs().data());
    }
  }
  const double steps = per_call;
  st.counters["rebuilds_of_its_own_list"] = static_cast<double>(d.neighbour_rebuilds());
  st.counters["bond_updates_per_second"] = benchmark::Counter(steps * static_cast<double>(m.bonds.size()),
                                                              benchmark::Counter::kIsIterationInvariantRate);
  st.counters["steps_per_second"] = benchmark::Counter(steps, benchmark::Counter::kIsIterationInvariantRate);
  st.counters["seconds_per_step"] =
      benchmark::Counter(steps, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  // one h of tool travel at 0.01 c takes 1 / (0.01 dt) steps
  st.counters["seconds_per_h_of_tool_travel"] = benchmark::Counter(
      0.01 * p.dt * steps, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  st.counters["dt"] = p.dt;
}
void step_args(benchmark::internal::Benchmark* b) {
  for (int threads : {1, 2})
    for (const auto& [skin10, rebuilds, per_call] :
         {std::tuple{3, 0, 1}, std::tuple{3, 1, 1}, std::tuple{6, 0, 1}, std::tuple{6, 1, 1}, std::tuple{6, 0, 16},
          std::tuple{6, 1, 16}})
      b->Args({threads, skin10, rebuilds, per_call});
}
BENCHMARK(BM_Step)
    ->Apply(step_args)
    ->ArgNames({"threads", "skin10", "rebuilds", "per_call"})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_BroadPhaseRebuild(benchmark::State& st) {
  omp_set_num_threads(static_cast<int>(st.range(0)));
  const Model m = deformed_model();
  std::vector<contact::IndexPair> bonds;
  for (const BondRecord& b : m.bonds) bonds.push_back({b.i, b.j});
  const auto excl = contact::ExclusionList::from_pairs(m.n, bonds);
  contact::VerletList v(1.0, 0.1 * static_cast<double>(st.range(1)));
  for (auto _ : st) {
    v.rebuild(m.X, &excl);
    benchmark::DoNotOptimize(v.pairs().data());
  }
  st.counters["pairs"] = static_cast<double>(v.pairs().size());
  st.counters["sites"] = m.n;
}
BENCHMARK(BM_BroadPhaseRebuild)->ArgsProduct({{1, 2}, {3, 6}})->ArgNames({"threads", "skin10"})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
