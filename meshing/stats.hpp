#pragma once
// Summary statistics of lattices and triangle meshes, and readable text blocks of them.

#include "meshing/types.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace tearlab::meshing {

struct LatticeStats {
  std::size_t sites = 0, bonds = 0, triangles = 0;
  std::size_t boundary_sites = 0;  // edge_flags != 0
  std::size_t interior_sites = 0;  // edge_flags == 0
  // Bond lengths in units of h.
  double bond_mean = 0.0, bond_min = 0.0, bond_max = 0.0;
  // coordination_histogram[z] = number of sites with z bonds.
  std::vector<std::size_t> coordination_histogram;
  double coordination_mean = 0.0;           // 2 * bonds / sites
  double coordination_mean_interior = 0.0;  // over interior sites
  // Site areas in units of h^2.
  double site_area_mean = 0.0;           // total_area / sites
  double site_area_mean_interior = 0.0;  // over interior sites
  double site_area_mean_boundary = 0.0;  // over boundary sites
  double site_area_min = 0.0;
  // Sum of site areas [length^2].
  double total_area = 0.0;
  // Voronoi facets in units of h: minimum over interior bonds (both sites interior) and number
  // of bonds with bond_dual_length <= 0.
  double dual_min_interior = 0.0;
  std::size_t nonpositive_duals = 0;
  // sum_b L_b * dual_b / 2 [length^2] (equals the triangulated area, see random_lattice.hpp).
  double dual_area = 0.0;
};

// Statistics of a lattice with length scale h (lengths reported in units of h).
LatticeStats lattice_stats(const Lattice& lat, double h);

struct MeshStats {
  std::size_t nodes = 0, elements = 0;
  double total_area = 0.0;  // sum of element areas [length^2]
  // Normalised radius ratio q = 2 r_in / r_out (1 for an equilateral triangle, 0 degenerate),
  // r_in = 2A / (a + b + c), r_out = a b c / (4A).
  double quality_min = 0.0, quality_mean = 0.0;
  // Interior angles [degrees].
  double angle_min_deg = 0.0, angle_max_deg = 0.0;
  // Edge lengths over all element edges (shared edges counted per element) [length].
  double edge_min = 0.0, edge_mean = 0.0, edge_max = 0.0;
  double element_area_min = 0.0, element_area_max = 0.0;
};

// Statistics of a triangle mesh (3-D positions; areas and angles of the triangles in space).
MeshStats mesh_stats(const TriMesh& mesh);

// Normalised radius ratio 2 r_in / r_out of the triangle (a, b, c) in 3-D; 0 if degenerate.
double triangle_quality(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);

// Multi-line, human-readable blocks (each line "  key: value", ending in '\n').
std::string format_stats(const LatticeStats& s);
std::string format_stats(const MeshStats& s);

}  // namespace tearlab::meshing
