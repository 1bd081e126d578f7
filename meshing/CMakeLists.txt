# tearlab::meshing — sheet geometry, random lattices (DEM), triangle meshes (FEM) through gmsh.
add_library(tearlab_meshing
  types.cpp
  random_lattice.cpp
  fem_mesh.cpp
  mesh_jitter.cpp
  random_band.cpp
  stats.cpp
  detail/gmsh_session.cpp
)
add_library(tearlab::meshing ALIAS tearlab_meshing)
target_include_directories(tearlab_meshing PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tearlab_meshing
  PUBLIC Eigen3::Eigen
  PRIVATE gmsh::gmsh tearlab_warnings tearlab_flags)
set_target_properties(tearlab_meshing PROPERTIES POSITION_INDEPENDENT_CODE ON)
