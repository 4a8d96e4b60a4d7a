// The energy budget (docs/formulation.md, "Energy budget"): kinetic + potential + internal
// energy change = the sum of the work of the non-conservative terms + the residual, and the
// residual is the measured time-integration error of the midpoint rule up to round-off. The
// bookkeeping tests drop no entry: leaving any one term out of EnergyBudget::total_work() (or
// not tallying it) moves the residual away from the time-integration error by that term's
// work, which in these runs is far above the round-off tolerance (the smallest non-zero entry
// checked, the shift's or the push-out's, is above 1e-6 of the energy scale).
#include "mlsph/kernels/wendland_c2.hpp"
#include "support/case_fixtures.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>

using namespace mlsph;

namespace {

using Sim2 = Simulation<2, WendlandC2<2>>;

// The potential energy above the lowest fluid particle: the scale of the closure (as the
// runner's energy_scale).
Real energy_scale(const Sim2& sim) {
    const auto& ps = sim.particles();
    Real low = std::numeric_limits<Real>::infinity();
    for (Index i = 0; i < ps.size(); ++i)
        if (ps.kind[i] == ParticleKind::Fluid)
            low = std::min(low, ps.position[i][1]);
    Real e = 0.0;
    for (Index i = 0; i < ps.size(); ++i)
        if (ps.kind[i] == ParticleKind::Fluid)
            e += ps.mass[i] * 9.81 * (ps.position[i][1] - low);
    return e;
}

struct Closure {
    Real scale = 0.0, residual = 0.0, integration = 0.0;
    EnergyBudget budget;
};

Closure run(const CaseSpec& spec, const SolverSettings& settings, Real end, int max_steps = -1) {
    Sim2 sim = test::make_simulation<Sim2>(spec, settings);
    Closure c;
    c.scale = energy_scale(sim);
    const Real e0 = sim.globals().total_energy();
    for (int n = 0; sim.time() < end * (1.0 - 1e-12) && (max_steps < 0 || n < max_steps); ++n)
        sim.step(end - sim.time());
    c.budget = sim.energy_budget();
    c.integration = c.budget.time_integration;
    c.residual = c.budget.residual(sim.globals().total_energy(), e0);
    return c;
}

void print(const char* what, const Closure& c) {
    std::printf("[ budget ] %s: residual %+.3e, time integration %+.3e of the scale %.4g J;", what,
                c.residual / c.scale, c.integration / c.scale, c.scale);
    for (int k = 0; k < EnergyBudget::terms; ++k)
        if (c.budget.work[k] != 0.0)
            std::printf(" %s %+.3e", EnergyBudget::names[k], c.budget.work[k] / c.scale);
    std::printf("\n");
}

// A water column H = 1 m, 1 m wide, released in a 3 m tank, dx = H / 20 (c0 = 10 sqrt(g H)).
test::BoxCase dam_break() {
    return {.name = "dambreak_budget",
            .spacing = 0.05,
            .density = 1000.0,
            .sound_speed = 31.3,
            .region = {{0.0, 0.0}, {1.0, 1.0}},
            .tank = test::Box2{{0.0, 0.0}, {3.0, 2.0}}};
}

// Water 0.5 m deep at rest in a 1 m wide tank, dx = 0.05 m.
test::BoxCase tank() {
    return {.name = "tank_budget",
            .spacing = 0.05,
            .density = 1000.0,
            .sound_speed = 22.1,
            .region = {{0.0, 0.0}, {1.0, 0.5}},
            .tank = test::Box2{{0.0, 0.0}, {1.0, 1.0}}};
}

} // namespace

// The hydrostatic tank closes, and its residual is the midpoint rule's error. Measured to
// t = 1 s: residual 7.6e-8 of the energy scale at cfl 0.25, 3.0e-9 at cfl 0.125 (a factor 25
// for half the step), both equal to the measured time-integration error to 1e-12 of the scale;
// the largest entries are the density diffusion (-1.3e-4) and the pairwise viscosity
// (-7.6e-5). To t = 0.3 s here (test time); the bound 1e-5 is a hundred times the cfl-0.25
// measurement and the ratio bound 4 that of a second-order error.
TEST(EnergyBudget, HydrostaticTankClosesToTheTimeIntegrationError) {
    const CaseSpec spec = tank().spec();
    SolverSettings s = solver_settings(spec);
    const Closure a = run(spec, s, 0.3);
    s.cfl *= 0.5;
    const Closure b = run(spec, s, 0.3);
    print("tank, cfl 0.25", a);
    print("tank, cfl 0.125", b);
    for (const Closure* c : {&a, &b})
        EXPECT_NEAR(c->residual, c->integration, 1e-9 * c->scale);
    EXPECT_LT(std::abs(a.residual), 1e-5 * a.scale);
    EXPECT_LT(std::abs(b.residual), std::abs(a.residual) / 4.0);
}

// A violent dam break at dx = H / 20 to t = 1 s (the front has hit the far wall): the residual
// is below 1 % of the energy scale (measured: 1.2e-3), the time-integration error up to
// round-off, and each entry has its sign: the viscosities dissipate. (The push-out has none:
// it removes the kinetic energy of the velocity into a wall, but lifting a particle off the
// floor adds potential energy; measured +2.1e-4 of the scale here.)
TEST(EnergyBudget, DamBreakClosesAndTheViscositiesDissipate) {
    const CaseSpec spec = dam_break().spec();
    SolverSettings s = solver_settings(spec);
    s.shifting = 1.0;
    const Closure c = run(spec, s, 1.0);
    print("dam break", c);
    EXPECT_NEAR(c.residual, c.integration, 1e-8 * c.scale);
    EXPECT_LT(std::abs(c.residual), 0.01 * c.scale);
    EXPECT_LT(c.budget.work[EnergyBudget::BulkViscosity], 0.0);
    EXPECT_LT(c.budget.work[EnergyBudget::ArtificialViscosity], 0.0);
    EXPECT_NE(c.budget.work[EnergyBudget::PushOut], 0.0);
    EXPECT_NE(c.budget.work[EnergyBudget::Shifting], 0.0);
    EXPECT_NE(c.budget.work[EnergyBudget::Motion], 0.0);
    EXPECT_NE(c.budget.work[EnergyBudget::DensityDiffusion], 0.0);
}

// Every variant of the scheme is accounted for: 60 steps of the dam break with the MLS and the
// two Morris viscous operators (mu = 1 Pa s), the reconstructed viscosity, the plain-kernel and
// the diffuse derivative: the residual is the time-integration error up to round-off, and the
// physical viscosity dissipates.
TEST(EnergyBudget, EveryVariantIsAccountedFor) {
    test::BoxCase bc = dam_break();
    bc.viscosity = 1.0;
    const CaseSpec spec = bc.spec();
    struct Variant {
        const char* name;
        ViscousOperator op;
        MlsDerivative derivative;
        Real reconstructed;
    };
    for (const Variant v :
         {Variant{"mls viscous", ViscousOperator::Mls, MlsDerivative::Full, 0.0},
          Variant{"morris", ViscousOperator::Morris, MlsDerivative::Full, 0.0},
          Variant{"morris normalised", ViscousOperator::MorrisNormalised, MlsDerivative::Full, 1.0},
          Variant{"plain kernel", ViscousOperator::Mls, MlsDerivative::Kernel, 0.0},
          Variant{"diffuse", ViscousOperator::Mls, MlsDerivative::Diffuse, 0.0}}) {
        SolverSettings s = solver_settings(spec);
        s.viscous_operator = v.op;
        s.mls.derivative = v.derivative;
        s.reconstructed_viscosity = v.reconstructed;
        s.shifting = 1.0;
        const Closure c = run(spec, s, 1.0, 60);
        print(v.name, c);
        EXPECT_NEAR(c.residual, c.integration, 1e-9 * c.scale) << v.name;
        EXPECT_LT(c.budget.work[EnergyBudget::PhysicalViscosity], 0.0) << v.name;
        EXPECT_LT(c.budget.work[EnergyBudget::ArtificialViscosity], 0.0) << v.name;
    }
}

// The budget is summed in a fixed order: the same bits on one and two threads.
TEST(EnergyBudget, SameBitsOnOneAndTwoThreads) {
    const CaseSpec spec = dam_break().spec();
    SolverSettings s = solver_settings(spec);
    s.shifting = 1.0;
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
    const Closure one = run(spec, s, 1.0, 40);
    omp_set_num_threads(2);
    const Closure two = run(spec, s, 1.0, 40);
    omp_set_num_threads(threads);
    for (int k = 0; k < EnergyBudget::terms; ++k)
        EXPECT_EQ(one.budget.work[k], two.budget.work[k]) << EnergyBudget::names[k];
    EXPECT_EQ(one.integration, two.integration);
}
