cmake_minimum_required(VERSION 3.20)
project(tearlab VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TEARLAB_TESTS "Build the test suite" ON)
option(TEARLAB_BENCH "Build the benchmarks" ON)
option(TEARLAB_NATIVE "Compile for the host CPU (-march=native)" ON)
option(TEARLAB_SANITIZE "Build with AddressSanitizer and UBSan" OFF)

# ---------------------------------------------------------------- dependencies
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(MPI REQUIRED COMPONENTS C)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc)   # PETSc.pc lacks the MPI include dir: link MPI::MPI_C too
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(fmt REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# VTK: list components; keep HDF5-based IO modules out (PETSc links another HDF5).
find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)

# gmsh ships neither a CMake config nor a .pc file.
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(GMSH_LIBRARY NAMES gmsh REQUIRED)
add_library(gmsh::gmsh UNKNOWN IMPORTED)
set_target_properties(gmsh::gmsh PROPERTIES
  IMPORTED_LOCATION "${GMSH_LIBRARY}" INTERFACE_INCLUDE_DIRECTORIES "${GMSH_INCLUDE_DIR}")

# ---------------------------------------------------------------- warnings / flags
add_library(tearlab_warnings INTERFACE)
target_compile_options(tearlab_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow)
add_library(tearlab_flags INTERFACE)
if(TEARLAB_NATIVE)
  target_compile_options(tearlab_flags INTERFACE -march=native)
endif()
if(TEARLAB_SANITIZE)
  target_compile_options(tearlab_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(tearlab_flags INTERFACE -fsanitize=address,undefined)
endif()

# One library per folder; dependencies point one way:
#   io, meshing, contact  <-  lattice, fem  <-  validation  <-  apps
foreach(dir io meshing contact lattice fem validation)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/apps/CMakeLists.txt)
  add_subdirectory(apps)
endif()

if(TEARLAB_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(TEARLAB_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
    add_subdirectory(bench)
  endif()
endif()
