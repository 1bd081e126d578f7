#pragma once
// Portable, reproducible random numbers for the meshing module.
//
// std::mt19937_64 is specified bit-exactly by the C++ standard ([rand.eng.mers]; the 10000th
// output for the default seed is 9981545732273789042), so the same seed gives the same stream on
// every conforming library. The standard *distributions* (std::uniform_real_distribution, ...)
// are implementation-defined, so they are not used: raw 64-bit outputs are mapped to doubles here.

#include <cstdint>
#include <random>

namespace tearlab::meshing::detail {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  // Uniform double in [0, 1): the top 53 bits of one engine output times 2^-53.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  // Uniform double in [a, b).
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  std::uint64_t raw() { return engine_(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace tearlab::meshing::detail
