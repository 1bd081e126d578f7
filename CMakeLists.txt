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
option(TEARLAB_SANITIZE "Build with AddressSanitizer and UBSan (scripts/sanitize.sh, build-asan/)" OFF)
option(TEARLAB_FUZZ "Build only the scenario parser and its libFuzzer target (clang; scripts/fuzz.sh, build-fuzz/)" OFF)

# ---------------------------------------------------------------- fuzz build
# The scenario parser (io/spec.cpp, io/scenario.cpp) with toml++ and fmt compiled in (header
# only), all instrumented for libFuzzer, ASan and UBSan; nothing else of the project is built.
if(TEARLAB_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TEARLAB_FUZZ needs clang++ (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(TOMLPP REQUIRED tomlplusplus)
  find_package(fmt REQUIRED)
  add_library(tearlab_warnings INTERFACE)
  target_compile_options(tearlab_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow)
  add_library(tearlab_flags INTERFACE)
  set(TEARLAB_SAN -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_compile_options(tearlab_flags INTERFACE ${TEARLAB_SAN} -fsanitize=fuzzer-no-link -g)
  target_link_options(tearlab_flags INTERFACE ${TEARLAB_SAN})
  add_library(tearlab_toml INTERFACE)
  target_include_directories(tearlab_toml SYSTEM INTERFACE ${TOMLPP_INCLUDE_DIRS})
  target_compile_definitions(tearlab_toml INTERFACE TOML_HEADER_ONLY=1)
  add_library(tearlab_fmt ALIAS fmt::fmt-header-only)
  add_subdirectory(io)
  add_subdirectory(tests/fuzz)
  return()
endif()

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
# `tearlab render` (apps/render.cpp) alone links VTK's renderer (OpenGL through X: under Xvfb
# on a machine without a display); every other target links the I/O components only.
find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML IOImage FiltersCore
  RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation InteractionStyle)
set(TEARLAB_VTK_RENDER_LIBRARIES ${VTK_LIBRARIES})
find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
find_package(ZLIB REQUIRED)  # the .vtu writer's compression (io/vtk_writer.cpp)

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
  # every UBSan finding aborts (a report fails the test); ASan aborts by default
  target_compile_options(tearlab_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                 -fno-sanitize-recover=undefined)
  target_link_options(tearlab_flags INTERFACE -fsanitize=address,undefined)
  target_compile_definitions(tearlab_flags INTERFACE TEARLAB_SANITIZE=1)
endif()
# toml++: the shared library of the distribution, or (sanitizer build) compiled in from its
# headers so that the parser is instrumented too.
add_library(tearlab_toml INTERFACE)
if(TEARLAB_SANITIZE)
  target_include_directories(tearlab_toml SYSTEM INTERFACE ${TOMLPP_INCLUDE_DIRS})
  target_compile_definitions(tearlab_toml INTERFACE TOML_HEADER_ONLY=1)
else()
  target_link_libraries(tearlab_toml INTERFACE PkgConfig::TOMLPP)
endif()
add_library(tearlab_fmt ALIAS fmt::fmt)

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
