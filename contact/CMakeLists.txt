# tearlab::contact — rigid tools (SDF shapes + prescribed motion), explicit DEM contact with
# Coulomb friction, implicit penalty / IPC friction / pair-repulsion potentials, and the
# broad phase for self-contact (cell list, exclusions, Verlet list). Knows no solver.
add_library(tearlab_contact
  # geometry and motion
  sdf.cpp
  tool.cpp
  # explicit (DEM) contact
  dem_contact.cpp
  # implicit potentials
  penalty_potential.cpp
  friction_potential.cpp
  pair_repulsion.cpp
  point_edge_repulsion.cpp
  # self-contact broad phase
  broad_phase.cpp
  # the tool of a scenario file (io::ToolParams -> ToolSpec)
  scenario_tool.cpp
)
add_library(tearlab::contact ALIAS tearlab_contact)
target_include_directories(tearlab_contact PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tearlab_contact
  PUBLIC Eigen3::Eigen tearlab_scenario
  PRIVATE OpenMP::OpenMP_CXX tearlab_warnings tearlab_flags)
