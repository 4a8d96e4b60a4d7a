// Micro-benchmarks of the solver's phases on a dam-break scene (bench/cases/dambreak_a1.toml:
// column a x 2a, a = 1 m, in a 4a x 3a tank with three wall layers), at a/dx = 64 (about 1e4
// particles) and a/dx = 215 (about 1e5), with exactly mlsph-run's settings (skin 0.1 of the
// support, cell sort every 50 builds):
//   build             NeighborSearch::build of the solver's table (search radius support + skin)
//   rebuild_check     NeighborSearch::needs_rebuild (done twice a step, plus once to sort)
//   mls_full/diffuse  MlsShapeFunctions::compute on the active rows (moments, inverse, N, grad N)
//   eos               pressure and volume of every fluid particle (Tait EOS)
//   walls             wall pressure and mirrored velocity extrapolated from the fluid
//   rates_inviscid    the rate passes: divergence and stress, then momentum, mass, motion
//   rates_viscous     the same with the velocity gradient and the deviatoric stress
//   rates_viscous_morris[_normalised]  the viscous passes with the pairwise Morris operator
//                     instead (physics.viscous_operator), plain or normalised
//   evaluate          Simulation::evaluate_rates without a rebuild: eos + MLS + walls + rates
//   step / step_noskin  one Simulation::step (two evaluations, predictor, corrector, walls,
//                     rebuilds as the run needs them), with the solver's skin and with none
//                     (every evaluation rebuilds): what the reuse of the table saves
//   frame_vtk/hdf5    make_frame and one VtkSeriesWriter / Hdf5SeriesWriter frame (default
//                     fields, walls included) into a scratch directory under /tmp
// The scene is the case's initial state stepped 20 times (hydrostatic start, lattice order, the
// front just released): the row lengths are those of the run, the disorder of a later splash is
// not. Counters: ns_per_particle (wall time per call / all particles), ns_per_pair (per pair of
// the table, skin pairs included) where the phase loops over pairs, builds_per_step for step.
//
// Usage: mlsph-bench-solver [Google Benchmark flags]; scripts/bench-solver runs it.
#include "mlsph/case/case_reader.hpp"
#include "mlsph/geometry/scene.hpp"
#include "mlsph/io/hdf5_writer.hpp"
#include "mlsph/io/output_frame.hpp"
#include "mlsph/io/vtk_writer.hpp"
#include "mlsph/kernels/wendland_c2.hpp"
#include "mlsph/solver/case_settings.hpp"
#include "mlsph/solver/simulation.hpp"

#include <benchmark/benchmark.h>
#include <omp.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#ifndef MLSPH_SOURCE_DIR
#error "MLSPH_SOURCE_DIR must name the source tree (for bench/cases)"
#endif

namespace {

using namespace mlsph;
using Sim = Simulation<2, WendlandC2<2>>;

CaseSpec bench_case(int a_over_dx) {
    return read_case_file(std::filesystem::path(MLSPH_SOURCE_DIR) / "bench/cases/dambreak_a1.toml",
                          {"particles.spacing=" + std::to_string(1.0 / a_over_dx)});
}

std::unique_ptr<Sim> make_sim(int a_over_dx, Real skin_factor) {
    const CaseSpec spec = bench_case(a_over_dx);
    SolverSettings s = solver_settings(spec);
    s.skin_factor = skin_factor;
    auto sim = std::make_unique<Sim>(build_scene<2>(spec), fluid_materials(spec), s);
    for (int k = 0; k < 20; ++k)
        sim->step();
    sim->evaluate_rates();
    return sim;
}

// One evaluated simulation per resolution, shared by the benchmarks that do not move it.
Sim& scene(int a_over_dx) {
    static std::unique_ptr<Sim> cached;
    static int cached_res = -1;
    if (!cached || cached_res != a_over_dx) {
        cached.reset();
        cached = make_sim(a_over_dx, SolverSettings{}.skin_factor);
        cached_res = a_over_dx;
    }
    return *cached;
}

void set_counters(benchmark::State& state, const Sim& sim, bool per_pair) {
    const double n = static_cast<double>(sim.particles().size());
    const double pairs = static_cast<double>(sim.table().num_pairs());
    state.counters["ns_per_particle"] = benchmark::Counter(
        n * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
    if (per_pair)
        state.counters["ns_per_pair"] =
            benchmark::Counter(pairs * 1e-9, benchmark::Counter::kIsIterationInvariantRate |
                                                 benchmark::Counter::kInvert);
    state.counters["particles"] = n;
    state.counters["fluid"] = static_cast<double>(sim.particles().count(ParticleKind::Fluid));
    state.counters["pairs_per_particle"] = pairs / n;
    state.counters["threads"] = omp_get_max_threads();
}

// Args of every benchmark: {a/dx, threads}.
void setup_threads(benchmark::State& state) {
    omp_set_num_threads(static_cast<int>(state.range(1)));
}

void bm_build(benchmark::State& state) {
    setup_threads(state);
    Sim& sim = scene(static_cast<int>(state.range(0)));
    const Real support = sim.kernel().support_radius();
    NeighborSearch<2> search(support, Domain<2>{}, sim.settings().skin_factor * support);
    NeighborTable t;
    for (auto _ : state) {
        search.build(sim.particles().position, t);
        benchmark::DoNotOptimize(t.neighbors.data());
        benchmark::ClobberMemory();
    }
    set_counters(state, sim, true);
}

void bm_rebuild_check(benchmark::State& state) {
    setup_threads(state);
    Sim& sim = scene(static_cast<int>(state.range(0)));
    const Real support = sim.kernel().support_radius();
    NeighborSearch<2> search(support, Domain<2>{}, sim.settings().skin_factor * support);
    NeighborTable t;
    search.build(sim.particles().position, t);
    for (auto _ : state)
        benchmark::DoNotOptimize(search.needs_rebuild(sim.particles().position));
    set_counters(state, sim, false);
}

void bm_mls(benchmark::State& state, MlsDerivative derivative) {
    setup_threads(state);
    Sim& sim = scene(static_cast<int>(state.range(0)));
    MlsSettings ms = sim.settings().mls;
    ms.derivative = derivative;
    MlsShapeFunctions<2> mls;
    for (auto _ : state) {
        mls.compute(sim.kernel(), sim.particles().position, sim.particles().volume, sim.table(), ms,
                    Domain<2>{}, &sim.active_rows());
        benchmark::DoNotOptimize(mls.dN.data());
        benchmark::ClobberMemory();
    }
    set_counters(state, sim, true);
}

void bm_eos(benchmark::State& state) {
    setup_threads(state);
    Sim& sim = scene(static_cast<int>(state.range(0)));
    for (auto _ : state) {
        sim.evaluate_eos();
        benchmark::ClobberMemory();
    }
    set_counters(state, sim, false);
}

void bm_walls(benchmark::State& state) {
    setup_threads(state);
    Sim& sim = scene(static_cast<int>(state.range(0)));
    for (auto _ : state) {
        sim.evaluate_wall_extrapolation();
        benchmark::ClobberMemory();
    }
    set_counters(state, sim, false);
}

template <bool Viscous>
void bm_rates(benchmark::State& state) {
    setup_threads(state);
    Sim& sim = scene(static_cast<int>(state.range(0)));
    for (auto _ : state) {
        sim.template evaluate_pair_rates<Viscous>();
        benchmark::DoNotOptimize(sim.acceleration().data());
        benchmark::ClobberMemory();
    }
    set_counters(state, sim, true);
}

void bm_rates_operator(benchmark::State& state, ViscousOperator op) {
    setup_threads(state);
    Sim& sim = scene(static_cast<int>(state.range(0)));
    sim.set_viscous_operator(op);
    for (auto _ : state) {
        sim.evaluate_pair_rates<true>();
        benchmark::DoNotOptimize(sim.acceleration().data());
        benchmark::ClobberMemory();
    }
    sim.set_viscous_operator(ViscousOperator::Mls); // the shared scene's own setting
    set_counters(state, sim, true);
}

void bm_evaluate(benchmark::State& state) {
    setup_threads(state);
    Sim& sim = scene(static_cast<int>(state.range(0)));
    for (auto _ : state) {
        sim.evaluate_rates(); // the state does not move: the table stays valid, no rebuild
        benchmark::ClobberMemory();
    }
    set_counters(state, sim, true);
}

// A simulation of its own (it moves): the steps go on from the shared scene's state.
void bm_step(benchmark::State& state, bool skin) {
    setup_threads(state);
    const int res = static_cast<int>(state.range(0));
    auto sim = make_sim(res, skin ? SolverSettings{}.skin_factor : 0.0);
    const std::int64_t builds0 = sim->neighbour_builds(), steps0 = sim->steps();
    for (auto _ : state) {
        sim->step();
        benchmark::ClobberMemory();
    }
    set_counters(state, *sim, false);
    state.counters["builds_per_step"] = static_cast<double>(sim->neighbour_builds() - builds0) /
                                        static_cast<double>(sim->steps() - steps0);
}

template <class Writer>
void bm_frame(benchmark::State& state) {
    setup_threads(state);
    Sim& sim = scene(static_cast<int>(state.range(0)));
    const std::vector<std::string> fields = bench_case(64).output.fields;
    const auto dir = std::filesystem::temp_directory_path() /
                     ("mlsph-bench-frame-" + std::to_string(::getpid()));
    for (auto _ : state) {
        state.PauseTiming(); // a fresh series each time: frame 0 and a one-entry collection
        std::filesystem::remove_all(dir);
        Writer w(dir, "bench");
        state.ResumeTiming();
        const OutputFrame fr = make_frame(sim.particles(), sim.time(), sim.steps(), fields, true);
        benchmark::DoNotOptimize(w.write(fr));
    }
    std::filesystem::remove_all(dir);
    set_counters(state, sim, false);
}

} // namespace

int main(int argc, char** argv) {
    const std::vector<std::int64_t> resolutions{64, 215};
    const std::vector<std::int64_t> threads{1, 2};
    for (std::int64_t r : resolutions) {
        auto args = [&](benchmark::internal::Benchmark* b) {
            for (std::int64_t th : threads)
                b->Args({r, th});
            b->ArgNames({"a_dx", "threads"})->UseRealTime()->Unit(benchmark::kMillisecond);
        };
        args(benchmark::RegisterBenchmark("build", bm_build));
        args(benchmark::RegisterBenchmark("rebuild_check", bm_rebuild_check));
        args(benchmark::RegisterBenchmark("mls_full", bm_mls, MlsDerivative::Full));
        args(benchmark::RegisterBenchmark("mls_diffuse", bm_mls, MlsDerivative::Diffuse));
        // the plain-kernel baseline: no fit, the kernel and its gradient only
        args(benchmark::RegisterBenchmark("mls_kernel", bm_mls, MlsDerivative::Kernel));
        args(benchmark::RegisterBenchmark("eos", bm_eos));
        args(benchmark::RegisterBenchmark("walls", bm_walls));
        args(benchmark::RegisterBenchmark("rates_inviscid", bm_rates<false>));
        args(benchmark::RegisterBenchmark("rates_viscous", bm_rates<true>));
        args(benchmark::RegisterBenchmark("rates_viscous_morris", bm_rates_operator,
                                          ViscousOperator::Morris));
        args(benchmark::RegisterBenchmark("rates_viscous_morris_normalised", bm_rates_operator,
                                          ViscousOperator::MorrisNormalised));
        args(benchmark::RegisterBenchmark("evaluate", bm_evaluate));
        args(benchmark::RegisterBenchmark("step", bm_step, true));
        args(benchmark::RegisterBenchmark("step_noskin", bm_step, false));
        args(benchmark::RegisterBenchmark("frame_vtk", bm_frame<VtkSeriesWriter>));
        args(benchmark::RegisterBenchmark("frame_hdf5", bm_frame<Hdf5SeriesWriter>));
    }
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv))
        return 1;
    benchmark::AddCustomContext("scene", "dam break a x 2a in a 4a x 3a tank (bench/cases/"
                                         "dambreak_a1.toml) after 20 steps, mlsph-run settings");
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
