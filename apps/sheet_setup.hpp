#pragma once
// From a scenario to the sheet discretisations: the random lattice (lattice solver) and the
// triangle mesh (FEM), from the scenario's rectangle-with-notch or from the user's gmsh file
// (sheet.mesh_file), plus their reference-configuration VTK frames.

#include "io/run_log.hpp"
#include "io/scenario.hpp"
#include "io/vtk_writer.hpp"
#include "meshing/types.hpp"

namespace tearlab::app {

meshing::SheetGeometry sheet_geometry(const io::Scenario& s);
meshing::Lattice build_lattice(const io::Scenario& s, io::RunLog& log);
/// The FEM mesh of the scenario (the rectangle at solver.fem.mesh_size with the refined band, or
/// sheet.mesh_file); build_fem_mesh also logs its size and time.
meshing::TriMesh make_scenario_fem_mesh(const io::Scenario& s);
meshing::TriMesh build_fem_mesh(const io::Scenario& s, io::RunLog& log);
/// solver.fem.mesh_jitter on a sheet.mesh_file that is not planar is bad input: throws
/// io::SpecError naming the key (make_scenario_fem_mesh's, which is called to see: the file is
/// read once more when the run makes its mesh; generated sheets are planar and cost nothing here).
/// Called before a run directory is made.
void check_fem_mesh_jitter(const io::Scenario& s);

/// The lattice in its reference configuration: sites with area, edge flags and clamp flags,
/// bonds as line cells with length and dual (Voronoi facet) length.
io::Frame lattice_reference_frame(const io::Scenario& s, const meshing::Lattice& lat);
/// The FEM mesh: triangles with element quality and node edge flags.
io::Frame fem_mesh_frame(const io::Scenario& s, const meshing::TriMesh& mesh);

}  // namespace tearlab::app
