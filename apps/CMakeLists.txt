# The command-line front end: wires scenario, meshing, solvers and output together.
add_executable(tearlab
  main.cpp
  commands.cpp
  run_dir.cpp
  sheet_setup.cpp
  analyse.cpp
  harness.cpp
  compare.cpp
  validate.cpp
  render.cpp
  toughness.cpp
)
target_include_directories(tearlab PRIVATE ${PROJECT_SOURCE_DIR})
# compare / validate find validation/cases, validation/reference and scripts/ here (or $TEARLAB_SOURCE_DIR)
target_compile_definitions(tearlab PRIVATE TEARLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(tearlab PRIVATE tearlab::io tearlab::meshing tearlab::lattice tearlab::fem tearlab::validation
  ${TEARLAB_VTK_RENDER_LIBRARIES} CLI11::CLI11 fmt::fmt OpenMP::OpenMP_CXX tearlab_warnings tearlab_flags)
# rendering modules register their OpenGL implementations here (else vtkRenderWindow::New() is null)
vtk_module_autoinit(TARGETS tearlab MODULES ${TEARLAB_VTK_RENDER_LIBRARIES})
