#pragma once
// Small plane-geometry helpers shared by the meshing module's random point sets (the lattice's
// sites, meshing/random_lattice.cpp; the FEM's random band, meshing/random_band.cpp).

#include <algorithm>

#include <Eigen/Core>

namespace tearlab::meshing::detail {

// Distance from p to the segment [a, b].
inline double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  double t = l2 > 0.0 ? (p - a).dot(ab) / l2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

}  // namespace tearlab::meshing::detail
