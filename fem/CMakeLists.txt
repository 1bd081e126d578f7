# tearlab::fem — the implicit rotation-free Kirchhoff–Love shell: geometry jets, material and
# section law, element, model bookkeeping, Forms, PETSc Newton, incremental solver, scenario driver.
add_library(tearlab_fem
  shell_geometry.cpp
  midedge_hessian.cpp
  bending_patch.cpp
  bending_shared_gradient.cpp
  material.cpp
  shell_element.cpp
  shell_model.cpp
  forms.cpp
  petsc_newton.cpp
  self_contact.cpp
  shell_solver.cpp
  failure.cpp
  guards.cpp
  checkpoint.cpp
  scenario_run.cpp
  shell_run.cpp
)
add_library(tearlab::fem ALIAS tearlab_fem)
target_include_directories(tearlab_fem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tearlab_fem
  PUBLIC tearlab::contact tearlab::meshing tearlab::io Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE PkgConfig::PETSC MPI::MPI_C fmt::fmt tearlab_warnings tearlab_flags)
target_compile_options(tearlab_fem PRIVATE -O3)
# GCC 12 reports -Wmaybe-uninitialized inside its own avx512fintrin.h for Eigen's fixed-size
# 18 x 18 products under -march=native (a known false positive of the intrinsic headers).
target_compile_options(tearlab_fem PRIVATE -Wno-maybe-uninitialized)
