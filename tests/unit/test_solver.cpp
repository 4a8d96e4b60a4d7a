// The solver's discrete operators and invariants (docs/formulation.md):
//  - the sign of the momentum equation (9): a pressure gradient accelerates towards low pressure;
//  - a free blob (no walls, no gravity): the internal forces and torques sum to zero at every
//    rate evaluation, linear momentum is constant to round-off over 1000 steps, and the drift of
//    angular momentum (not an exact invariant of (10) with an explicit integrator) falls with dt;
//  - a hydrostatic column settles to the hydrostatic pressure with no spurious motion;
//  - the same bits on 1 and 2 threads;
//  - a NaN in the state stops the step with a message naming the particle;
//  - the pairwise viscous operators (Morris, Fox & Zhu 1997, eq. (8), plain and normalised):
//    pair forces that cancel (linear momentum to round-off), the order of the discrete
//    Laplacian on a periodic lattice, and the odd-even mode that the nested MLS gradients miss.
#include "mlsph/kernels/wendland_c2.hpp"
#include "support/case_fixtures.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

using namespace mlsph;

namespace {

using Sim2 = Simulation<2, WendlandC2<2>>;

SolverSettings settings_for(Real dx, Real h_over_dx = 1.3) {
    SolverSettings s;
    s.dx = dx;
    s.h = h_over_dx * dx;
    s.gravity = Vec<3>::Zero();
    s.hydrostatic_init = false;
    return s;
}

// A disc of radius R on a jittered lattice (no walls), with a smooth random velocity field plus
// a rigid rotation so that torques are non-trivial.
Scene<2> blob(Real R, Real dx, unsigned seed) {
    Scene<2> sc;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<Real> u(-0.15, 0.15);
    const int m = static_cast<int>(std::ceil(R / dx));
    const Real a1 = 0.3, a2 = -0.2, k1 = 2.1, k2 = 1.7, phi = 0.4, omega = 0.8;
    for (int i = -m; i <= m; ++i)
        for (int j = -m; j <= m; ++j) {
            Vec2d x((i + u(rng)) * dx, (j + u(rng)) * dx);
            if (x.norm() > R)
                continue;
            Vec2d v(a1 * std::sin(k1 * x[1] + phi) - omega * x[1],
                    a2 * std::cos(k2 * x[0]) + omega * x[0]);
            sc.particles.add(x, v, 1000.0 * dx * dx, dx * dx, 0, ParticleKind::Fluid);
        }
    sc.fluid_counts = {sc.particles.size()};
    return sc;
}

std::vector<FluidMaterial> water(Real mu = 0.0, Real c0 = 20.0) {
    return {FluidMaterial{"water", TaitEos(1000.0, 1000.0 * c0 * c0 / 7.0, 7.0), mu}};
}

struct Sums {
    Vec2d force = Vec2d::Zero();
    Real torque = 0.0, force_scale = 0.0, torque_scale = 0.0;
};
Sums internal_sums(const Sim2& sim) {
    Sums s;
    const auto& ps = sim.particles();
    for (Index i = 0; i < ps.size(); ++i) {
        const Vec2d F = ps.mass[i] * sim.acceleration()[i]; // g = 0: all internal
        s.force += F;
        s.torque += ps.position[i][0] * F[1] - ps.position[i][1] * F[0];
        s.force_scale += F.norm();
        s.torque_scale += ps.position[i].norm() * F.norm();
    }
    return s;
}

} // namespace

// The Tait pressure takes (rho/rho0)^gamma by multiplication when gamma is whole: within a few
// ulps of std::pow (not its bits); any other gamma is std::pow's.
TEST(TaitEos, WholeGammaByMultiplicationWithinUlpsOfPow) {
    const Real B = 1000.0 * 40.0 * 40.0 / 7.0;
    for (Real gamma : {1.0, 2.0, 7.0, 7.5}) {
        const TaitEos eos(1000.0, B, gamma, 50.0);
        for (Real rho = 900.0; rho <= 1100.0; rho += 0.37) {
            const Real x = std::pow(rho / 1000.0, gamma);
            const Real p = eos.pressure(rho), p_pow = B * (x - 1.0) + 50.0;
            if (gamma == 7.5)
                ASSERT_EQ(p, p_pow);
            else // the relative error of x^gamma times its condition in the pressure
                ASSERT_LE(std::abs(p - p_pow),
                          8.0 * std::numeric_limits<Real>::epsilon() * B * x + 1e-9)
                    << "gamma " << gamma << " rho " << rho;
        }
    }
}

TEST(Solver, PressureGradientAcceleratesTowardsLowPressure) {
    // gamma = 1 makes p linear in rho: rho = rho0 (1 + k x / B) gives p = k x, and the interior
    // acceleration must be -grad p / rho = -k / rho along x (eq. (9) with the minus sign of the
    // integration by parts; the sign printed in the paper would push towards high pressure).
    // On a uniform lattice with uniform volumes the discrete gradient of a linear field is exact
    // (sum_j x_j (x) grad N_i(x_j) = -I by the lattice's symmetry); the volumes V_j = m/rho_j vary
    // by k x / B = 4e-5 here, which bounds the relative error (docs/formulation.md).
    const Real dx = 0.02, rho0 = 1000.0, B = 1e8, k = 5e3;
    Scene<2> sc;
    for (int i = 0; i < 40; ++i)
        for (int j = 0; j < 40; ++j)
            sc.particles.add(Vec2d((i + 0.5) * dx, (j + 0.5) * dx), Vec2d::Zero(), rho0 * dx * dx,
                             dx * dx, 0, ParticleKind::Fluid);
    for (Index i = 0; i < sc.particles.size(); ++i)
        sc.particles.density[i] = rho0 * (1.0 + k * sc.particles.position[i][0] / B);
    sc.fluid_counts = {sc.particles.size()};
    auto s = settings_for(dx);
    s.bulk_viscosity = 0.0;
    s.density_diffusion = 0.0;
    Sim2 sim(std::move(sc), {FluidMaterial{"lin", TaitEos(rho0, B, 1.0), 0.0}}, s);
    sim.evaluate_rates();
    const auto& ps = sim.particles();
    int checked = 0;
    Real worst = 0.0;
    for (Index i = 0; i < ps.size(); ++i) {
        const Vec2d& x = ps.position[i];
        if (x[0] < 0.2 || x[0] > 0.6 || x[1] < 0.2 || x[1] > 0.6)
            continue; // interior only: the free edges are traction-free
        const Real expected = -k / ps.density[i];
        // Sign first: towards low pressure.
        ASSERT_LT(sim.acceleration()[i][0], 0.0) << i;
        worst = std::max(worst, std::abs(sim.acceleration()[i][0] / expected - 1.0));
        EXPECT_NEAR(sim.acceleration()[i][1], 0.0, 1e-9 * std::abs(expected)) << i;
        ++checked;
    }
    EXPECT_GT(checked, 100);
    std::printf("[ pressure gradient ] worst relative error %.3e\n", worst);
    EXPECT_LT(worst, 0.8 * k / B);
}

// (mu, derivative, viscous operator, reconstructed viscosity)
class FreeBlob
    : public ::testing::TestWithParam<std::tuple<Real, MlsDerivative, ViscousOperator, Real>> {};

TEST_P(FreeBlob, InternalForcesAndTorquesVanishAndMomentumIsConstant) {
    const auto [mu, derivative, op, reconstructed] = GetParam();
    const Real dx = 0.05;
    auto s = settings_for(dx);
    s.mls.derivative = derivative;
    s.viscous_operator = op;
    s.reconstructed_viscosity = reconstructed; // central and antisymmetric like the nodal form
    // The Morris pair force is along v_ij, not x_ij: the torque sum is not an invariant of it
    // (docs/formulation.md, Sec. 5); it is printed, and asserted only for the MLS operator.
    const bool central = mu == 0.0 || op == ViscousOperator::Mls;
    Real worst_torque = 0.0;
    Sim2 sim(blob(0.5, dx, 3), water(mu), s);
    const auto& ps = sim.particles();
    auto momentum = [&] {
        Vec2d P = Vec2d::Zero();
        for (Index i = 0; i < ps.size(); ++i)
            P += ps.mass[i] * ps.velocity[i];
        return P;
    };
    const Vec2d P0 = momentum();
    Real P_scale = 0.0;
    for (Index i = 0; i < ps.size(); ++i)
        P_scale += ps.mass[i] * ps.velocity[i].norm();
    for (int step = 0; step < 1000; ++step) {
        sim.step();
        // The last evaluation of the step (at t + dt/2) is the one left in acceleration().
        if (step % 50 == 0) {
            sim.evaluate_rates();
            const Sums sm = internal_sums(sim);
            ASSERT_GT(sm.force_scale, 0.0);
            ASSERT_LT(sm.force.norm(), 1e-12 * sm.force_scale) << "step " << step;
            worst_torque = std::max(worst_torque, std::abs(sm.torque) / sm.torque_scale);
            if (central)
                ASSERT_LT(std::abs(sm.torque), 1e-12 * sm.torque_scale) << "step " << step;
        }
    }
    std::printf("[ free blob ] mu %g operator %d: worst |torque sum| / scale %.3e\n", mu,
                static_cast<int>(op), worst_torque);
    EXPECT_EQ(sim.fallback_total(), 0);
    // 1000 steps of round-off: each step adds ~1e-16 of the momentum scale.
    EXPECT_LT((momentum() - P0).norm(), 1e-12 * P_scale);
}

INSTANTIATE_TEST_SUITE_P(
    InviscidAndViscous, FreeBlob,
    ::testing::Values(std::make_tuple(0.0, MlsDerivative::Full, ViscousOperator::Mls, 0.0),
                      std::make_tuple(0.0, MlsDerivative::Diffuse, ViscousOperator::Mls, 0.0),
                      std::make_tuple(5.0, MlsDerivative::Full, ViscousOperator::Mls, 0.0),
                      std::make_tuple(5.0, MlsDerivative::Full, ViscousOperator::Morris, 0.0),
                      std::make_tuple(5.0, MlsDerivative::Full, ViscousOperator::MorrisNormalised,
                                      0.0),
                      std::make_tuple(0.0, MlsDerivative::Full, ViscousOperator::Mls, 0.5),
                      // the plain-kernel baseline: its symmetric pair forces cancel in pairs
                      std::make_tuple(0.0, MlsDerivative::Kernel, ViscousOperator::Mls, 0.0),
                      std::make_tuple(5.0, MlsDerivative::Kernel, ViscousOperator::Morris, 0.0)));

// Angular momentum: dL/dt = sum_i m_i (v-hat_i x v_i) since particles move with the MLS
// interpolated velocity (10); the drift is a spatial interpolation error, O(h^2), not a time
// integration error. Measured: halving dt leaves it unchanged to 1 %, halving dx divides it by
// about 4 (docs/formulation.md, "Conservation"). Both are asserted.
TEST(Solver, AngularMomentumDriftIsASpatialErrorThatFallsWithTheSpacing) {
    const Real T = 0.05;
    auto drift = [&](Real dx, Real cfl) {
        auto s = settings_for(dx);
        s.cfl = cfl;
        s.artificial_viscosity = 0.0; // inviscid: only the interpolation error is left
        s.bulk_viscosity = 0.0;
        s.shifting = 0.0; // the shift moves particles off (10): a position error of its own
        Sim2 sim(blob(0.5, dx, 4), water(), s);
        auto L = [&] {
            Real l = 0.0;
            const auto& ps = sim.particles();
            for (Index i = 0; i < ps.size(); ++i)
                l += ps.mass[i] * (ps.position[i][0] * ps.velocity[i][1] -
                                   ps.position[i][1] * ps.velocity[i][0]);
            return l;
        };
        const Real L0 = L();
        while (sim.time() < T)
            sim.step(T - sim.time());
        const Real d = std::abs(L() - L0) / std::abs(L0);
        std::printf("[ angular momentum ] dx %.4f cfl %.3f %4lld steps  relative drift %.4e\n", dx,
                    cfl, static_cast<long long>(sim.steps()), d);
        return d;
    };
    const Real coarse = drift(0.05, 0.2), coarse_small_dt = drift(0.05, 0.1);
    const Real fine = drift(0.025, 0.2);
    EXPECT_NEAR(coarse_small_dt / coarse, 1.0, 0.05);
    EXPECT_LT(fine, coarse / 2.5); // second order in space would give 4
}

TEST(Solver, HydrostaticColumnSettles) {
    // A 1 m x 0.5 m water column in a 1 m x 1 m tank.
    const CaseSpec spec = test::BoxCase{.name = "hydrostatic",
                                        .spacing = 0.025,
                                        .density = 1000.0,
                                        .sound_speed = 31.3,
                                        .region = {{0.0, 0.0}, {1.0, 0.5}},
                                        .tank = test::Box2{{0.0, 0.0}, {1.0, 1.0}}}
                              .spec();
    Sim2 sim = test::make_simulation<Sim2>(spec, test::spacing_settings(spec));
    while (sim.time() < spec.time.end_time)
        sim.step(spec.time.end_time - sim.time());
    sim.evaluate_rates();
    const auto& ps = sim.particles();
    const Real g = 9.81, H_ref = 0.5;
    Real vmax = 0.0, p_bottom = 0.0, y_bottom = 0.0, volume = 0.0;
    int n_bottom = 0;
    for (Index i = 0; i < ps.size(); ++i) {
        if (ps.kind[i] != ParticleKind::Fluid)
            continue;
        vmax = std::max(vmax, ps.velocity[i].norm());
        volume += ps.mass[i] / ps.density[i];
        ASSERT_GT(ps.position[i][1], 0.0);
        ASSERT_GT(ps.position[i][0], 0.0);
        ASSERT_LT(ps.position[i][0], 1.0);
        if (ps.position[i][1] < spec.spacing) {
            p_bottom += ps.pressure[i];
            y_bottom += ps.position[i][1];
            ++n_bottom;
        }
    }
    ASSERT_GT(n_bottom, 0);
    p_bottom /= n_bottom;
    y_bottom /= n_bottom;
    const Real H = volume / 1.0; // free-surface height from the fluid volume (tank 1 m wide)
    const Real p_exact = 1000.0 * g * (H - y_bottom);
    std::printf("[ hydrostatic ] H %.4f  bottom layer p %.1f Pa, exact %.1f Pa (%.2f%%), max speed "
                "%.2e m/s (%.3f%% of sqrt(gH))\n",
                H, p_bottom, p_exact, 100 * (p_bottom - p_exact) / p_exact, vmax,
                100 * vmax / std::sqrt(g * H_ref));
    EXPECT_NEAR(p_bottom, p_exact, 0.02 * 1000.0 * g * H);
    EXPECT_LT(vmax, 0.01 * std::sqrt(g * H_ref));
    EXPECT_GE(sim.min_wall_distance(), 0.25 * spec.spacing * (1 - 1e-9));
}

// A NaN in the state (here the velocity of the first particle) stops the step with a message
// that names the particle, instead of running on with NaN. The check runs inside the
// corrector's loop, which finds the first such particle on any thread count.
TEST(Solver, ANonFiniteStateStopsTheStepNamingTheParticle) {
    for (int threads : {1, 2}) {
        SCOPED_TRACE(threads);
        omp_set_num_threads(threads);
        const Real dx = 0.05;
        Sim2 sim(blob(0.5, dx, 5), water(), settings_for(dx));
        sim.step();
        sim.particles().velocity[0][1] = std::numeric_limits<Real>::quiet_NaN();
        const std::string id = "particle id " + std::to_string(sim.particles().id[0]) + " ";
        try {
            sim.step();
            ADD_FAILURE() << "a NaN velocity did not stop the step";
        } catch (const SimulationError& e) {
            const std::string what = e.what();
            EXPECT_NE(what.find("became non-finite"), std::string::npos) << what;
            EXPECT_NE(what.find(id), std::string::npos) << what;
        }
    }
    omp_set_num_threads(omp_get_num_procs());
}

// With and without particle shifting (which reads the kernel values the MLS pass keeps).
TEST(Solver, SameBitsOnOneAndTwoThreads) {
    const Real dx = 0.05;
    for (Real shifting : {0.0, 1.0}) {
        SCOPED_TRACE(shifting);
        std::vector<ParticleSet<2>> results;
        for (int threads : {1, 2}) {
            omp_set_num_threads(threads);
            auto s = settings_for(dx);
            s.mls.weighting = MlsWeighting::VolumeWeighted;
            s.shifting = shifting;
            Sim2 sim(blob(0.5, dx, 5), water(1.0), s);
            for (int k = 0; k < 100; ++k)
                sim.step();
            results.push_back(sim.particles());
        }
        omp_set_num_threads(omp_get_num_procs());
        ASSERT_EQ(results[0].size(), results[1].size());
        for (Index i = 0; i < results[0].size(); ++i) {
            ASSERT_EQ(results[0].id[i], results[1].id[i]);
            for (int d = 0; d < 2; ++d) {
                ASSERT_EQ(results[0].position[i][d], results[1].position[i][d]);
                ASSERT_EQ(results[0].velocity[i][d], results[1].velocity[i][d]);
            }
            ASSERT_EQ(results[0].density[i], results[1].density[i]);
        }
    }
}

namespace {

// A periodic n x n lattice on the unit square, fluid at rest density (p = 0 everywhere), with the
// shear field u = U sin(2 pi y) or the odd-even mode u = U (-1)^k of the layers k; returns the
// ratio of the computed acceleration a_x to nu d2u/dy2 (-nu k^2 u for the sine), the mean over
// the particles where |u| > U / 2.
Real laplacian_ratio(int n, ViscousOperator op, bool odd_even = false) {
    const CaseSpec spec = test::BoxCase{.name = "lattice",
                                        .spacing = 1.0 / n,
                                        .fluid = "f",
                                        .density = 1.0,
                                        .viscosity = 0.01,
                                        .sound_speed = 10.0,
                                        .hydrostatic = false,
                                        .domain = test::Box2{{0.0, 0.0}, {1.0, 1.0}}}
                              .spec();
    auto scene = build_scene<2>(spec);
    const Real k = 2.0 * std::numbers::pi, dx = spec.spacing;
    for (Index i = 0; i < scene.particles.size(); ++i) {
        const Real y = scene.particles.position[i][1];
        // Lattice points at (k + 1/2) dx: sin(pi y / dx) = (-1)^k.
        scene.particles.velocity[i] =
            Vec2d(odd_even ? std::sin(std::numbers::pi * y / dx) : std::sin(k * y), 0.0);
    }
    auto s = settings_for(spec.spacing);
    s.bulk_viscosity = 0.0;
    s.artificial_viscosity = 0.0;
    s.density_diffusion = 0.0;
    s.viscous_operator = op;
    const Real mu = 0.01, rho0 = 1.0;
    Sim2 sim(std::move(scene), {FluidMaterial{"f", TaitEos(rho0, 100.0, 7.0), mu}}, s);
    sim.evaluate_rates();
    EXPECT_EQ(sim.fallbacks(), 0);
    const auto& ps = sim.particles();
    Real sum = 0.0;
    int count = 0;
    for (Index i = 0; i < ps.size(); ++i) {
        const Real u = ps.velocity[i][0];
        if (std::abs(u) < 0.5)
            continue;
        // Odd-even mode: the centred second difference of (-1)^k is -4 u / dx^2.
        const Real lap = odd_even ? -4.0 * u / (dx * dx) : -k * k * u;
        sum += sim.acceleration()[i][0] / (mu / rho0 * lap);
        ++count;
    }
    EXPECT_GT(count, n * n / 4);
    return sum / count;
}

} // namespace

// The discrete second moment M = -(1/2) sum_j V_j (dW/dr / r) |x_ij|^4 / (|x_ij|^2 + 0.01 h^2) of a
// square lattice at h = 1.3 dx, the limit of the plain Morris Laplacian of a smooth field as
// dx -> 0 at fixed h / dx (1 in the continuum with eta = 0; docs/formulation.md, Sec. 4).
// With odd_even, instead the plain Morris sum for u = (-1)^b over the centred second difference
// -4 u / dx^2: -(dx^2 / 2) sum_j V_j (dW/dr / r) |x_ij|^2 / (|x_ij|^2 + 0.01 h^2) (1 - (-1)^b).
Real lattice_moment(bool odd_even = false) {
    const Real dx = 1.0, h = 1.3 * dx, eta2 = 0.01 * h * h;
    const WendlandC2<2> w(h);
    Real m = 0.0;
    for (int a = -3; a <= 3; ++a)
        for (int b = -3; b <= 3; ++b) {
            const Real r2 = (a * a + b * b) * dx * dx;
            if (!(r2 > 0.0))
                continue;
            const Real f = dx * dx * w.sample(std::sqrt(r2)).dw_over_r * r2 / (r2 + eta2);
            m -= odd_even ? 0.5 * dx * dx * f * (b % 2 == 0 ? 0.0 : 2.0) : 0.5 * f * r2;
        }
    return m;
}

// a / (nu u'') for u = sin(2 pi y) at n = 16, 32, 64 points per wavelength. All three operators
// are second order on the lattice (the leading error is the fourth moment, (k h)^2, of the
// Taylor series of u); the MLS and normalised Morris operators tend to 1, plain Morris to the
// lattice moment M (0.9627 here: -2.6 % from the lattice quadrature of the kernel's second
// moment, -1.1 % from the 0.01 h^2 in the denominator). Measured (this test's output): orders
// 1.953, 1.985, 1.985; Richardson limits 0.99996, 0.96287 (M = 0.96268), 0.999997. Asserted:
// the order within 0.2 of 2, and the limit within 1e-3 (the next term, (k h)^4 at n = 32, is
// 1e-4) of 1 or M.
TEST(ViscousOperator, LaplacianOfAShearWaveOnALatticeIsSecondOrder) {
    const Real M = lattice_moment();
    for (auto op :
         {ViscousOperator::Mls, ViscousOperator::Morris, ViscousOperator::MorrisNormalised}) {
        const Real r16 = laplacian_ratio(16, op), r32 = laplacian_ratio(32, op),
                   r64 = laplacian_ratio(64, op);
        const Real order = std::log2(std::abs((r16 - r32) / (r32 - r64)));
        const Real limit = r64 + (r64 - r32) / 3.0; // Richardson, second order
        std::printf("[ laplacian ] operator %d: a / (nu u'') = %.6f %.6f %.6f (n = 16, 32, 64), "
                    "observed order %.3f, extrapolated %.6f (lattice moment %.6f)\n",
                    static_cast<int>(op), r16, r32, r64, order, limit, M);
        EXPECT_NEAR(order, 2.0, 0.2);
        EXPECT_NEAR(limit, op == ViscousOperator::Morris ? M : 1.0, 1e-3);
    }
}

// The odd-even mode u = (-1)^k of the particle layers (the zigzag of the Poiseuille profile,
// docs/validation.md): the symmetric MLS gradient of it is zero on a lattice, so the nested
// MLS operator exerts no force on it at all (to round-off); the pairwise operators damp it at
// a rate of the order of the centred second difference: exactly the lattice sum of (8) for that
// mode (measured 0.825 of it), over M for the normalised operator (0.857).
TEST(ViscousOperator, OddEvenModeOfTheLayersIsSeenOnlyByThePairwiseOperators) {
    const Real expected = lattice_moment(true), M = lattice_moment();
    for (auto op :
         {ViscousOperator::Mls, ViscousOperator::Morris, ViscousOperator::MorrisNormalised}) {
        const Real r = laplacian_ratio(32, op, true);
        std::printf("[ odd-even ] operator %d: a / (nu * second difference) = %.6f (lattice sum "
                    "%.6f)\n",
                    static_cast<int>(op), r, expected);
        if (op == ViscousOperator::Mls)
            EXPECT_LT(std::abs(r), 1e-9);
        else // (dW/dr)/r is stored per pair in a 16-bit fixed point of its largest value
             // (KernelGradientStore, docs/performance.md, "Memory"): each pair term is off by up
             // to 1/131070 of the largest term, and the odd-even sum, whose terms alternate in
             // sign, matches the double lattice sum to 4.4e-5 (Morris) and 1.6e-4 (normalised:
             // its moment M is summed from the same codes) of it. It matched to 1e-7 with the
             // float store and to 1e-9 with double (MLSPH_PAIR_DOUBLE, which this bound covers).
            EXPECT_NEAR(r, op == ViscousOperator::Morris ? expected : expected / M,
                        sizeof(KernelGradientStore) == 2 ? 2e-4 * expected : 1e-7 * expected);
    }
}

// Particle shifting (docs/formulation.md, Sec. 7) on a jittered periodic lattice in uniform
// translation, where nothing else moves the particles relative to each other (uniform density:
// p = 0; the MLS interpolation of a constant velocity is exact): with the shift the closest pair
// opens up towards the lattice spacing, without it the arrangement only translates; the
// velocities, and so the momentum, are never touched, and a fluid at rest is not shifted.
TEST(Solver, ShiftingEvensOutAJitteredLatticeAndLeavesTheVelocities) {
    const CaseSpec spec = test::BoxCase{.name = "shift",
                                        .spacing = 0.05,
                                        .jitter = 0.3,
                                        .fluid = "f",
                                        .density = 1.0,
                                        .sound_speed = 10.0,
                                        .hydrostatic = false,
                                        .domain = test::Box2{{0.0, 0.0}, {1.0, 1.0}}}
                              .spec();
    auto closest = [](const Sim2& sim) {
        const auto& ps = sim.particles();
        Real d = std::numeric_limits<Real>::infinity();
        for (Index i = 0; i < ps.size(); ++i)
            for (Index j = i + 1; j < ps.size(); ++j) {
                Vec2d r = ps.position[i] - ps.position[j];
                for (int k = 0; k < 2; ++k)
                    r[k] -= std::round(r[k]); // periodic unit square
                d = std::min(d, r.norm());
            }
        return d;
    };
    for (Real speed : {1.0, 0.0})
        for (Real a : {0.0, 3.0}) {
            auto scene = build_scene<2>(spec);
            for (Index i = 0; i < scene.particles.size(); ++i)
                scene.particles.velocity[i] = speed * Vec2d(1.0, 0.5);
            auto s = settings_for(spec.spacing);
            s.artificial_viscosity = 0.0;
            s.bulk_viscosity = 0.0;
            s.density_diffusion = 0.0;
            s.shifting = a;
            s.max_dt = 1.5e-3; // the acoustic step; a fluid at rest would take max_dt
            Sim2 sim(std::move(scene), {FluidMaterial{"f", TaitEos(1.0, 100.0 / 7.0, 7.0), 0.0}},
                     s);
            const Real d0 = closest(sim);
            for (int k = 0; k < 200; ++k)
                sim.step();
            const Real d1 = closest(sim);
            std::printf("[ shifting ] speed %g A %g: closest pair %.4f dx -> %.4f dx\n", speed, a,
                        d0 / spec.spacing, d1 / spec.spacing);
            for (Index i = 0; i < sim.particles().size(); ++i)
                ASSERT_EQ(sim.particles().velocity[i], speed * Vec2d(1.0, 0.5));
            if (a > 0.0 && speed > 0.0)
                EXPECT_GT(d1, d0 + 0.2 * spec.spacing); // measured 0.459 -> 0.950 dx
            else
                EXPECT_NEAR(d1, d0, 1e-9 * spec.spacing);
        }
}
