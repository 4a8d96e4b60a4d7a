// The two time integrators (time.integrator; docs/formulation.md, "Time integration"): the
// paper's explicit midpoint predictor-corrector, two rate evaluations a step, and PEC, whose
// predictor takes the last step's midpoint rates, one evaluation a step. Both must be second
// order in dt on the whole scheme, and PEC must evaluate the rates once a step.
#include "mlsph/kernels/wendland_c2.hpp"
#include "support/case_fixtures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <vector>

using namespace mlsph;

namespace {

using Sim2 = Simulation<2, WendlandC2<2>>;

Sim2 make_column(TimeIntegrator scheme, Real dt) {
    const CaseSpec spec = test::water_column.spec();
    SolverSettings s = test::spacing_settings(spec);
    s.integrator = scheme;
    s.max_dt = dt; // below the stable step: every step is dt
    // The shift is applied after the step, by A h |v| dt grad C: a splitting of first order in
    // dt, so the order of the integrator alone is measured without it.
    s.shifting = 0.0;
    // The tension clip, p -> max(p, 0) in the stress and the density floor after each step, is
    // a Lipschitz but not a smooth function of the state: with it the observed order of the whole
    // scheme is 1.37 for the midpoint rule and 1.55 for PEC on this test (measured), 2.02 and 2.11
    // without it (docs/formulation.md, "Time integration").
    s.clip_tension = false;
    return test::make_simulation<Sim2>(spec, s);
}

// The fluid positions after `steps` steps of dt, by particle id (the cell sort reorders them).
std::vector<Vec2d> positions_after(TimeIntegrator scheme, Real dt, int steps) {
    Sim2 sim = make_column(scheme, dt);
    for (int k = 0; k < steps; ++k)
        sim.step();
    EXPECT_EQ(sim.wall_corrections(), 0) << "the push-out is not smooth in time";
    EXPECT_EQ(sim.rejected_steps(), 0);
    const auto& ps = sim.particles();
    std::vector<Vec2d> x(static_cast<std::size_t>(ps.size()), Vec2d::Zero());
    for (Index i = 0; i < ps.size(); ++i)
        x[static_cast<std::size_t>(ps.id[i])] = ps.position[i];
    return x;
}

Real max_difference(const std::vector<Vec2d>& a, const std::vector<Vec2d>& b) {
    Real d = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i)
        d = std::max(d, (a[i] - b[i]).norm());
    return d;
}

class Integrator : public ::testing::TestWithParam<TimeIntegrator> {};

} // namespace

// Self-convergence to t = 0.016 s with dt = 2.5e-4, 1.25e-4 and 6.25e-5 s (the stable step is
// about 8e-4 s): the differences between successive halvings fall by 4 for a second-order scheme
// (PEC reaches its asymptotic range there: 2.64 with dt twice as large).
TEST_P(Integrator, IsSecondOrderInTime) {
    const Real T = 0.016;
    const int n = 64;
    const auto x1 = positions_after(GetParam(), T / n, n);
    const auto x2 = positions_after(GetParam(), T / (2 * n), 2 * n);
    const auto x4 = positions_after(GetParam(), T / (4 * n), 4 * n);
    const Real e1 = max_difference(x1, x2), e2 = max_difference(x2, x4);
    const Real order = std::log2(e1 / e2);
    std::printf("[ integrator ] differences %.3e, %.3e m: observed order %.3f\n", e1, e2, order);
    EXPECT_GT(e2, 0.0);
    EXPECT_GT(order, 1.8);
    EXPECT_LT(order, 2.3);
}

// PEC evaluates the rates once a step (the first step twice: it has no carried rates yet); the
// midpoint rule twice.
TEST_P(Integrator, EvaluatesTheRatesOnceOrTwiceAStep) {
    Sim2 sim = make_column(GetParam(), 5e-4);
    const int steps = 30;
    for (int k = 0; k < steps; ++k)
        sim.step();
    ASSERT_EQ(sim.rejected_steps(), 0);
    if (GetParam() == TimeIntegrator::Pec) {
        EXPECT_EQ(sim.rate_evaluations(), steps + 1);
        EXPECT_TRUE(sim.carries_rates());
    } else {
        EXPECT_EQ(sim.rate_evaluations(), 2 * steps);
        EXPECT_FALSE(sim.carries_rates());
    }
}

INSTANTIATE_TEST_SUITE_P(Schemes, Integrator,
                         ::testing::Values(TimeIntegrator::Midpoint, TimeIntegrator::Pec),
                         [](const auto& info) {
                             return info.param == TimeIntegrator::Pec ? "pec" : "midpoint";
                         });

// The stability limits of real_axis_stability_limit() against the schemes' steps on y' = lambda y
// iterated directly: the midpoint rule's y_{n+1} = y_n + z (y_n + z/2 y_n); PEC's predictor
// from the carried slope, u_{n+1} = y_n + z/2 u_n (u the last midpoint state), then y_{n+1} =
// y_n + z u_{n+1}. Just inside the limit the amplitude decays; just beyond it, it grows. On the
// imaginary axis (z = i y, the acoustic modes) both grow slowly, as y^4: 1 + y^4/8 a step for
// the midpoint rule and about twice that for PEC, which the schemes' dissipation has to cover
// (docs/formulation.md, "Time integration").
TEST(IntegratorStability, LimitsOnTheRealAxisAndGrowthOnTheImaginaryAxis) {
    using C = std::complex<double>;
    auto growth = [](TimeIntegrator scheme, C z) {
        C y = 1.0, u = 1.0;
        const int steps = 4000;
        for (int k = 0; k < steps; ++k) {
            if (scheme == TimeIntegrator::Midpoint) {
                y = y + z * (y + 0.5 * z * y);
            } else {
                u = y + 0.5 * z * u;
                y = y + z * u;
            }
        }
        return std::pow(std::abs(y), 1.0 / steps); // the amplification a step
    };
    for (auto scheme : {TimeIntegrator::Midpoint, TimeIntegrator::Pec}) {
        const Real limit = real_axis_stability_limit(scheme);
        EXPECT_LT(growth(scheme, C(-0.98 * limit, 0.0)), 1.0);
        EXPECT_GT(growth(scheme, C(-1.02 * limit, 0.0)), 1.0);
    }
    const Real y = 0.2;
    const Real g_mid = growth(TimeIntegrator::Midpoint, C(0.0, y)) - 1.0;
    const Real g_pec = growth(TimeIntegrator::Pec, C(0.0, y)) - 1.0;
    EXPECT_NEAR(g_mid, std::pow(y, 4) / 8.0, 0.05 * std::pow(y, 4) / 8.0);
    EXPECT_GT(g_pec, 1.8 * g_mid);
    EXPECT_LT(g_pec, 2.4 * g_mid);
}
