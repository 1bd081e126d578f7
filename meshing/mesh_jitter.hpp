#pragma once
// Random in-plane displacement of the interior nodes of a planar triangle mesh.
//
// Why: an element-deletion crack can only run along rows of elements, so on one mesh its path
// follows that mesh's rows; FEM runs that differ only in a seeded out-of-plane imperfection then
// cut the same rows (docs/validation.md, "Seed to seed": the quick brittle cylinder's three FEM
// seeds share one slanted path). Displacing the interior nodes by a seeded random amount gives each
// seed its own mesh, as each lattice seed has its own sites, so an ensemble over seeds samples the
// mesh as well.
//
// Rule: the nodes with edge_flags == 0 (interior: the boundary, the slit's faces and its tip keep
// their places), in index order, each by a vector uniform in the disc of radius a l_min, l_min the
// shortest edge at the node in the mesh as given (a = amplitude). A move that would leave one of
// the node's triangles with less than half of its area before the move (or inverted) is halved,
// up to four times, and otherwise not made; so every triangle keeps a positive area.
// Random numbers: std::mt19937_64 seeded with `seed`, doubles from its top 53 bits (no library
// distribution in between); two draws per interior node, whether or not it moves.
//
// The mesh must be planar (every node at the same z, within 1e-9 of its extent); the positions
// change in x and y only. Returns the number of nodes moved. Throws std::invalid_argument for an
// amplitude outside [0, 0.3] or a mesh that is not planar.

#include <cstdint>

#include "meshing/types.hpp"

namespace tearlab::meshing {

int jitter_interior_nodes(TriMesh& mesh, double amplitude, std::uint64_t seed);

}  // namespace tearlab::meshing
