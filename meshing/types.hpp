#pragma once
// Plain data types of the meshing module: the sheet geometry, boundary-edge bits, the random
// lattice of the discrete-element solver and the triangle mesh of the FEM solver.
//
// Coordinates (binding convention of tearlab): the sheet lies in the plane z = 0,
//   x in [0, length]           (long direction, along the tool path),
//   y in [-width/2, width/2]   (across),
// and the notch cuts in from the short edge x = 0, centred at y = notch_y.
// Lengths are in whatever unit the caller uses (non-dimensional, h = 1, by default); nothing in
// this module knows a material or a solver.

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace tearlab::meshing {

// Rectangular sheet with an optional rectangular notch.
//
//   sheet  = [0, length] x [-width/2, width/2]
//   notch  = [0, notch_length] x [notch_y - notch_width/2, notch_y + notch_width/2]
//
// notch_length = 0 means no notch. notch_width = 0 with notch_length > 0 is a slit: a cut of
// zero width along y = notch_y, 0 <= x < notch_length; material on its two sides must not be
// connected across it (see make_random_lattice and make_fem_mesh for how each represents it).
struct SheetGeometry {
  double length = 0.0;
  double width = 0.0;
  double notch_length = 0.0;
  double notch_width = 0.0;
  double notch_y = 0.0;

  // Area of the material, length*width - notch_length*notch_width  [length^2].
  double area() const { return length * width - notch_length * notch_width; }
  bool has_notch() const { return notch_length > 0.0; }
};

// Boundary-edge bits (per site or node; a corner carries the bits of both edges).
// The names follow the project's edge names "x0", "x1", "y0", "y1" and "notch".
namespace edge {
inline constexpr std::uint8_t X0 = 1;      // x = 0
inline constexpr std::uint8_t X1 = 2;      // x = length
inline constexpr std::uint8_t Y0 = 4;      // y = -width/2
inline constexpr std::uint8_t Y1 = 8;      // y = +width/2
inline constexpr std::uint8_t NOTCH = 16;  // faces of the notch or slit (its two long faces and tip)
// On the boundary but on none of the named edges (holes or unnamed curves of a user's mesh);
// never set on the sheets made by this module. With it, edge_flags != 0 <=> boundary site/node.
inline constexpr std::uint8_t OTHER = 32;
}  // namespace edge

// Name of a single edge bit ("x0", "x1", "y0", "y1", "notch", "other"); "" for anything else.
const char* edge_bit_name(std::uint8_t bit);
// Bit of an edge name (case-insensitive "x0", "x1", "y0", "y1", "notch", "other"); 0 if unknown.
std::uint8_t edge_bit_from_name(const std::string& name);

// Random lattice for the discrete-element solver (see random_lattice.hpp for the algorithm).
struct Lattice {
  // 3 x N reference positions (z = 0) [length].
  Eigen::Matrix3Xd X;
  // Bonds (i, j) with i < j, sorted lexicographically; the Delaunay edges that remain after the
  // notch/slit is cut out.
  std::vector<std::array<int, 2>> bonds;
  // Triangles of the triangulation, counter-clockwise seen from +z (positive signed area), each
  // rotated so that its smallest index comes first, sorted lexicographically.
  std::vector<std::array<int, 3>> triangles;
  // Area of the Voronoi cell of each site clipped to the sheet [length^2]; sums to the sheet
  // area (length*width - notch area).
  std::vector<double> site_area;
  // Per bond (same order as `bonds`): length of the Voronoi facet shared by its two sites,
  // clipped to the sheet [length]. A beam of the lattice calibrated to a membrane of Young's
  // modulus E and thickness t uses k = E t * bond_dual_length / bond_length.
  std::vector<double> bond_dual_length;
  // Per site: edge:: bits of the boundary edges the site lies on; 0 exactly for interior sites.
  std::vector<std::uint8_t> edge_flags;

  int num_sites() const { return static_cast<int>(X.cols()); }
  int num_bonds() const { return static_cast<int>(bonds.size()); }
};

// Triangle mesh (FEM mesh or a user's sheet).
struct TriMesh {
  // 3 x N node positions [length].
  Eigen::Matrix3Xd V;
  // 3-node triangles; counter-clockwise seen from +z for planar meshes in z = const.
  std::vector<std::array<int, 3>> F;
  // Per node: edge:: bits; 0 for interior nodes (see make_fem_mesh / load_mesh_file).
  std::vector<std::uint8_t> edge_flags;
  // Named node sets, node indices sorted ascending (e.g. "x0", "notch", or the names of the
  // physical curve groups of a loaded file).
  std::map<std::string, std::vector<int>> node_groups;

  int num_nodes() const { return static_cast<int>(V.cols()); }
  int num_elements() const { return static_cast<int>(F.size()); }
};

}  // namespace tearlab::meshing
