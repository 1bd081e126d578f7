# Benchmarks (Google Benchmark). Run: build/bench/bench_lattice [--benchmark_out=b.json]
add_executable(bench_lattice bench_lattice.cpp)
target_link_libraries(bench_lattice PRIVATE tearlab::lattice tearlab::meshing benchmark::benchmark
  tearlab_warnings tearlab_flags)

# FEM: a timed run (not Google Benchmark: it runs under mpiexec too), see bench_fem.cpp.
add_executable(bench_fem bench_fem.cpp)
target_link_libraries(bench_fem PRIVATE tearlab::fem PkgConfig::PETSC MPI::MPI_C tearlab_warnings tearlab_flags)
target_compile_options(bench_fem PRIVATE -Wno-maybe-uninitialized)
