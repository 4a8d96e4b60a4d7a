# Micro-benchmarks (Google Benchmark). Figures, not tests: nothing here is registered with ctest.
# Run them with scripts/bench-foundation; the results are kept in docs/performance.md.

# Neighbour-table build and MLS shape functions (the numerical foundation of every step).
add_executable(mlsph-bench-foundation bench_neighbors_mls.cpp)
target_link_libraries(mlsph-bench-foundation PRIVATE mlsph::core benchmark::benchmark)
