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

void fma_ymm(benchmark::State& state) {
    __m256d acc[kChains];
    for (int k = 0; k < kChains; ++k)
        acc[k] = _mm256_set1_pd(1.0 + k);
    const __m256d a = _mm256_set1_pd(0.999999), b = _mm256_set1_pd(1e-7);
    for (auto _ : state) {
        for (int n = 0; n < kInner; ++n)
            for (int k = 0; k < kChains; ++k)
                acc[k] = _mm256_fmadd_pd(acc[k], a, b);
        for (int k = 0; k < kChains; ++k)
            benchmark::DoNotOptimize(acc[k]);
    }
    report(state, double(state.iterations()) * kInner * kChains, 4, 2);
}
BENCHMARK(fma_ymm);

void fma_scalar(benchmark::State& state) {
    __m128d acc[kChains];
    for (int k = 0; k < kChains; ++k)
        acc[k] = _mm_set_sd(1.0 + k);
    const __m128d a = _mm_set_sd(0.999999), b = _mm_set_sd(1e-7);
    for (auto _ : state) {
        for (int n = 0; n < kInner; ++n)
            for (int k = 0; k < kChains; ++k)
                acc[k] = _mm_fmadd_sd(acc[k], a, b);
        for (int k = 0; k < kChains; ++k)
            benchmark::DoNotOptimize(acc[k]);
    }
    report(state, double(state.iterations()) * kInner * kChains, 1, 2);
}
BENCHMARK(fma_scalar);

// sqrt(sqrt(...)) tends to 1 and c / (c / x) = x: the values stay normal numbers throughout.
void sqrt_scalar(benchmark::State& state) {
    __m128d x[kChains];
    for (int k = 0; k < kChains; ++k)
        x[k] = _mm_set_sd(2.0 + k);
    for (auto _ : state) {
        for (int n = 0; n < kInner; ++n)
            for (int k = 0; k < kChains; ++k)
                x[k] = _mm_sqrt_sd(x[k], x[k]);
        for (int k = 0; k < kChains; ++k)
            benchmark::DoNotOptimize(x[k]);
    }
    report(state, double(state.iterations()) * kInner * kChains, 1, 0);
}
BENCHMARK(sqrt_scalar);

void sqrt_ymm(benchmark::State& state) {
    __m256d x[kChains];
    for (int k = 0; k < kChains; ++k)
        x[k] = _mm256_set1_pd(2.0 + k);
    for (auto _ : state) {
        for (int n = 0; n < kInner; ++n)
            for (int k = 0; k < kChains; ++k)
                x[k] = _mm256_sqrt_pd(x[k]);
        for (int k = 0; k < kChains; ++k)
            benchmark::DoNotOptimize(x[k]);
    }
    report(state, double(state.iterations()) * kInner * kChains, 4, 0);
}
BENCHMARK(sqrt_ymm);

void div_scalar(benchmark::State& state) {
    __m128d x[kChains];
    for (int k = 0; k < kChains; ++k)
        x[k] = _mm_set_sd(2.0 + k);
    const __m128d c = _mm_set_sd(3.0);
    for (auto _ : state) {
        for (int n = 0; n < kInner; ++n)
            for (int k = 0; k < kChains; ++k)
                x[k] = _mm_div_sd(c, x[k]);
        for (int k = 0; k < kChains; ++k)
            benchmark::DoNotOptimize(x[k]);
    }
    report(state, double(state.iterations()) * kInner * kChains, 1, 1);
}
BENCHMARK(div_scalar);

void div_ymm(benchmark::State& state) {
    __m256d x[kChains];
    for (int k = 0; k < kChains; ++k)
        x[k] = _mm256_set1_pd(2.0 + k);
    const __m256d c = _mm256_set1_pd(3.0);
    for (auto _ : state) {
        for (int n = 0; n < kInner; ++n)
            for (int k = 0; k < kChains; ++k)
                x[k] = _mm256_div_pd(c, x[k]);
        for (int k = 0; k < kChains; ++k)
            benchmark::DoNotOptimize(x[k]);
    }
    report(state, double(state.iterations()) * kInner * kChains, 4, 1);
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
