# The command-line front end, run as a user would: exit codes, messages, output layout.
tearlab_add_test(test_app
  SOURCES test_cli.cpp test_resume.cpp test_blowup.cpp
  LIBS tearlab::io ${VTK_LIBRARIES}
  LABELS app)
target_compile_definitions(test_app PRIVATE TEARLAB_BIN="$<TARGET_FILE:tearlab>")
add_dependencies(test_app tearlab)

# End-to-end runs of the paper's scenarios at reduced size (minutes).
tearlab_add_test(test_scenarios
  SOURCES test_scenarios.cpp
  LIBS tearlab::io
  LABELS scenario
  TIMEOUT 2400)
target_compile_definitions(test_scenarios PRIVATE TEARLAB_BIN="$<TARGET_FILE:tearlab>")
add_dependencies(test_scenarios tearlab)

# Shell problems through the command line (label petsc: the FEM process, PETSc and Open MPI keep
# allocations until exit, so the sanitizer run checks these without leak detection).
tearlab_add_test(test_app_shell
  SOURCES test_shell.cpp
  LIBS tearlab::io
  LABELS app petsc)
target_compile_definitions(test_app_shell PRIVATE TEARLAB_BIN="$<TARGET_FILE:tearlab>")
add_dependencies(test_app_shell tearlab)

# The front end under `mpiexec -n 2` (label mpi: left out of the sanitizer run).
tearlab_add_test(test_app_mpi
  SOURCES test_mpi_cli.cpp
  LIBS tearlab::io
  LABELS app mpi
  TIMEOUT 600)
target_compile_definitions(test_app_mpi PRIVATE TEARLAB_BIN="$<TARGET_FILE:tearlab>"
                                                TEARLAB_MPIEXEC="${MPIEXEC_EXECUTABLE}")
add_dependencies(test_app_mpi tearlab)
# GCC 12's false -Wmaybe-uninitialized inside avx512fintrin.h for Eigen reductions (as in fem/).
target_compile_options(test_app_mpi PRIVATE -Wno-maybe-uninitialized)

# `tearlab render` on lattice and FEM run directories, without a display (label render: the
# OpenGL driver keeps allocations until exit, so the sanitizer run checks these without leak
# detection; label petsc: the FEM run).
tearlab_add_test(test_render
  SOURCES test_render.cpp
  LIBS tearlab::io ${TEARLAB_VTK_RENDER_LIBRARIES}
  LABELS app render petsc)
target_compile_definitions(test_render PRIVATE TEARLAB_BIN="$<TARGET_FILE:tearlab>")
add_dependencies(test_render tearlab)

# scripts/paraview.sh (the ParaView view of a run) on a short lattice run that the driver makes;
# skipped (exit 77) where ParaView is not installed (scripts/install_paraview.sh).
add_test(NAME paraview_view
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/paraview_check.sh
                 ${CMAKE_CURRENT_BINARY_DIR}/paraview_run $<TARGET_FILE:tearlab>)
set_tests_properties(paraview_view PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS "app;render")

# `tearlab toughness`: the trouser tear of validation/toughness.hpp (lattice, seconds; the FEM
# pair is a disabled test of a known defect), and the calibrated pair on the quick brittle
# cylinder (one pair through `tearlab compare`, three seeds of each through `tearlab validate`).
tearlab_add_test(test_app_toughness
  SOURCES test_toughness.cpp
  LIBS tearlab::io tearlab::validation
  LABELS app)
target_compile_definitions(test_app_toughness PRIVATE TEARLAB_BIN="$<TARGET_FILE:tearlab>"
                                                      TEARLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_app_toughness tearlab)
