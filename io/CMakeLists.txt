# tearlab::io — scenario files (spec, parsing, validation) and run output
# (VTK frames + .pvd series, CSV histories, run log, JSON summary). Knows no solver.

# Scenario input: fmt and toml++ only (the fuzz build, TEARLAB_FUZZ, builds nothing else).
add_library(tearlab_scenario STATIC
  spec.cpp
  scenario.cpp
)
target_include_directories(tearlab_scenario PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tearlab_scenario PRIVATE tearlab_toml tearlab_fmt tearlab_warnings tearlab_flags)
if(TEARLAB_FUZZ)
  return()
endif()

# Run output.
add_library(tearlab_io
  vtk_writer.cpp
  csv_writer.cpp
  run_log.cpp
  json_summary.cpp
)
add_library(tearlab::io ALIAS tearlab_io)
target_include_directories(tearlab_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tearlab_io
  PUBLIC tearlab_scenario Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt ZLIB::ZLIB ${VTK_LIBRARIES} tearlab_warnings tearlab_flags)
vtk_module_autoinit(TARGETS tearlab_io MODULES ${VTK_LIBRARIES})
