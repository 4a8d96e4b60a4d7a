# Micro-benchmarks (Google Benchmark). Figures, not tests: nothing here is registered with ctest.
# Run them with scripts/bench-foundation and scripts/bench-solver; the results are kept in
# docs/performance.md.

# Neighbour-table build and MLS shape functions (the numerical foundation of every step).
add_executable(mlsph-bench-foundation bench_neighbors_mls.cpp)
target_link_libraries(mlsph-bench-foundation PRIVATE mlsph::core benchmark::benchmark)

# The solver's phases on a dam-break scene (neighbour build, MLS, EOS, walls, rates, step,
# output of one frame): scripts/bench-solver.
add_executable(mlsph-bench-solver bench_solver.cpp)
target_link_libraries(mlsph-bench-solver PRIVATE mlsph::mlsph benchmark::benchmark)
target_compile_definitions(mlsph-bench-solver PRIVATE MLSPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The core's own limits (FMA, square root and division throughput), to set the figures above
# against: docs/performance.md, "How far from the limit".
add_executable(mlsph-bench-core-limits bench_core_limits.cpp)
# mlsph::core for its compile options (-march=native with MLSPH_NATIVE), as the solver is built.
target_link_libraries(mlsph-bench-core-limits PRIVATE mlsph::core benchmark::benchmark)
