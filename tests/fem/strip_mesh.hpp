#pragma once
// Structured meshes for the shell benchmarks: a rectangle [0, L] x [0, b] (or [-b/2, b/2]) in
// z = 0 with nx x ny cells, each cut into two right triangles along the same diagonal (so that
// every interior face and its neighbours are point-symmetric about the shared edges: the regular
// patch of the mid-edge normals). Node groups: "x0", "x1", "y0", "y1" and "all".
#include "fem/shell_model.hpp"

namespace tearlab::fem::testing {

inline ShellMesh strip_mesh(double L, double b, int nx, int ny, double y0 = 0.0) {
  ShellMesh m;
  m.X.resize(3, (nx + 1) * (ny + 1));
  auto id = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      m.X.col(id(i, j)) = Eigen::Vector3d(L * i / nx, y0 + b * j / ny, 0.0);
      if (i == 0) m.groups["x0"].push_back(id(i, j));
      if (i == nx) m.groups["x1"].push_back(id(i, j));
      if (j == 0) m.groups["y0"].push_back(id(i, j));
      if (j == ny) m.groups["y1"].push_back(id(i, j));
      m.groups["all"].push_back(id(i, j));
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      m.tris.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.tris.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

}  // namespace tearlab::fem::testing
