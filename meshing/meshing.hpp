#pragma once
// Umbrella header of the meshing module (tearlab::meshing): sheet geometry, random lattices for
// the discrete-element solver, FEM triangle meshes through gmsh, and their statistics.
#include "meshing/fem_mesh.hpp"
#include "meshing/random_lattice.hpp"
#include "meshing/stats.hpp"
#include "meshing/types.hpp"
