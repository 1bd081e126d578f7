#pragma once
// Seeded random nodes for the FEM mesh's refined band (solver.fem.band_mesh = "random").
//
// Why: an element-deletion crack runs along rows of elements. On gmsh's Frontal-Delaunay mesh
// of the band those rows are the same for every seed, and the FEM's crack follows them: the quick
// brittle cylinder's path is mirrored exactly when the mesh is mirrored (y -> -y), whatever the
// seeded out-of-plane imperfection, and an in-plane jitter of the nodes by 0.2 of an edge leaves
// it (docs/validation.md, "What sets the FEM's path"). The lattice's sites are a new random set
// for every seed. These nodes give the FEM's band the same: a random set per seed, which gmsh then
// triangulates (they are embedded in the surface), so that each seed has its own element rows.
//
// Rule: random sequential addition (RSA; Widom 1966, Feder 1980), as for the lattice's interior
// sites (meshing/random_lattice.hpp, step 2): candidates uniform in the band's box are accepted
// when they lie in the material (outside the notch), at least `clearance` from every boundary
// segment and at least d_min = min_spacing s from every accepted node. The target count is
//   N = round(rho A_usable),   rho = 2 / (sqrt(3) s^2),
// the node density of a triangular lattice of edge s (so the mean edge is about s, as gmsh's
// band of size s), A_usable the box area that satisfies the first two conditions (measured on a
// 256 x 256 grid of cell centres). With min_spacing = 0.7 the covered fraction is
// pi d_min^2 rho / 4 = 0.44, below RSA's jamming limit 0.547. If N nodes cannot be placed in
// max_attempts_per_node N candidates, std::runtime_error.
// Random numbers: std::mt19937_64 seeded with SplitMix64's finaliser of seed xor a fixed tag (so
// that a sheet seed's band is not drawn from its lattice's stream: the lattice seeds the same
// generator with the seed itself), doubles from its top 53 bits (no library distribution), two
// draws per candidate: one seed gives the same nodes on every machine.
// Options: min_spacing in [0.1, 2], density in (0, 10], clearance >= 0, max_attempts_per_node
// >= 1, else std::invalid_argument.

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

namespace tearlab::meshing {

struct RandomBandOptions {
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0;  // the band's box [length]
  double spacing = 1;                                 // s, the band's element size [length]
  double min_spacing = 0.7;                           // d_min / s
  double clearance = 0.5;                             // distance to the boundary / s
  double density = 1.0;                               // rho in units of 2 / (sqrt(3) s^2)
  int max_attempts_per_node = 2000;
  std::uint64_t seed = 1;
};

// A segment of the sheet's boundary (outer edges, the notch's faces, the slit line).
struct Segment2 {
  std::array<double, 2> a, b;
};

// Random nodes in the box (see above); `inside(x, y)` says whether a point is material (the
// notch excluded); `boundary` are the segments to keep `clearance` from. Throws
// std::invalid_argument for an empty box or a spacing <= 0, std::runtime_error if RSA jams.
std::vector<std::array<double, 2>> random_band_nodes(const RandomBandOptions& opt,
                                                     const std::vector<Segment2>& boundary,
                                                     const std::function<bool(double, double)>& inside);

}  // namespace tearlab::meshing
