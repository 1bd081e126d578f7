# Tests of tearlab::meshing (label "meshing").
tearlab_add_test(test_meshing
  SOURCES test_random_lattice.cpp test_fem_mesh.cpp test_mesh_jitter.cpp test_random_band.cpp test_stats.cpp
  LIBS tearlab::meshing gmsh::gmsh
  LABELS meshing)

# Probe for timing/statistics of large lattices (not a test; see lattice_probe.cpp).
add_executable(tearlab_meshing_probe lattice_probe.cpp)
target_link_libraries(tearlab_meshing_probe PRIVATE tearlab::meshing tearlab_warnings tearlab_flags)
