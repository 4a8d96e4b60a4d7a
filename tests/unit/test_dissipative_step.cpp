// The step limit of the dissipative terms (docs/formulation.md, Sec. 7; docs/robustness.md,
// "The viscous rows"): on a lattice stretched the way a slumping viscous column stretches it
// (columns of the initial lattice drawn apart, the particles of a column closed up), the nested
// MLS terms (the bulk viscosity q and the viscous stress 2 mu D') and the pairwise Morris term
// have eigenvalues far beyond the continuum estimate mu / (rho h^2). The step stable_dt() takes
// must keep every eigenvalue lambda of the linearised momentum equation inside the midpoint
// rule's stability interval, |lambda| dt <= 2, and the per-particle bound dissipation_rate()
// must bound |lambda|. The continuum limits alone (acoustic and viscous) do not: the test also
// asserts that, so that the configuration stays one that shows the failure.
#include "mlsph/kernels/wendland_c2.hpp"
#include "mlsph/solver/simulation.hpp"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <random>
#include <vector>

using namespace mlsph;

namespace {

using Sim2 = Simulation<2, WendlandC2<2>>;

// Columns `gap` dx apart, their particles `pitch` dx apart and each off its column by up to
// `wave` dx: the initial lattice lines of the mu1000 stress rows at t = 0.9 s are about 2-3 dx
// apart, with 0.3-0.5 dx within a line, and wavy. Measured (this test's output): max |lambda|
// 170 mu / (rho h^2) for the MLS operator (|lambda| dt 21.2 at the continuum step, 1.15 at
// stable_dt()), 20.2 mu / (rho h^2) for the normalised Morris operator (2.53 and 1.19), and
// |lambda| dt 1.11 at the acoustic step for the bulk viscosity alone (capped; 1.56 without the
// cap, which needed the step at 0.75 of the acoustic one).
Scene<2> stretched_lattice(Real dx, Real gap, Real pitch, int columns, int rows, Real wave) {
    Scene<2> sc;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<Real> u(-1.0, 1.0);
    const Real rho0 = 1000.0, V = gap * pitch * dx * dx;
    for (int a = 0; a < columns; ++a)
        for (int b = 0; b < rows; ++b) {
            // a small offset per column, so that no two columns are exactly alike
            const Vec2d x((a * gap + wave * u(rng)) * dx, (b + 0.1 * a) * pitch * dx);
            sc.particles.add(x, Vec2d::Zero(), rho0 * V, V, 0, ParticleKind::Fluid);
        }
    sc.fluid_counts = {sc.particles.size()};
    return sc;
}

struct Spectrum {
    Real lambda_max = 0.0; // largest |lambda| of the linearised acceleration
    Real rate_max = 0.0;   // largest dissipation_rate()
    Real dt = 0.0;         // stable_dt()
    Real dt_continuum = 0.0;
};

constexpr Real lattice_dx = 0.05, c0 = 20.0, rho0 = 1000.0;

// The settings of the stretched-lattice tests: no gravity, no hydrostatic start, no pairwise
// artificial viscosity (an acoustic-scale term, not in the bound).
SolverSettings stretched_settings() {
    SolverSettings s;
    s.dx = lattice_dx;
    s.h = 1.3 * lattice_dx;
    s.gravity = Vec<3>::Zero();
    s.hydrostatic_init = false;
    s.artificial_viscosity = 0.0;
    // The fits of this lattice are nearly degenerate; with the case default fallback threshold
    // (1e2) most of them fall back to order 0. The bound must hold for any fit a threshold lets
    // through, so the test takes the threshold of 57d91db, where the stress rows failed.
    s.mls.max_condition = 1e6;
    return s;
}

Sim2 stretched_simulation(const SolverSettings& s, Real mu, Real gap = 2.5, Real pitch = 0.3,
                          Real wave = 0.2) {
    return Sim2(stretched_lattice(lattice_dx, gap, pitch, 6, 12, wave),
                {FluidMaterial{"f", TaitEos(rho0, rho0 * c0 * c0 / 7.0, 7.0), mu}}, s);
}

Spectrum linearised_spectrum(ViscousOperator op, Real mu,
                             TimeIntegrator scheme = TimeIntegrator::Midpoint) {
    SolverSettings s = stretched_settings();
    s.viscous_operator = op;
    s.integrator = scheme;
    Sim2 sim = stretched_simulation(s, mu);
    auto& ps = sim.particles();
    const Index n = ps.size();
    // a = A v + a0 (positions and densities fixed): A column by column.
    sim.evaluate_rates();
    const std::vector<Vec2d> a0 = sim.acceleration();
    Eigen::MatrixXd A(2 * n, 2 * n);
    for (Index k = 0; k < n; ++k)
        for (int c = 0; c < 2; ++c) {
            ps.velocity[k][c] = 1.0;
            sim.evaluate_rates();
            for (Index l = 0; l < n; ++l)
                for (int d = 0; d < 2; ++d)
                    A(2 * l + d, 2 * k + c) = sim.acceleration()[l][d] - a0[l][d];
            ps.velocity[k][c] = 0.0;
        }
    sim.evaluate_rates();
    Spectrum r;
    const Eigen::VectorXcd ev = A.eigenvalues();
    for (Index k = 0; k < ev.size(); ++k)
        r.lambda_max = std::max(r.lambda_max, std::abs(ev[k]));
    for (Index i = 0; i < n; ++i)
        r.rate_max = std::max(r.rate_max, Real(sim.dissipation_rate()[i]));
    r.dt = sim.stable_dt();
    r.dt_continuum = std::min(s.cfl * s.h / c0, s.viscous_cfl * rho0 * s.h * s.h / mu);
    std::printf("[ dissipative step ] operator %d, mu %g: max |lambda| %.4g 1/s (%.3g mu/(rho "
                "h^2)), bound %.4g 1/s; |lambda| dt %.3f with the step, %.3f with the continuum "
                "limits alone (dt %.3e s, %.3e s); %lld fallbacks\n",
                static_cast<int>(op), mu, r.lambda_max, r.lambda_max * rho0 * s.h * s.h / mu,
                r.rate_max, r.lambda_max * r.dt, r.lambda_max * r.dt_continuum, r.dt,
                r.dt_continuum, static_cast<long long>(sim.fallbacks()));
    return r;
}

} // namespace

TEST(DissipativeStep, KeepsTheNestedAndPairwiseViscousTermsInsideTheMidpointStabilityInterval) {
    for (auto op : {ViscousOperator::Mls, ViscousOperator::MorrisNormalised}) {
        const Spectrum r = linearised_spectrum(op, 1000.0);
        EXPECT_GE(r.rate_max, r.lambda_max * (1.0 - 1e-6)) << "the bound must bound |lambda|";
        EXPECT_LE(r.lambda_max * r.dt, 2.0) << "the midpoint rule is unstable beyond 2";
        EXPECT_GT(r.lambda_max * r.dt_continuum, 2.0)
            << "the configuration no longer shows the failure of the continuum limits";
    }
}

// The PEC scheme's interval on the negative real axis is half the midpoint rule's (|lambda| dt
// <= 1): its step halves the bound's step.
TEST(DissipativeStep, KeepsTheViscousTermsInsideThePecStabilityInterval) {
    for (auto op : {ViscousOperator::Mls, ViscousOperator::MorrisNormalised}) {
        const Spectrum mid = linearised_spectrum(op, 1000.0);
        const Spectrum pec = linearised_spectrum(op, 1000.0, TimeIntegrator::Pec);
        EXPECT_LE(pec.lambda_max * pec.dt, 1.0) << "PEC is unstable beyond 1";
        EXPECT_GT(pec.lambda_max * 2.0 * pec.dt, 1.0)
            << "the configuration no longer needs the halved step";
        EXPECT_DOUBLE_EQ(pec.dt, 0.5 * mid.dt);
    }
}

// Without viscosity the bulk viscosity q alone is the nested term (here still inside the
// interval at the acoustic step: the check is that the bound bounds it and the step keeps it).
TEST(DissipativeStep, KeepsTheBulkViscosityInsideTheMidpointStabilityInterval) {
    const Spectrum r = linearised_spectrum(ViscousOperator::Mls, 0.0);
    EXPECT_GE(r.rate_max, r.lambda_max * (1.0 - 1e-6));
    EXPECT_LE(r.lambda_max * r.dt, 2.0);
}

// With PEC the acoustic step is beyond its interval for q here (|lambda| dt 1.11 at it): the
// bound sets the step.
TEST(DissipativeStep, KeepsTheBulkViscosityInsideThePecStabilityInterval) {
    const Spectrum r = linearised_spectrum(ViscousOperator::Mls, 0.0, TimeIntegrator::Pec);
    EXPECT_GT(r.lambda_max * r.dt_continuum, 1.0) << "the acoustic step no longer needs the bound";
    EXPECT_LE(r.lambda_max * r.dt, 1.0);
}

// The bulk viscosity q is capped where its own rate alpha rho c0 h (sum_k |grad N_k|)^2 / rho
// exceeds 1 / dt_c, dt_c = cfl h / c0 the acoustic step at rest (docs/formulation.md, Sec. 4):
// on the stretched lattice, where q alone pulled the step to 0.75 of the acoustic one, the
// acoustic step sets it again, and the modes stay inside the interval.
TEST(DissipativeStep, BulkViscosityIsCappedAtTheAcousticRate) {
    const Spectrum r = linearised_spectrum(ViscousOperator::Mls, 0.0);
    const Real dt_acoustic = r.dt_continuum;
    EXPECT_GE(r.dt, dt_acoustic * (1.0 - 1e-12));
    EXPECT_LE(r.lambda_max * r.dt, 2.0);
}

// On the real code: the viscous modes of the stretched lattice (mu = 1000 Pa s, small random
// velocities, no gravity) decay with PEC at its step, and grow when its step is doubled to the
// midpoint rule's bound (viscous_cfl 0.25 with the PEC factor: |lambda| dt up to about 1.15).
TEST(DissipativeStep, PecStepDampsTheViscousModesThatTwiceItsStepAmplifies) {
    auto kinetic_ratio = [](Real viscous_cfl) {
        SolverSettings s = stretched_settings();
        s.shifting = 0.0;
        s.integrator = TimeIntegrator::Pec;
        s.viscous_cfl = viscous_cfl;
        Sim2 sim = stretched_simulation(s, 1000.0);
        std::mt19937_64 rng(3);
        std::uniform_real_distribution<Real> u(-1e-3, 1e-3);
        for (auto& v : sim.particles().velocity)
            v = Vec2d(u(rng), u(rng));
        const Real k0 = sim.globals().kinetic;
        for (int k = 0; k < 100; ++k)
            sim.step();
        return sim.globals().kinetic / k0;
    };
    const Real at_step = kinetic_ratio(0.125), at_twice = kinetic_ratio(0.25);
    std::printf("[ dissipative step ] PEC, 100 steps: kinetic energy x %.3g at its step, x %.3g "
                "at twice it\n",
                at_step, at_twice);
    EXPECT_LT(at_step, 1.0);
    EXPECT_GT(at_twice, 1e3);
}
