# FEM tests: kernels (no PETSc needed, but the shared main initialises it), benchmarks, MPI.
add_library(tearlab_fem_test_main OBJECT test_main.cpp)
target_link_libraries(tearlab_fem_test_main PRIVATE GTest::gtest PkgConfig::PETSC MPI::MPI_C tearlab_flags)

function(tearlab_add_fem_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LABELS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 900)
  endif()
  add_executable(${name} ${T_SOURCES} $<TARGET_OBJECTS:tearlab_fem_test_main>)
  target_link_libraries(${name} PRIVATE tearlab::fem PkgConfig::PETSC MPI::MPI_C GTest::gtest
                        tearlab_warnings tearlab_flags)
  target_compile_definitions(${name} PRIVATE TEARLAB_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/../data"
                                             TEARLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(${name} PRIVATE -Wno-maybe-uninitialized)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${T_TIMEOUT})
  tearlab_label_discovered_tests(${name} "fem;${T_LABELS}")
endfunction()

tearlab_add_fem_test(test_fem_kernels SOURCES test_kernels.cpp test_forms.cpp)
# The quadratic-patch (EBST) curvature: jets, exactness on quadratic surfaces, ghosts, element.
tearlab_add_fem_test(test_fem_bending_patch SOURCES test_bending_patch.cpp)
tearlab_add_fem_test(test_fem_benchmarks SOURCES test_benchmarks.cpp)
# The Newton driver's Hessian hook and the hybrid (projected, then exact) strategy.
tearlab_add_fem_test(test_fem_newton SOURCES test_newton.cpp)
# The two linear solvers of a Newton iteration (LU; GMRES + ILU(1) with its fallback to the LU).
tearlab_add_fem_test(test_fem_linear_solver SOURCES test_linear_solver.cpp)

# Serial vs 2 ranks: the binary runs under mpiexec -n 2 (root and oversubscription allowed).
tearlab_add_fem_test(test_fem_mpi SOURCES test_mpi.cpp)
add_test(NAME FemMpi.TwoRanks
         COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 $<TARGET_FILE:test_fem_mpi>)
set_tests_properties(FemMpi.TwoRanks PROPERTIES LABELS "fem;mpi" TIMEOUT 600
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
tearlab_add_fem_test(test_fem_deletion SOURCES test_deletion.cpp)
# The linear obstacle course: Scordelis–Lo roof, pinched hemisphere, pinched cylinder.
tearlab_add_fem_test(test_fem_obstacle_course SOURCES test_obstacle_course.cpp)
# Checkpoint/restart and blow-up guards of the FEM solver.
tearlab_add_fem_test(test_fem_restart SOURCES test_restart.cpp)
# Self-contact of the shell: the form's derivatives, and a cantilever pressed onto a sheet.
tearlab_add_fem_test(test_fem_self_contact SOURCES test_self_contact.cpp)
