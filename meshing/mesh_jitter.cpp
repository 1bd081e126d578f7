#include "meshing/mesh_jitter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace tearlab::meshing {

namespace {

double signed_area(const TriMesh& m, const std::array<int, 3>& t) {
  const auto a = m.V.col(t[0]), b = m.V.col(t[1]), c = m.V.col(t[2]);
  return 0.5 * ((b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y()));
}

double unit_double(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace

int jitter_interior_nodes(TriMesh& mesh, double amplitude, std::uint64_t seed) {
  if (!(amplitude >= 0.0 && amplitude <= 0.3))
    throw std::invalid_argument("jitter_interior_nodes: amplitude " + std::to_string(amplitude) +
                                " outside [0, 0.3] (a fraction of the shortest edge at a node)");
  const int n = mesh.num_nodes();
  if (amplitude == 0.0 || n == 0) return 0;
  const double extent = (mesh.V.rowwise().maxCoeff() - mesh.V.rowwise().minCoeff()).maxCoeff();
  if (mesh.V.row(2).maxCoeff() - mesh.V.row(2).minCoeff() > 1e-9 * extent)
    throw std::invalid_argument("jitter_interior_nodes: the mesh is not planar (z varies)");
  if (mesh.edge_flags.size() != static_cast<std::size_t>(n))
    throw std::invalid_argument("jitter_interior_nodes: edge_flags does not have one entry per node");

  // the triangles at each node, and the shortest edge at each node
  std::vector<std::vector<int>> tris_at(static_cast<std::size_t>(n));
  std::vector<double> l_min(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
  for (std::size_t f = 0; f < mesh.F.size(); ++f) {
    const auto& t = mesh.F[f];
    for (int k = 0; k < 3; ++k) {
      const int a = t[static_cast<std::size_t>(k)], b = t[static_cast<std::size_t>((k + 1) % 3)];
      tris_at[static_cast<std::size_t>(a)].push_back(static_cast<int>(f));
      const double l = (mesh.V.col(b) - mesh.V.col(a)).norm();
      l_min[static_cast<std::size_t>(a)] = std::min(l_min[static_cast<std::size_t>(a)], l);
      l_min[static_cast<std::size_t>(b)] = std::min(l_min[static_cast<std::size_t>(b)], l);
    }
  }
  // signed areas of the mesh as given: a triangle keeps its orientation and half its area
  std::vector<double> area0(mesh.F.size());
  for (std::size_t f = 0; f < mesh.F.size(); ++f) area0[f] = signed_area(mesh, mesh.F[f]);

  std::mt19937_64 rng(seed);
  constexpr double kTwoPi = 6.283185307179586;
  int moved = 0;
  for (int v = 0; v < n; ++v) {
    if (mesh.edge_flags[static_cast<std::size_t>(v)] != 0) continue;
    const double u1 = unit_double(rng), u2 = unit_double(rng);
    const auto& tv = tris_at[static_cast<std::size_t>(v)];
    if (tv.empty() || !std::isfinite(l_min[static_cast<std::size_t>(v)])) continue;
    const double r = amplitude * l_min[static_cast<std::size_t>(v)] * std::sqrt(u1);
    const double dx = r * std::cos(kTwoPi * u2), dy = r * std::sin(kTwoPi * u2);
    const double x0 = mesh.V(0, v), y0 = mesh.V(1, v);
    for (int tries = 0; tries < 5; ++tries) {
      const double s = std::ldexp(1.0, -tries);
      mesh.V(0, v) = x0 + s * dx;
      mesh.V(1, v) = y0 + s * dy;
      bool ok = true;
      for (int f : tv) {
        const double a0 = area0[static_cast<std::size_t>(f)];
        if (!(signed_area(mesh, mesh.F[static_cast<std::size_t>(f)]) * (a0 < 0 ? -1.0 : 1.0) >= 0.5 * std::abs(a0))) {
          ok = false;
          break;
        }
      }
      if (ok) {
        ++moved;
        break;
      }
      mesh.V(0, v) = x0;
      mesh.V(1, v) = y0;
    }
  }
  return moved;
}

}  // namespace tearlab::meshing
