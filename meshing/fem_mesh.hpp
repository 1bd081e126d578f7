#pragma once
// Triangle meshes for the shell FEM solver, made or read through gmsh 4.8.
//
// make_fem_mesh builds the sheet [0, L] x [-W/2, W/2] minus the notch with gmsh's built-in
// ("geo") kernel and meshes it with linear triangles (Mesh.Algorithm 6, Frontal-Delaunay, by
// default). Element size: a uniform target `size`, optionally refined to `band_size` in a band
// |y - notch_y| <= band_halfwidth, x >= notch_length - band_halfwidth (the path the crack will
// take, ahead of the notch tip), via a gmsh "Box" size field (VIn = band_size inside the box,
// VOut = size outside, linear growth over `band_transition` outside the box; gmsh reference
// manual, section "Specifying mesh element sizes"). With a size field the sizes from geometry
// points, curvature and boundary extension are switched off, so the field alone sets the size.
//
// Slits. A slit (notch_length > 0, notch_width = 0) is meshed as a line embedded in the surface
// (gmsh::model::mesh::embed), so element edges run along it, and then cut: every node on the
// slit line with x < notch_length (the mouth node at x = 0 included, the tip node excluded) is
// duplicated, and triangles on the +y side (centroid y > notch_y) are switched to the
// duplicates. The two faces are therefore geometrically coincident but topologically separate
// (a true zero-width cut); the originals lie on the -y face, the duplicates on the +y face and
// are appended after all gmsh nodes. Both carry the NOTCH bit.
//
// Random band (random_band = true, needs a band): the band's interior nodes are placed by
// random sequential addition from band_seed (meshing/random_band.hpp) and embedded in the surface
// as points (gmsh::model::mesh::embed), so gmsh's triangulation of the band has its element rows
// from the seed. gmsh still places the boundary nodes and the nodes outside the band; its size
// inside the box is then 1.1 band_size, so that it fills only the gaps between the seeded nodes
// (at band_size it added 12 % more nodes, 1 424 against gmsh's own band's 1 272, and the band's
// mean edge came out 1.87 against 1.99; with 1.1 the mean edge is band_size within 2 % and the
// node count within 2 % of gmsh's own band's, measured on the quick cylinder's sheet).
//
// Node order: gmsh's node order (by tag), then slit duplicates. Triangles are CCW seen from +z.
// Edge flags / node groups: nodes on x = 0, x = L, y = -W/2, y = +W/2 and on the notch faces
// get X0, X1, Y0, Y1, NOTCH (tolerance 1e-9 * max(L, W)); node_groups holds the same sets under
// the names "x0", "x1", "y0", "y1", "notch".
//
// All lengths in the caller's unit (h = 1 in the non-dimensional model).

#include "meshing/types.hpp"

#include <cstdint>
#include <string>

namespace tearlab::meshing {

struct FemMeshOptions {
  // Target element size (edge length) away from the band [length], > 0.
  double size = 1.0;
  // Element size inside the refinement band [length]; <= 0 or >= size: no band.
  double band_size = 0.0;
  // Half-width of the band around y = notch_y [length].
  double band_halfwidth = 0.0;
  // Width over which the size grows from band_size to size outside the band [length];
  // < 0: use band_halfwidth.
  double band_transition = -1.0;
  // gmsh Mesh.Algorithm for 2-D: 1 MeshAdapt, 5 Delaunay, 6 Frontal-Delaunay (default).
  int algorithm = 6;
  // Random band: the band's interior nodes are a seeded random set (meshing/random_band.hpp),
  // embedded in the surface before gmsh meshes it, instead of the nodes gmsh's algorithm places.
  bool random_band = false;
  std::uint64_t band_seed = 1;
};

// Mesh of the sheet `g` (see above). Throws std::invalid_argument for an invalid geometry or
// options and std::runtime_error if gmsh fails.
TriMesh make_fem_mesh(const SheetGeometry& g, const FemMeshOptions& opt);

// Reads a user's mesh or geometry file with gmsh::merge into a fresh gmsh model:
//   .msh (any version gmsh reads): nodes and 3-node triangles (gmsh element type 2) are read as
//        stored; other element types are ignored;
//   .geo and CAD files (.step, .stp, .brep, .iges, .igs): opened, then meshed in 2-D
//        (gmsh::model::mesh::generate(2)) with the options the file sets.
// Only nodes used by triangles are kept, in ascending tag order. Triangles are oriented CCW seen
// from +z when the mesh is planar (z = const). Physical groups of points, curves and surfaces
// (dimensions 0, 1, 2) become node_groups under their physical name (unnamed groups: "point_<tag>",
// "curve_<tag>", "surface_<tag>"; a name given in several dimensions: the union of their nodes);
// curve groups named "x0", "x1", "y0", "y1" or "notch" (any case) also set the corresponding edge
// bits in edge_flags;
// every other boundary node (on an edge used by one triangle) gets edge::OTHER, so
// edge_flags != 0 exactly on boundary nodes.
// Throws std::runtime_error naming the path if the file is missing or unreadable, if gmsh
// reports an error while reading it, or if it yields no 3-node triangle.
TriMesh load_mesh_file(const std::string& path);

}  // namespace tearlab::meshing
