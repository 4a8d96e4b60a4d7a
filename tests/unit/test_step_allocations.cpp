// Once a run is going, a time step must not touch the heap: allocation inside the loop costs time
// at every step, serialises the threads on the allocator and fragments memory over a long run.
// This executable interposes malloc and friends (operator new ends in malloc) and counts the
// calls, from every thread, inside a window: a small dam break is stepped past its warm-up
// (first neighbour builds, first cell sort, first rejected-step copies), then N more steps are
// counted and must make no allocation. Set MLSPH_ALLOC_TRACE=1 to print a backtrace of each
// allocation inside the window (the way the offending lines were found).
//
// libgomp is the one exception, counted apart and not held against the solver: it keeps the
// team of a parallel region for reuse only when the team has more than one thread, so on one
// thread every `omp parallel` allocates (and frees) its team, about 20 times a step.
//
// Interposing malloc does not mix with the sanitizers' own allocator: under them the test skips.
#include "mlsph/kernels/wendland_c2.hpp"
#include "support/case_fixtures.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <dlfcn.h>
#include <execinfo.h>
#include <link.h>
#include <unistd.h>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define MLSPH_ALLOC_HOOK 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) ||                         \
    __has_feature(memory_sanitizer)
#define MLSPH_ALLOC_HOOK 0
#endif
#endif
#ifndef MLSPH_ALLOC_HOOK
#define MLSPH_ALLOC_HOOK 1
#endif

namespace {

std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0}, g_runtime_allocations{0};
bool g_trace = false;
thread_local bool t_in_hook = false;         // backtrace() may allocate: do not count or trace that
std::uintptr_t g_gomp_lo = 0, g_gomp_hi = 0; // libgomp's loaded segments

int find_gomp(dl_phdr_info* info, std::size_t, void*) {
    if (!info->dlpi_name || !std::strstr(info->dlpi_name, "libgomp"))
        return 0;
    for (int k = 0; k < info->dlpi_phnum; ++k) {
        const auto& ph = info->dlpi_phdr[k];
        if (ph.p_type != PT_LOAD)
            continue;
        const std::uintptr_t lo = info->dlpi_addr + ph.p_vaddr, hi = lo + ph.p_memsz;
        g_gomp_lo = g_gomp_lo == 0 ? lo : std::min(g_gomp_lo, lo);
        g_gomp_hi = std::max(g_gomp_hi, hi);
    }
    return 1;
}

__attribute__((noinline)) void note_allocation(const void* caller) {
    if (!g_counting.load(std::memory_order_relaxed) || t_in_hook)
        return;
    const auto c = reinterpret_cast<std::uintptr_t>(caller);
    if (c >= g_gomp_lo && c < g_gomp_hi) {
        g_runtime_allocations.fetch_add(1, std::memory_order_relaxed);
        return;
    }
    g_allocations.fetch_add(1, std::memory_order_relaxed);
    if (g_trace) {
        t_in_hook = true;
        void* frames[32];
        const int n = backtrace(frames, 32);
        static const char sep[] = "---- allocation inside the counted steps:\n";
        (void)!write(STDERR_FILENO, sep, sizeof sep - 1);
        backtrace_symbols_fd(frames, n, STDERR_FILENO);
        t_in_hook = false;
    }
}

} // namespace

#if MLSPH_ALLOC_HOOK
// glibc's own entry points: the definitions below interpose the public names for the whole
// process and forward here.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);

void* malloc(std::size_t size) {
    note_allocation(__builtin_return_address(0));
    return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
    note_allocation(__builtin_return_address(0));
    return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
    note_allocation(__builtin_return_address(0));
    return __libc_realloc(p, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
    note_allocation(__builtin_return_address(0));
    return __libc_memalign(alignment, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
    note_allocation(__builtin_return_address(0));
    return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
    note_allocation(__builtin_return_address(0));
    void* p = __libc_memalign(alignment, size);
    if (!p)
        return ENOMEM;
    *out = p;
    return 0;
}
}
#endif

using namespace mlsph;

namespace {

using Sim2 = Simulation<2, WendlandC2<2>>;

// The benchmark dam break (bench/cases/dambreak_a1.toml) at a/dx = 16: small enough for a unit
// test, with walls, free surface, splash and every neighbour-search path of the real run.
const test::BoxCase dambreak{.name = "dambreak_alloc",
                             .spacing = 0.0625,
                             .density = 1000.0,
                             .sound_speed = 62.6,
                             .region = {{0.0, 0.0}, {1.0, 2.0}},
                             .tank = test::Box2{{0.0, 0.0}, {4.0, 3.0}}};
const std::string dambreak_case = dambreak.toml();

// Sorting by cell every 2 builds instead of 50 puts several sorts into a window of a few hundred
// steps (a sort permutes every particle array, the likeliest place to allocate).
constexpr int reorder_interval = 2;

struct Counted {
    long allocations = 0, runtime_allocations = 0;
    std::int64_t builds = 0, sorts = 0, steps = 0;
};

// Cell sorts done so far: maybe_reorder sorts at the start-of-step rebuilds 0, k, 2k, ... of
// the interval k, and counts those rebuilds in SolverState::rebuilds_since_sort.
std::int64_t sorts_done(const Sim2& sim) {
    SolverState<2> s;
    sim.save_state(s);
    return (s.rebuilds_since_sort + reorder_interval - 1) / reorder_interval;
}

// Steps `warmup` steps, then counts the allocations of the next `counted` (with the runner's
// per-step work when `as_runner`: keeping the last good state and the wall distance).
Counted count_step_allocations(const CaseSpec& spec, int warmup, int counted, bool as_runner) {
    SolverSettings settings = solver_settings(spec);
    settings.reorder_interval = reorder_interval;
    Sim2 sim(build_scene<2>(spec), fluid_materials(spec), settings);
    SolverState<2> last_good;
    auto one_step = [&] {
        if (as_runner)
            sim.save_state(last_good);
        sim.step();
        if (as_runner)
            (void)sim.min_wall_distance();
    };
    for (int k = 0; k < warmup; ++k)
        one_step();
    const std::int64_t builds0 = sim.neighbour_builds(), sorts0 = sorts_done(sim);
    g_trace = std::getenv("MLSPH_ALLOC_TRACE") != nullptr;
    if (g_trace) { // load what backtrace() loads lazily before the window opens
        void* f[2];
        backtrace(f, 2);
    }
    if (g_gomp_hi == 0)
        dl_iterate_phdr(find_gomp, nullptr);
    g_allocations = 0;
    g_runtime_allocations = 0;
    g_counting = true;
    for (int k = 0; k < counted; ++k)
        one_step();
    g_counting = false;
    Counted c;
    c.allocations = g_allocations.load();
    c.runtime_allocations = g_runtime_allocations.load();
    c.builds = sim.neighbour_builds() - builds0;
    c.sorts = sorts_done(sim) - sorts0;
    c.steps = counted;
    return c;
}

class StepAllocations : public ::testing::TestWithParam<int> {
protected:
    void SetUp() override {
        if (!MLSPH_ALLOC_HOOK)
            GTEST_SKIP() << "allocation counting is off under the sanitizers";
        omp_set_num_threads(GetParam());
    }
    void TearDown() override { omp_set_num_threads(omp_get_num_procs()); }
};

} // namespace

// The hook must see what the solver's containers do, or a zero below would prove nothing.
TEST(StepAllocationsHook, CountsVectorGrowthOnEveryThread) {
    if (!MLSPH_ALLOC_HOOK)
        GTEST_SKIP() << "allocation counting is off under the sanitizers";
    omp_set_num_threads(2);
    int threads = 0;
    g_allocations = 0;
    g_counting = true;
#pragma omp parallel reduction(+ : threads)
    {
        std::vector<double> v(1000, 1.0);
        v.resize(5000); // a second allocation: growth past the capacity
        threads += v.back() > 0.0 ? 1 : 0;
    }
    g_counting = false;
    omp_set_num_threads(omp_get_num_procs());
    EXPECT_GE(g_allocations.load(), 2L * threads);
}

TEST_P(StepAllocations, NoneInsideTheTimeStepLoop) {
    const CaseSpec spec = parse_case(dambreak_case, "dambreak_alloc.toml");
    // The counted steps must include a neighbour rebuild of every kind: plain rebuilds and cell
    // sorts.
    const Counted c = count_step_allocations(spec, 200, 300, false);
    std::printf("[ allocations ] %d threads: %ld allocations (and %ld by libgomp) in %lld steps "
                "with %lld neighbour builds and %lld cell sorts\n",
                GetParam(), c.allocations, c.runtime_allocations, static_cast<long long>(c.steps),
                static_cast<long long>(c.builds), static_cast<long long>(c.sorts));
    ASSERT_GE(c.sorts, 1) << "the counted steps must include a cell sort";
    EXPECT_EQ(c.allocations, 0);
}

TEST_P(StepAllocations, NoneInTheRunnersPerStepWork) {
    const CaseSpec spec = parse_case(dambreak_case, "dambreak_alloc.toml");
    const Counted c = count_step_allocations(spec, 60, 60, true);
    std::printf("[ allocations ] %d threads, with the runner's last-good state: %ld allocations "
                "(and %ld by libgomp) in %lld steps\n",
                GetParam(), c.allocations, c.runtime_allocations, static_cast<long long>(c.steps));
    EXPECT_EQ(c.allocations, 0);
}

// The step-level corrections too: particle shifting and the number-density re-initialisation
// (every 3 steps), in a closed box of sloshing water (no free surface, as the re-initialisation
// needs).
TEST_P(StepAllocations, NoneWithShiftingAndTheDensityReinitialisation) {
    const test::BoxCase box{.name = "closed",
                            .spacing = 0.05,
                            .density = 1000.0,
                            .sound_speed = 20.0,
                            .region = {{0.0, 0.0}, {1.0, 1.0}},
                            .region_keys = "  velocity = [1.0, 0.0]\n",
                            .tank = test::Box2{{0.0, 0.0}, {1.0, 1.0}},
                            .walls_keys = "sides = [\"left\", \"right\", \"bottom\", \"top\"]\n"};
    const CaseSpec spec = parse_case(
        box.toml() + "[stabilisation]\nshifting = 1.0\ndensity_reinit_interval = 3\n", "closed.toml");
    ASSERT_EQ(solver_settings(spec).density_reinit_interval, 3);
    const Counted c = count_step_allocations(spec, 60, 120, false);
    std::printf("[ allocations ] %d threads, shifting and re-initialisation: %ld allocations (and "
                "%ld by libgomp) in %lld steps with %lld neighbour builds\n",
                GetParam(), c.allocations, c.runtime_allocations, static_cast<long long>(c.steps),
                static_cast<long long>(c.builds));
    EXPECT_EQ(c.allocations, 0);
}

// The one-evaluation integrator carries its rates through the cell sort and into the runner's
// saved state every step: neither may allocate.
TEST_P(StepAllocations, NoneWithThePecIntegrator) {
    CaseSpec spec = parse_case(dambreak_case, "dambreak_alloc.toml");
    spec.time.integrator = TimeIntegrator::Pec;
    ASSERT_EQ(solver_settings(spec).integrator, TimeIntegrator::Pec);
    const Counted c = count_step_allocations(spec, 200, 300, false);
    ASSERT_GE(c.sorts, 1) << "the counted steps must include a cell sort";
    EXPECT_EQ(c.allocations, 0);
    const Counted r = count_step_allocations(spec, 60, 60, true);
    std::printf("[ allocations ] %d threads, PEC: %ld allocations in %lld steps with %lld cell "
                "sorts, %ld with the runner's last-good state\n",
                GetParam(), c.allocations, static_cast<long long>(c.steps),
                static_cast<long long>(c.sorts), r.allocations);
    EXPECT_EQ(r.allocations, 0);
}

INSTANTIATE_TEST_SUITE_P(Threads, StepAllocations, ::testing::Values(1, 2),
                         [](const auto& info) { return std::to_string(info.param) + "threads"; });

namespace {

struct Account {
    double pair_arrays = 0.0, pair_limit = 0.0, pair_floor = 0.0;
    double fixed = 0.0; ///< bytes a particle outside the pair arrays, last-good copy included
};

// The account after 20 steps of the dam break, against a layout of per_pair bytes a pair.
Account account_after_steps(const CaseSpec& spec, const SolverSettings& settings,
                            std::size_t per_pair) {
    Sim2 sim(build_scene<2>(spec), fluid_materials(spec), settings);
    for (int k = 0; k < 20; ++k)
        sim.step();
    const double n = sim.particles().size();
    const double pairs = static_cast<double>(sim.table().num_pairs());
    double total = 0.0;
    Account a;
    for (const auto& m : sim.memory_account()) {
        total += static_cast<double>(m.bytes);
        if (std::string(m.name) == "neighbour table" || std::string(m.name) == "shape functions")
            a.pair_arrays += static_cast<double>(m.bytes);
        std::printf("[ memory ] %-20s %7.1f bytes a particle\n", m.name,
                    static_cast<double>(m.bytes) / n);
    }
    SolverState<2> last_good;
    sim.save_state(last_good);
    const double last_good_bytes =
        static_cast<double>(last_good.particles.memory_bytes() +
                            last_good.rebuild_reference.capacity() * sizeof(Vec2d));
    const int threads = omp_get_max_threads();
    // offsets (8 a particle), fallback flags (1), the room of every pair array (4 % and 256
    // pairs, NeighborTable's pair_room) and of the in-place build (256 pairs a thread)
    a.pair_limit = pairs * per_pair * 1.05 + n * 9.0 + 256.0 * (per_pair + 4.0 * threads) + 64.0;
    a.pair_floor = pairs * per_pair;
    a.fixed = (total - a.pair_arrays + last_good_bytes) / n;
    std::printf("[ memory ] %.1f pairs a particle, %zu bytes a pair; %.1f bytes a particle here, "
                "%.1f outside the pair arrays (last-good copy included): %.0f at 25 pairs a "
                "particle\n",
                pairs / n, per_pair, (total + last_good_bytes) / n, a.fixed,
                a.fixed + 25.0 * per_pair + 9.0);
    return a;
}

// Neighbour index, transposed slot, grad N and (dW/dr)/r (16-bit fixed point); N is not kept by
// the solver (the motion of (10) is summed in the MLS pass).
constexpr std::size_t per_pair = sizeof(Index) + sizeof(NeighborTable::Slot) +
                                 2 * sizeof(ShapeReal) + sizeof(KernelGradientStore);
static_assert(per_pair == (sizeof(ShapeReal) == 4 ? 16 : 24) + (sizeof(KernelGradientStore) - 2));

} // namespace

// The memory a run holds, from its data layout (docs/performance.md, "Memory"): the per-pair
// arrays cost sizeof-many bytes a pair (neighbour index, transposed slot, grad N, (dW/dr)/r) and
// Simulation::memory_account() holds no more than that plus their room (4 % + 256); the
// per-particle arrays are counted once (no second copy of the particles: the cell sort permutes
// in place). Budget at 25 pairs a particle (2D, h = 1.3 dx, skin 0.1 of the support: the
// 1e6-particle dam break has 24.8): at most 1 KiB a particle (issue 5's target), the runner's
// last-good copy of the state included. The budget is that of the default scheme, particle
// shifting included: its grad C is 16 bytes a particle, and it keeps nothing a pair (the kernel
// value is evaluated in the pass that reads it).
TEST(MemoryAccount, BytesPerParticleAndPairFromTheLayout) {
    const CaseSpec spec = parse_case(dambreak_case, "dambreak_alloc.toml");
    ASSERT_EQ(solver_settings(spec).shifting, 1.0);
    const Account a = account_after_steps(spec, solver_settings(spec), per_pair);
    EXPECT_LE(a.pair_arrays, a.pair_limit);
    EXPECT_GE(a.pair_arrays, a.pair_floor);
    EXPECT_LE(a.fixed, 392.0 + 16.0); // 378 + 16 at 1e6 particles; a small scene has more slack
    EXPECT_LE(a.fixed + 25.0 * per_pair + 9.0, 1024.0);
}

// Without shifting the scene holds no grad C either.
TEST(MemoryAccount, NoShiftingHoldsNoShiftingGradient) {
    const CaseSpec spec = parse_case(dambreak_case, "dambreak_alloc.toml");
    SolverSettings settings = solver_settings(spec);
    settings.shifting = 0.0;
    const Account a = account_after_steps(spec, settings, per_pair);
    EXPECT_LE(a.pair_arrays, a.pair_limit);
    EXPECT_GE(a.pair_arrays, a.pair_floor);
    EXPECT_LE(a.fixed, 392.0);
}
