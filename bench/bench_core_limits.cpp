// What one core of this machine can do at most, to set the solver's figures against (Google
// Benchmark): the throughput of double-precision FMA (scalar and 4-wide AVX2), square root and
// division (scalar and 4-wide). Each loop runs independent dependency chains, more of them than
// the instruction's latency needs to fill its pipes, so the time per operation is the
// reciprocal throughput, not the latency. docs/performance.md, "How far from the limit", uses
// these to ask whether 0.5 us a particle-step can be reached at all. Run:
//   build/release/bin/mlsph-bench-core-limits
#include <benchmark/benchmark.h>

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>

namespace {

constexpr int kChains = 10; // FMA: latency 5 x 2 pipes on Zen 1; sqrt, div: ample

// Throughput figures as counters: ns per instruction, lanes per instruction, and flops per
// second where the instruction is arithmetic (an FMA counts 2 a lane).
void report(benchmark::State& state, double instructions, int lanes, int flops_per_lane) {
    state.counters["ns_per_instruction"] =
        benchmark::Counter(instructions, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    state.counters["lanes"] = lanes;
    if (flops_per_lane > 0)
        state.counters["flops"] =
            benchmark::Counter(instructions * lanes * flops_per_lane, benchmark::Counter::kIsRate);
}

constexpr int kInner = 1000;

// kChains independent chains x_k <- op(x_k), started at 2 + k in every lane.
template <class V, class Set, class Op>
void chains(benchmark::State& state, Set set, Op op, int lanes, int flops_per_lane) {
    V x[kChains];
    for (int k = 0; k < kChains; ++k)
        x[k] = set(2.0 + k);
    for (auto _ : state) {
        for (int n = 0; n < kInner; ++n)
            for (int k = 0; k < kChains; ++k)
                x[k] = op(x[k]);
        for (int k = 0; k < kChains; ++k)
            benchmark::DoNotOptimize(x[k]);
    }
    report(state, double(state.iterations()) * kInner * kChains, lanes, flops_per_lane);
}

// x <- 0.999999 x + 1e-7 stays near its start; sqrt(sqrt(...)) tends to 1; 3 / (3 / x) = x: the
// values stay normal numbers throughout.
void fma_ymm(benchmark::State& state) {
    const __m256d a = _mm256_set1_pd(0.999999), b = _mm256_set1_pd(1e-7);
    chains<__m256d>(
        state, [](double v) { return _mm256_set1_pd(v); },
        [&](__m256d x) { return _mm256_fmadd_pd(x, a, b); }, 4, 2);
}
BENCHMARK(fma_ymm);

void fma_scalar(benchmark::State& state) {
    const __m128d a = _mm_set_sd(0.999999), b = _mm_set_sd(1e-7);
    chains<__m128d>(
        state, [](double v) { return _mm_set_sd(v); },
        [&](__m128d x) { return _mm_fmadd_sd(x, a, b); }, 1, 2);
}
BENCHMARK(fma_scalar);

void sqrt_scalar(benchmark::State& state) {
    chains<__m128d>(
        state, [](double v) { return _mm_set_sd(v); }, [](__m128d x) { return _mm_sqrt_sd(x, x); },
        1, 0);
}
BENCHMARK(sqrt_scalar);

void sqrt_ymm(benchmark::State& state) {
    chains<__m256d>(
        state, [](double v) { return _mm256_set1_pd(v); },
        [](__m256d x) { return _mm256_sqrt_pd(x); }, 4, 0);
}
BENCHMARK(sqrt_ymm);

void div_scalar(benchmark::State& state) {
    const __m128d c = _mm_set_sd(3.0);
    chains<__m128d>(
        state, [](double v) { return _mm_set_sd(v); }, [&](__m128d x) { return _mm_div_sd(c, x); },
        1, 1);
}
BENCHMARK(div_scalar);

void div_ymm(benchmark::State& state) {
    const __m256d c = _mm256_set1_pd(3.0);
    chains<__m256d>(
        state, [](double v) { return _mm256_set1_pd(v); },
        [&](__m256d x) { return _mm256_div_pd(c, x); }, 4, 1);
}
BENCHMARK(div_ymm);

} // namespace

#else
// Without AVX2 and FMA (a build without -march=native on an older core) there is nothing to
// measure: say so rather than print figures of another instruction set.
static void core_limits_need_avx2_fma(benchmark::State& state) {
    for (auto _ : state) {
    }
    state.SkipWithError(
        "built without AVX2/FMA (the release preset's -march=native provides them)");
}
BENCHMARK(core_limits_need_avx2_fma);
#endif

BENCHMARK_MAIN();
