// Probe (not a test): builds a random lattice of a given sheet and prints timing and statistics.
//   tearlab_meshing_probe [length/h width/h [seed [notch_length/h notch_width/h [min_spacing/h]]]]
// Defaults: the paper's sheet 1280h x 320h (~410 000 sites), seed 1, no notch.
#include "meshing/random_lattice.hpp"
#include "meshing/stats.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

int main(int argc, char** argv) {
  using namespace tearlab::meshing;
  SheetGeometry g;
  g.length = argc > 1 ? std::atof(argv[1]) : 1280.0;
  g.width = argc > 2 ? std::atof(argv[2]) : 320.0;
  const std::uint64_t seed = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 1;
  g.notch_length = argc > 4 ? std::atof(argv[4]) : 0.0;
  g.notch_width = argc > 5 ? std::atof(argv[5]) : 0.0;
  LatticeOptions opt;
  if (argc > 6) opt.min_spacing = std::atof(argv[6]);
  const auto t0 = std::chrono::steady_clock::now();
  const Lattice lat = make_random_lattice(g, 1.0, seed, opt);
  const auto t1 = std::chrono::steady_clock::now();
  std::printf("sheet %g x %g h, notch %g x %g h, seed %llu, min_spacing %g h: %.3f s\n", g.length,
              g.width, g.notch_length, g.notch_width, static_cast<unsigned long long>(seed), opt.min_spacing,
              std::chrono::duration<double>(t1 - t0).count());
  std::printf("%s", format_stats(lattice_stats(lat, 1.0)).c_str());
  return 0;
}
