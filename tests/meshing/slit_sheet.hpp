#pragma once
// Fixtures of the FEM-mesh tests (test_mesh_jitter.cpp, test_random_band.cpp): gmsh's mesh of a
// slit sheet [0, L] x [-W/2, W/2] with a slit of `notch` along y = 0 and a refined band, and a
// triangle's signed area in the plane.

#include <array>
#include <cstdint>

#include "meshing/fem_mesh.hpp"

namespace tearlab::meshing::testing {

struct SlitSheet {
  double length, width, notch, size, band_size, band_halfwidth;
};

inline TriMesh slit_sheet(const SlitSheet& s, bool random_band = false, std::uint64_t seed = 1) {
  SheetGeometry g;
  g.length = s.length;
  g.width = s.width;
  g.notch_length = s.notch;
  FemMeshOptions o;
  o.size = s.size;
  o.band_size = s.band_size;
  o.band_halfwidth = s.band_halfwidth;
  o.random_band = random_band;
  o.band_seed = seed;
  return make_fem_mesh(g, o);
}

inline double signed_area(const TriMesh& m, const std::array<int, 3>& t) {
  const auto a = m.V.col(t[0]), b = m.V.col(t[1]), c = m.V.col(t[2]);
  return 0.5 * ((b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y()));
}

}  // namespace tearlab::meshing::testing
