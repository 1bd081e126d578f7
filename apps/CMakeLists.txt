# The command-line front end: wires scenario, meshing, solvers and output together.
add_executable(tearlab
  main.cpp
  commands.cpp
  run_dir.cpp
  sheet_setup.cpp
  analyse.cpp
)
target_include_directories(tearlab PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(tearlab PRIVATE tearlab::io tearlab::meshing tearlab::lattice tearlab::validation
  CLI11::CLI11 fmt::fmt OpenMP::OpenMP_CXX tearlab_warnings tearlab_flags)
