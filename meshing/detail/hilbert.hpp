#pragma once
// Hilbert-curve index of a cell of a 2^order x 2^order grid.
//
// Classic iterative mapping (Hamilton, "Compact Hilbert indices", Dalhousie CS-2006-07; also
// the xy2d routine of Wikipedia "Hilbert curve"): walk the quadrants from the coarsest level,
// rotating/reflecting the sub-square so the curve stays continuous. Consecutive indices are
// edge-adjacent cells, so sorting points by the index of their cell gives memory locality.

#include <cstdint>

namespace tearlab::meshing::detail {

// ix, iy in [0, 2^order), order <= 31. Returns d in [0, 4^order).
inline std::uint64_t hilbert_index(std::uint32_t ix, std::uint32_t iy, int order) {
  std::uint64_t d = 0;
  std::uint64_t x = ix, y = iy;
  for (std::uint64_t s = std::uint64_t{1} << (order - 1); s > 0; s >>= 1) {
    const std::uint64_t rx = (x & s) ? 1 : 0;
    const std::uint64_t ry = (y & s) ? 1 : 0;
    d += s * s * ((3 * rx) ^ ry);
    if (ry == 0) {  // rotate the quadrant
      if (rx == 1) {
        x = s - 1 - (x & (s - 1));
        y = s - 1 - (y & (s - 1));
      }
      const std::uint64_t t = x;
      x = y;
      y = t;
    }
    x &= (s - 1);
    y &= (s - 1);
  }
  return d;
}

}  // namespace tearlab::meshing::detail
