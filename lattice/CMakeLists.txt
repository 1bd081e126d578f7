# tearlab::lattice — the explicit discrete-element model of the paper: beam bonds, forces,
# time integration with tools/contact, and the solver driver writing the run's outputs.
add_library(tearlab_lattice
  model.cpp
  forces.cpp
  bond_block.cpp
  dynamics.cpp
  solver.cpp
  checkpoint.cpp
  guards.cpp
)
add_library(tearlab::lattice ALIAS tearlab_lattice)
target_include_directories(tearlab_lattice PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tearlab_lattice
  PUBLIC tearlab::contact tearlab::meshing tearlab::io Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE fmt::fmt tearlab_warnings tearlab_flags)
target_compile_options(tearlab_lattice PRIVATE -O3)
# the vector bond kernel: sqrt without errno, so that its lane loop vectorises (bond_block.hpp)
set_source_files_properties(bond_block.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
