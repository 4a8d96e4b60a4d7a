// Each term of the scheme alone, in a scheme of its own (Simulation::evaluate_rates_with): what
// the term must do on a field where its answer is known, on a regular lattice (whose interior is
// translation and point-reflection symmetric) or a jittered disc (no symmetry to hide behind).
// Tolerances are round-off: a few hundred ulps of the sums' magnitudes.
#include "mlsph/geometry/scene.hpp"
#include "mlsph/kernels/wendland_c2.hpp"
#include "mlsph/solver/simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

using namespace mlsph;

namespace {

using Sim2 = Simulation<2, WendlandC2<2>>;
constexpr Real dx = 0.05, rho0 = 1000.0, c0 = 20.0;
constexpr Real round_off = 1e-12; // relative: sums of ~30 terms of a few ulps each

TaitEos water_eos() { return TaitEos(rho0, rho0 * c0 * c0 / 7.0, 7.0); }

std::vector<FluidMaterial> water(Real mu = 0.0) {
    return {FluidMaterial{"water", water_eos(), mu}};
}

// Nothing switched on but what a test asks for: no gravity, no stabilisation.
SolverSettings bare() {
    return SolverSettings{.dx = dx,
                          .h = 1.3 * dx,
                          .bulk_viscosity = 0.0,
                          .artificial_viscosity = 0.0,
                          .clip_tension = false,
                          .density_diffusion = 0.0,
                          .shifting = 0.0,
                          .gravity = Vec<3>::Zero(),
                          .hydrostatic_init = false};
}

using Field2 = std::function<Vec2d(const Vec2d&)>;
using Scalar2 = std::function<Real(const Vec2d&)>;

// Fluid particles on the sites of an n x n lattice centred on the origin, each moved by up to
// `jitter` dx (uniform, from `seed`) and kept if `keep` says so, with velocity v(x) and density
// rho(x); each keeps the lattice volume dx^2 (m = rho dx^2).
Scene<2> particles(int n, Real jitter, unsigned seed, const std::function<bool(const Vec2d&)>& keep,
                   const Field2& v, const Scalar2& rho) {
    Scene<2> sc;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<Real> u(-jitter, jitter);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const Vec2d site((i - 0.5 * (n - 1)) * dx, (j - 0.5 * (n - 1)) * dx);
            const Vec2d x = jitter > 0.0 ? Vec2d(site + dx * Vec2d(u(rng), u(rng))) : site;
            if (keep(x))
                sc.particles.add(x, v(x), rho(x) * dx * dx, dx * dx, 0, ParticleKind::Fluid);
        }
    sc.fluid_counts = {sc.particles.size()};
    return sc;
}

Scene<2> lattice(int n, const Field2& v, const Scalar2& rho) {
    return particles(n, 0.0, 0, [](const Vec2d&) { return true; }, v, rho);
}

// A disc of radius R on a lattice jittered by up to 0.15 dx.
Scene<2> disc(Real R, unsigned seed, const Field2& v, const Scalar2& rho) {
    const int n = 2 * static_cast<int>(std::ceil(R / dx)) + 1;
    return particles(n, 0.15, seed, [R](const Vec2d& x) { return x.norm() <= R; }, v, rho);
}

Real uniform(const Vec2d&) { return rho0; }
Vec2d at_rest(const Vec2d&) { return Vec2d::Zero(); }

// Interior of the lattice: two supports (the fits of i and of its neighbours are then those of
// the infinite lattice) from every edge.
bool interior(const Sim2& sim, const Vec2d& x, int n) {
    const Real edge = 0.5 * (n - 1) * dx - 2.0 * sim.kernel().support_radius();
    return std::abs(x[0]) <= edge && std::abs(x[1]) <= edge;
}

// A random velocity field (no symmetry), for the conservation tests.
Field2 random_velocity(unsigned seed) {
    auto rng = std::make_shared<std::mt19937_64>(seed);
    return [rng](const Vec2d&) {
        std::uniform_real_distribution<Real> u(-1.0, 1.0);
        return Vec2d(u(*rng), u(*rng));
    };
}

struct Sums {
    Vec2d force = Vec2d::Zero();
    Real torque = 0.0, power = 0.0;   // sum of x x F and of v . F
    Real force_scale = 0.0, torque_scale = 0.0;
};

Sums force_sums(const Sim2& sim) {
    const auto& ps = sim.particles();
    Sums s;
    for (Index i = 0; i < ps.size(); ++i) {
        const Vec2d f = ps.mass[i] * sim.acceleration()[i];
        const Vec2d& x = ps.position[i];
        s.force += f;
        s.torque += x[0] * f[1] - x[1] * f[0];
        s.power += ps.velocity[i].dot(f);
        s.force_scale += f.norm();
        s.torque_scale += x.norm() * f.norm();
    }
    return s;
}

} // namespace

// Alone, the stress divergence of (9) on p(x) = p0 + G . x (no velocity): on the interior of a
// regular lattice grad N_i(x_j) = -grad N_j(x_i), so -sum_j V_j sigma_j grad N_i(x_j) is V times
// the MLS gradient of p, exact for a linear field: a = -G / rho to round-off.
TEST(TermStressDivergence, AloneGivesTheExactGradientOfALinearPressure) {
    const TaitEos eos = water_eos();
    const Vec2d G(3000.0, -5000.0); // Pa/m
    const int n = 24;
    Sim2 sim(lattice(n, at_rest, [&](const Vec2d& x) { return eos.density(2e4 + G.dot(x)); }),
             water(), bare());
    sim.evaluate_rates_with<Scheme<StressDivergence<false>>>();
    const auto& ps = sim.particles();
    int checked = 0;
    for (Index i = 0; i < ps.size(); ++i) {
        if (!interior(sim, ps.position[i], n))
            continue;
        const Vec2d expected = -G / ps.density[i];
        EXPECT_LE((sim.acceleration()[i] - expected).norm(), 1e-9 * expected.norm())
            << "particle " << i << ": " << sim.acceleration()[i].transpose() << " vs "
            << expected.transpose();
        ++checked;
    }
    EXPECT_GE(checked, 16);
    // The edge rows see a truncated quadrature: not the gradient (the test above can fail).
    Real worst = 0.0;
    for (Index i = 0; i < ps.size(); ++i)
        worst = std::max(worst, (sim.acceleration()[i] + G / ps.density[i]).norm());
    EXPECT_GT(worst, 0.1 * G.norm() / rho0);
}

// The plain-kernel symmetric form: on a uniform pressure its pair forces cancel by the lattice's
// point symmetry in the interior, and they cancel in sum over all particles (antisymmetric pairs).
TEST(TermStressDivergence, PlainFormIsAntisymmetricAndZeroOnAUniformPressure) {
    const TaitEos eos = water_eos();
    SolverSettings s = bare();
    s.mls.derivative = MlsDerivative::Kernel;
    const int n = 20;
    Sim2 sim(lattice(n, at_rest, [&](const Vec2d&) { return eos.density(1e4); }), water(), s);
    sim.evaluate_rates_with<Scheme<StressDivergence<true>>>();
    const Real scale = 1e4 / (rho0 * sim.kernel().support_radius()); // p / (rho h)
    const auto& ps = sim.particles();
    for (Index i = 0; i < ps.size(); ++i)
        if (interior(sim, ps.position[i], n))
            EXPECT_LE(sim.acceleration()[i].norm(), round_off * scale) << "particle " << i;
    const Sums sum = force_sums(sim);
    EXPECT_GT(sum.force_scale, 0.0); // the edges are pushed out
    EXPECT_LE(sum.force.norm(), round_off * sum.force_scale);
}

// Alone, the mass equation (8) on v = A x: drho_i = -rho_i tr(A), exact wherever the MLS fit
// has the linear basis (every particle of the lattice, the edges included, but for the corners
// whose fits fall back to order 0).
TEST(TermMassEquation, AloneGivesMinusRhoTimesTheDivergenceOfALinearField) {
    Mat2d A;
    A << 0.3, -0.7, 0.4, -0.1;
    Sim2 sim(lattice(16, [&](const Vec2d& x) { return Vec2d(A * x); }, uniform), water(), bare());
    sim.evaluate_rates_with<Scheme<MassEquation>>();
    const auto& ps = sim.particles();
    int checked = 0;
    for (Index i = 0; i < ps.size(); ++i) {
        if (sim.shape_functions().fallback[i])
            continue;
        EXPECT_NEAR(sim.density_rate()[i], -ps.density[i] * A.trace(), 1e-9 * rho0)
            << "particle " << i;
        ++checked;
    }
    EXPECT_GE(checked, ps.size() - 4);
}

// The density diffusion with the mass equation, at rest: on the linearised hydrostatic field
// rho = rho0 (1 + g . x / c0^2) the hydrostatic part it removes is each pair's whole jump, so
// it vanishes at every particle, the truncated edges included; with gravity left out of the
// settings the same field diffuses at the edges (the test above can fail). It moves density
// between particles only: sum_i V_i drho_i = 0 on any field (pairwise antisymmetric).
TEST(TermDeltaDiffusion, VanishesOnAHydrostaticFieldAndConservesMass) {
    const Vec2d g(0.0, -9.81);
    const auto hydrostatic = [&](const Vec2d& x) { return rho0 * (1.0 + g.dot(x) / (c0 * c0)); };
    using Diffusion = Scheme<DeltaDiffusion, MassEquation>;
    SolverSettings s = bare();
    s.density_diffusion = 0.1;
    s.gravity = Vec<3>(0.0, -9.81, 0.0);
    Sim2 sim(lattice(16, at_rest, hydrostatic), water(), s);
    sim.evaluate_rates_with<Diffusion>();
    // the scale of one pair's share: delta c0 rho0 |g| dx / c0^2
    const Real pair_scale = 0.1 * c0 * rho0 * 9.81 * dx / (c0 * c0);
    Real worst = 0.0;
    for (const Real r : sim.density_rate())
        worst = std::max(worst, std::abs(r));
    EXPECT_LE(worst, 1e-9 * pair_scale);

    SolverSettings no_g = s;
    no_g.gravity = Vec<3>::Zero();
    Sim2 without(lattice(16, at_rest, hydrostatic), water(), no_g);
    without.evaluate_rates_with<Diffusion>();
    Real edge = 0.0;
    for (const Real r : without.density_rate())
        edge = std::max(edge, std::abs(r));
    EXPECT_GT(edge, 0.1 * pair_scale);

    std::mt19937_64 rng(7);
    std::uniform_real_distribution<Real> u(-5.0, 5.0);
    Sim2 noisy(disc(0.5, 3, at_rest, [&](const Vec2d&) { return rho0 + u(rng); }), water(), s);
    noisy.evaluate_rates_with<Diffusion>();
    const auto& ps = noisy.particles();
    Real total = 0.0, scale = 0.0;
    for (Index i = 0; i < ps.size(); ++i) {
        total += ps.volume[i] * noisy.density_rate()[i];
        scale += ps.volume[i] * std::abs(noisy.density_rate()[i]);
    }
    EXPECT_GT(scale, 0.0);
    EXPECT_LE(std::abs(total), round_off * scale);
}

// Alone, the bulk viscosity q = -alpha rho c0 h div v on v = A x: the stress is -(p + q) I with
// the exact divergence tr(A) (below the rate cap), and nothing of it is deviatoric.
TEST(TermBulkViscosity, AloneAddsMinusAlphaRhoCHDivToThePressure) {
    Mat2d A;
    A << -0.4, 0.9, -0.2, -0.6;
    SolverSettings s = bare();
    s.bulk_viscosity = 0.01; // rate eta_q (sum |grad N|)^2 / rho below c0 / (cfl h): no cap
    const int n = 16;
    Sim2 sim(lattice(n, [&](const Vec2d& x) { return Vec2d(A * x); }, uniform), water(), s);
    sim.evaluate_rates_with<Scheme<BulkViscosity>>();
    const auto& ps = sim.particles();
    const Real h = s.h;
    for (Index i = 0; i < ps.size(); ++i) {
        if (sim.shape_functions().fallback[i])
            continue;
        const Real q = -0.01 * ps.density[i] * c0 * h * A.trace();
        const Mat2d expected = -(ps.pressure[i] + q) * Mat2d::Identity();
        EXPECT_LE((sim.stress()[i] - expected).norm(), 1e-9 * std::abs(q)) << "particle " << i;
    }
}

// The tension clip alone: a fluid row under tension carries no stress; one under compression
// keeps its pressure.
TEST(TermTensionClip, AloneClipsTensionOnly) {
    const TaitEos eos = water_eos();
    SolverSettings s = bare();
    s.clip_tension = true;
    Sim2 sim(lattice(8, at_rest,
                     [&](const Vec2d& x) { return eos.density(x[0] < 0.0 ? -3e3 : 3e3); }),
             water(), s);
    sim.evaluate_rates_with<Scheme<TensionClip>>();
    const auto& ps = sim.particles();
    for (Index i = 0; i < ps.size(); ++i) {
        const Real expected = ps.position[i][0] < 0.0 ? 0.0 : ps.pressure[i];
        EXPECT_NEAR(sim.stress()[i](0, 0), -expected, 1e-9 * 3e3);
        EXPECT_EQ(sim.stress()[i](0, 1), 0.0);
    }
}

// The MLS viscous stress alone on v = A x: 2 mu (D - tr(D)/3 I) added to -p I, exact at every
// particle (the linear fit reproduces A).
TEST(TermMlsViscousStress, AloneGivesTwoMuTimesTheDeviatoricStrainRate) {
    Mat2d A;
    A << 0.5, 1.2, -0.3, 0.2;
    const Real mu = 0.7;
    Sim2 sim(lattice(12, [&](const Vec2d& x) { return Vec2d(A * x); }, uniform), water(mu),
             bare());
    sim.evaluate_rates_with<Scheme<MlsViscousStress>>();
    const Mat2d D = 0.5 * (A + A.transpose());
    const Mat2d tau = 2.0 * mu * (D - (D.trace() / 3.0) * Mat2d::Identity());
    const auto& ps = sim.particles();
    for (Index i = 0; i < ps.size(); ++i) {
        if (sim.shape_functions().fallback[i])
            continue;
        const Mat2d expected = -ps.pressure[i] * Mat2d::Identity() + tau;
        EXPECT_LE((sim.stress()[i] - expected).norm(), 1e-9 * tau.norm()) << "particle " << i;
    }
}

// Monaghan's pairwise viscosity alone, on a random velocity field over a jittered disc: each
// pair force is antisymmetric and central, so linear and angular momentum are kept to
// round-off, and sum_i v_i . F_i = -sum over pairs of a positive multiple of (v_ij . x_ij)^2 < 0.
// The same with the reconstructed form (its jump is symmetric in i and j).
TEST(TermPairwiseViscosity, AloneConservesMomentaAndDissipates) {
    for (const bool reconstructed : {false, true}) {
        SolverSettings s = bare();
        s.artificial_viscosity = reconstructed ? 0.02 : 0.1;
        s.reconstructed_viscosity = reconstructed ? 0.5 : 0.0;
        Sim2 sim(disc(0.4, 11, random_velocity(5), uniform), water(), s);
        sim.evaluate_rates_with<Scheme<PairwiseViscosity>>();
        const Sums sum = force_sums(sim);
        EXPECT_GT(sum.force_scale, 0.0);
        EXPECT_LE(sum.force.norm(), round_off * sum.force_scale) << reconstructed;
        EXPECT_LE(std::abs(sum.torque), round_off * sum.torque_scale) << reconstructed;
        EXPECT_LT(sum.power, 0.0) << reconstructed;
    }
}

// Morris's viscosity alone (plain and normalised): antisymmetric pair forces (linear momentum
// kept), dissipative, and no force on a linear shear in the lattice interior (the Laplacian of
// a linear field is zero; the pair sum cancels by point symmetry).
TEST(TermMorrisViscosity, AloneConservesMomentumDissipatesAndSparesALinearShear) {
    for (const ViscousOperator op : {ViscousOperator::Morris, ViscousOperator::MorrisNormalised}) {
        SolverSettings s = bare();
        s.viscous_operator = op;
        const Real mu = 0.5;
        Sim2 sim(disc(0.4, 13, random_velocity(9), uniform), water(mu), s);
        sim.evaluate_rates_with<Scheme<MorrisViscosity>>();
        const Sums sum = force_sums(sim);
        EXPECT_GT(sum.force_scale, 0.0);
        EXPECT_LE(sum.force.norm(), round_off * sum.force_scale);
        EXPECT_LT(sum.power, 0.0);

        const int n = 20;
        const Real gamma = 2.0;
        Sim2 shear(lattice(n, [&](const Vec2d& x) { return Vec2d(gamma * x[1], 0.0); }, uniform),
                   water(mu), s);
        shear.evaluate_rates_with<Scheme<MorrisViscosity>>();
        // one pair's share: mu gamma dx / (rho h^2)
        const Real pair_scale = mu * gamma * dx / (rho0 * s.h * s.h);
        const auto& ps = shear.particles();
        for (Index i = 0; i < ps.size(); ++i)
            if (interior(shear, ps.position[i], n))
                EXPECT_LE(shear.acceleration()[i].norm(), round_off * pair_scale);
    }
}

// The shifting gradient alone: zero in a regular lattice's interior (point symmetry), zero where
// the support is truncated (the kernel sum below 0.9: no shift outwards at a free surface), and
// on a particle moved off its site it points towards its nearer neighbour, so that the shift
// -grad C moves it back.
TEST(TermShiftingGradient, AloneIsZeroOnALatticeInteriorAndRestoresAMovedParticle) {
    SolverSettings s = bare();
    s.shifting = 1.0;
    const int n = 20;
    Scene<2> sc = lattice(n, at_rest, uniform);
    const auto& x = sc.particles.position;
    Index centre = 0; // the particle nearest (dx/2, dx/2)
    for (Index i = 0; i < sc.particles.size(); ++i)
        if ((x[i] - Vec2d(0.5 * dx, 0.5 * dx)).norm() < (x[centre] - Vec2d(0.5 * dx, 0.5 * dx)).norm())
            centre = i;
    Sim2 sim(sc, water(), s);
    sim.evaluate_rates_with<Scheme<ShiftingGradient>>();
    const Real scale = 1.0 / s.h; // |grad W| V summed over a row
    const auto& ps = sim.particles();
    int edge_zero = 0;
    for (Index i = 0; i < ps.size(); ++i) {
        if (interior(sim, ps.position[i], n))
            EXPECT_LE(sim.shifting_gradient()[i].norm(), round_off * scale) << "particle " << i;
        const Real e = 0.5 * (n - 1) * dx;
        if (std::abs(ps.position[i][0]) == e || std::abs(ps.position[i][1]) == e)
            edge_zero += sim.shifting_gradient()[i] == Vec2d::Zero();
    }
    EXPECT_EQ(edge_zero, 4 * (n - 1));

    sc.particles.position[centre][0] += 0.2 * dx;
    Sim2 moved(sc, water(), s);
    moved.evaluate_rates_with<Scheme<ShiftingGradient>>();
    const Index c = [&] {
        for (Index i = 0; i < moved.particles().size(); ++i)
            if (moved.particles().id[i] == sc.particles.id[centre])
                return i;
        return Index(-1);
    }();
    ASSERT_GE(c, 0);
    const Vec2d gc = moved.shifting_gradient()[c];
    EXPECT_GT(gc[0], 0.01 * scale);
    EXPECT_LE(std::abs(gc[1]), round_off * scale);
}

// The dissipative step bound alone: no dissipative term, no bound; with the bulk viscosity its
// rate is linear in alpha (eta_q is, below the cap), so doubling alpha doubles it (to float).
TEST(TermDissipativeBound, AloneIsZeroAndScalesWithTheBulkViscosity) {
    Sim2 none(lattice(12, at_rest, uniform), water(), bare());
    none.evaluate_rates_with<Scheme<DissipativeBound<false>>>();
    for (const float r : none.dissipation_rate())
        EXPECT_EQ(r, 0.0f);

    std::vector<float> rate[2];
    for (int k = 0; k < 2; ++k) {
        SolverSettings s = bare();
        s.bulk_viscosity = 0.005 * (k + 1);
        Sim2 sim(lattice(12, at_rest, uniform), water(), s);
        sim.evaluate_rates_with<Scheme<BulkViscosity, DissipativeBound<false>>>();
        rate[k] = sim.dissipation_rate();
    }
    for (std::size_t i = 0; i < rate[0].size(); ++i) {
        EXPECT_GT(rate[0][i], 0.0f);
        EXPECT_NEAR(rate[1][i] / rate[0][i], 2.0f, 1e-6f);
    }
}
