# cmake -DCXX=g++ -DSOURCE_DIR=DIR -DEIGEN=DIR -DWORK=DIR -P check_vectorised.cmake
# Compiles DIR/lattice/bond_block.cpp as the library does and fails unless GCC's report of the
# loops it vectorised names the file's loop (the lane loop of bond_block(), its only loop).
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
set(report "${WORK}/report.txt")
execute_process(
  COMMAND "${CXX}" -std=c++17 -O3 -fopenmp -march=native -fno-math-errno -DNDEBUG -I${SOURCE_DIR} -isystem ${EIGEN}
          -fopt-info-vec-optimized=${report} -c ${SOURCE_DIR}/lattice/bond_block.cpp -o ${WORK}/bond_block.o
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "compiling lattice/bond_block.cpp failed (${rc}):\n${err}")
endif()
set(text "")
if(EXISTS "${report}")
  file(READ "${report}" text)
endif()
if(NOT text MATCHES "bond_block\\.cpp:[0-9]+:[0-9]+: optimized: loop vectorized")
  message(FATAL_ERROR "the lane loop of lattice/bond_block.cpp is not vectorised (GCC's report: '${text}'). "
                      "Compile it with -fopt-info-vec-missed to see why; lattice/bond_block.hpp: no branch in the loop.")
endif()
string(REGEX MATCH "bond_block\\.cpp:[0-9]+:[0-9]+: optimized: loop vectorized[^\n]*" line "${text}")
message(STATUS "${line}")
