# tearlab::io — scenario files (spec, parsing, validation) and run output
# (VTK frames + .pvd series, CSV histories, run log, JSON summary). Knows no solver.
add_library(tearlab_io
  # scenario input
  spec.cpp
  scenario.cpp
  # run output
  vtk_writer.cpp
  csv_writer.cpp
  run_log.cpp
  json_summary.cpp
)
add_library(tearlab::io ALIAS tearlab_io)
target_include_directories(tearlab_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tearlab_io
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::TOMLPP fmt::fmt ${VTK_LIBRARIES} tearlab_warnings tearlab_flags)
vtk_module_autoinit(TARGETS tearlab_io MODULES ${VTK_LIBRARIES})
