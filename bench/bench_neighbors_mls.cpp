// Micro-benchmarks of the numerical foundation: the cell-list neighbour table
// (NeighborSearch::build) and the MLS shape functions (MlsShapeFunctions::compute: moments,
// N and grad N), separately and together, on a jittered lattice.
//
// Scene: a square (cube) lattice of spacing dx = 1 with every coordinate jittered by a uniform
// offset in [-0.1, 0.1] dx (fixed seed), Wendland C2, h = 1.3 dx in 2D (support 2.6 dx, ~21
// neighbours including self) and h = 1.2 dx in 3D, open domain, no skin, V = dx^Dim, classical
// weighting. The particles are sorted by cell once (cell_order + a reorder of the positions),
// as the solver does, before anything is timed.
//
// Counters: ns_per_particle (wall time of one call / particle count) and neighbours (mean row
// length of the table, self included). Every benchmark uses real time, so the threaded runs
// are not charged the CPU time of both threads.
//
// Usage: mlsph-bench-foundation [Google Benchmark flags]; see scripts/bench-foundation.
#include "mlsph/core/particle_set.hpp"
#include "mlsph/kernels/wendland_c2.hpp"
#include "mlsph/mls/mls_shape_functions.hpp"
#include "mlsph/neighbors/neighbor_search.hpp"

#include <benchmark/benchmark.h>
#include <omp.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace mlsph;

constexpr Real dx = 1.0;
constexpr Real jitter = 0.1; // amplitude of the uniform jitter, in units of dx

template <int Dim>
constexpr Real h_over_dx = Dim == 2 ? 1.3 : 1.2;

/// A prepared scene: sorted, jittered positions, their volumes, the search and (once built)
/// the table. Kept between benchmarks of the same size so that set-up is paid once.
template <int Dim>
struct Scene {
    Index n = 0;
    std::vector<Vec<Dim>> x;
    std::vector<Real> volume;
    WendlandC2<Dim> kernel{h_over_dx<Dim> * dx};
    NeighborSearch<Dim> search{kernel.support_radius()};
    NeighborTable table;
    bool table_built = false;
};

template <int Dim>
Scene<Dim>& scene(Index n_requested) {
    static std::unique_ptr<Scene<Dim>> cached;
    static Index cached_request = -1;
    if (cached && cached_request == n_requested)
        return *cached;
    cached.reset(); // free the previous (possibly large) scene first
    auto s = std::make_unique<Scene<Dim>>();
    const Index side =
        static_cast<Index>(std::lround(std::pow(static_cast<double>(n_requested), 1.0 / Dim)));
    Index n = 1;
    for (int k = 0; k < Dim; ++k)
        n *= side;
    std::mt19937_64 rng(20240611);
    std::uniform_real_distribution<Real> u(-jitter * dx, jitter * dx);
    std::vector<Vec<Dim>> x;
    x.reserve(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) {
        Vec<Dim> p;
        Index code = i;
        for (int k = 0; k < Dim; ++k) {
            p[k] = (code % side) * dx + u(rng);
            code /= side;
        }
        x.push_back(p);
    }
    // Sort by cell as the solver does, so that rows touch nearby memory.
    const std::vector<Index> order = s->search.cell_order(x);
    ParticleSet<Dim>::apply_permutation(x, order);
    s->n = n;
    s->x = std::move(x);
    s->volume.assign(static_cast<std::size_t>(n), std::pow(dx, Dim));
    cached = std::move(s);
    cached_request = n_requested;
    return *cached;
}

template <int Dim>
NeighborTable& table_of(Scene<Dim>& s) {
    if (!s.table_built) {
        s.search.build(s.x, s.table);
        s.table_built = true;
    }
    return s.table;
}

void set_counters(benchmark::State& state, Index n, const NeighborTable& t) {
    // n * 1e-9 particles per iteration, as a rate (per second) and inverted: ns per particle.
    state.counters["ns_per_particle"] = benchmark::Counter(
        static_cast<double>(n) * 1e-9,
        benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
    state.counters["neighbours"] =
        static_cast<double>(t.num_pairs()) / static_cast<double>(std::max<Index>(n, 1));
    state.counters["particles"] = static_cast<double>(n);
    state.counters["threads"] = static_cast<double>(omp_get_max_threads());
}

// Args: {requested particle count, OpenMP threads}.
template <int Dim>
void bm_build(benchmark::State& state) {
    omp_set_num_threads(static_cast<int>(state.range(1)));
    Scene<Dim>& s = scene<Dim>(static_cast<Index>(state.range(0)));
    NeighborTable t;
    for (auto _ : state) {
        s.search.build(s.x, t);
        benchmark::DoNotOptimize(t.neighbors.data());
        benchmark::ClobberMemory();
    }
    set_counters(state, s.n, t);
}

template <int Dim>
void bm_mls(benchmark::State& state, MlsDerivative derivative) {
    omp_set_num_threads(static_cast<int>(state.range(1)));
    Scene<Dim>& s = scene<Dim>(static_cast<Index>(state.range(0)));
    const NeighborTable& t = table_of(s);
    MlsSettings settings;
    settings.derivative = derivative;
    MlsShapeFunctions<Dim> mls;
    for (auto _ : state) {
        mls.compute(s.kernel, s.x, s.volume, t, settings);
        benchmark::DoNotOptimize(mls.dN.data());
        benchmark::ClobberMemory();
    }
    if (mls.fallback_count != 0)
        state.SkipWithError("MLS fell back to order 0 on a regular lattice");
    set_counters(state, s.n, t);
}

template <int Dim>
void bm_build_mls(benchmark::State& state, MlsDerivative derivative) {
    omp_set_num_threads(static_cast<int>(state.range(1)));
    Scene<Dim>& s = scene<Dim>(static_cast<Index>(state.range(0)));
    MlsSettings settings;
    settings.derivative = derivative;
    MlsShapeFunctions<Dim> mls;
    NeighborTable t;
    for (auto _ : state) {
        s.search.build(s.x, t);
        mls.compute(s.kernel, s.x, s.volume, t, settings);
        benchmark::DoNotOptimize(mls.dN.data());
        benchmark::ClobberMemory();
    }
    if (mls.fallback_count != 0)
        state.SkipWithError("MLS fell back to order 0 on a regular lattice");
    set_counters(state, s.n, t);
}

template <int Dim>
void register_all(const std::vector<std::int64_t>& sizes,
                  const std::vector<std::int64_t>& threads) {
    const std::string d = std::to_string(Dim) + "d";
    // Grouped by size so that each scene is generated once.
    for (std::int64_t n : sizes) {
        auto args = [&](benchmark::internal::Benchmark* b) {
            for (std::int64_t th : threads)
                b->Args({n, th});
            b->ArgNames({"n", "threads"})->UseRealTime()->Unit(benchmark::kMillisecond);
        };
        args(benchmark::RegisterBenchmark(("build_" + d).c_str(), bm_build<Dim>));
        args(benchmark::RegisterBenchmark(("mls_full_" + d).c_str(), bm_mls<Dim>,
                                          MlsDerivative::Full));
        args(benchmark::RegisterBenchmark(("mls_diffuse_" + d).c_str(), bm_mls<Dim>,
                                          MlsDerivative::Diffuse));
        args(benchmark::RegisterBenchmark(("build_mls_full_" + d).c_str(), bm_build_mls<Dim>,
                                          MlsDerivative::Full));
    }
}

} // namespace

int main(int argc, char** argv) {
    register_all<2>({10000, 100000, 1000000}, {1, 2});
    register_all<3>({100000}, {1, 2});
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv))
        return 1;
    benchmark::AddCustomContext("scene", "jittered lattice (+-0.1 dx), Wendland C2, h = 1.3 dx "
                                         "(2D) / 1.2 dx (3D), sorted by cell, no skin");
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
