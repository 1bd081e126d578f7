tearlab_add_test(test_lattice
  SOURCES test_beam_bond.cpp test_bond_block.cpp test_bond_dashpot.cpp test_cuts.cpp test_dynamics.cpp test_calibration.cpp test_toughness.cpp test_checkpoint.cpp test_guards.cpp
  LIBS tearlab::lattice
  LABELS lattice)

# The lane loop of the vector bond kernel is vectorised (lattice/bond_block.hpp). The test compiles
# lattice/bond_block.cpp afresh with the flags the library uses for it (-O3 -fno-math-errno
# -fopenmp -march=native) and GCC's -fopt-info-vec-optimized report, which must name the loop: a
# change that leaves the loop scalar is otherwise silent (it was on AVX2 hosts until 2026-12-21,
# where the bond kernel then ran 2.5 times slower). Only with GCC, for a host with AVX2 (SSE2 alone
# leaves the loop scalar), and not in the sanitizer build.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND TEARLAB_NATIVE AND NOT TEARLAB_SANITIZE)
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_FLAGS -march=native)
  check_cxx_source_compiles("#ifndef __AVX2__\n#error no AVX2\n#endif\nint main() { return 0; }" TEARLAB_HOST_HAS_AVX2)
  unset(CMAKE_REQUIRED_FLAGS)
  if(TEARLAB_HOST_HAS_AVX2)
    add_test(NAME BondBlock.LaneLoopIsVectorised
             COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                     "-DEIGEN=${EIGEN3_INCLUDE_DIRS}" -DWORK=${CMAKE_CURRENT_BINARY_DIR}/vectorisation_check
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/check_vectorised.cmake)
    set_tests_properties(BondBlock.LaneLoopIsVectorised PROPERTIES LABELS lattice TIMEOUT 120)
  endif()
endif()
