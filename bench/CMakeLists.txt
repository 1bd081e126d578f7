# Benchmarks (Google Benchmark). Run: build/bench/bench_lattice [--benchmark_out=b.json]
add_executable(bench_lattice bench_lattice.cpp)
target_link_libraries(bench_lattice PRIVATE tearlab::lattice tearlab::meshing benchmark::benchmark
  tearlab_warnings tearlab_flags)
