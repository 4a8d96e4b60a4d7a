// The load the fluid puts on the walls (Simulation::wall_load) and the wall-force sensor face
// built on it (wall_face_pressure, [[probe.segment]] method = "wall_force"):
//  - the loads on all wall particles are minus the stress term's force on the fluid, to
//    round-off, on a jittered lattice (the identity that makes it the momentum balance's force);
//  - a face on the floor and one on a side wall of a tank at rest read the hydrostatic pressure;
//  - a face must lie along a wall;
//  and the Shepard point probe beside them (shepard_probe, the default [[probe.segment]] method):
//  - it covers about the whole support in the bulk and half of it on a wall face, where the
//    coverage floor leaves its reading alone;
//  - a lone particle at the edge of a probe's support reads its pressure at its weight's share
//    of the floor, not at full weight;
//  - across a periodic boundary it sees the nearest image.
#include "mlsph/kernels/wendland_c2.hpp"
#include "mlsph/solver/shepard_probe.hpp"
#include "mlsph/solver/wall_load.hpp"
#include "support/case_fixtures.hpp"

#include <gtest/gtest.h>

using namespace mlsph;

namespace {

using Sim2 = Simulation<2, WendlandC2<2>>;

// Water 0.5 m deep in a 1 m x 1 m tank, at rest with the hydrostatic start.
CaseSpec tank_case(double jitter) {
    return test::BoxCase{.name = "tank",
                         .spacing = 0.025,
                         .jitter = jitter,
                         .density = 1000.0,
                         .sound_speed = 22.1, // 10 sqrt(g H)
                         .region = {{0.0, 0.0}, {1.0, 0.5}},
                         .tank = test::Box2{{0.0, 0.0}, {1.0, 1.0}}}
        .spec();
}

} // namespace

class WallLoadOf : public ::testing::TestWithParam<MlsDerivative> {};

TEST_P(WallLoadOf, IsMinusTheStressForceOnTheFluid) {
    // At rest (v = 0) the pairwise viscosity, the bulk viscosity and the push-out do nothing, so
    // m_i (a_i - g) is the stress term of (9) alone; jittered, so that nothing cancels by symmetry.
    // With the plain-kernel baseline the stress term is its symmetric pair form.
    const CaseSpec spec = tank_case(0.2);
    auto settings = test::spacing_settings(spec);
    settings.mls.derivative = GetParam();
    Sim2 sim = test::make_simulation<Sim2>(spec, settings);
    sim.evaluate_rates();
    const auto& ps = sim.particles();
    const Vec<2> g(0.0, -9.81);
    Vec<2> on_fluid = Vec<2>::Zero(), on_walls = Vec<2>::Zero();
    Real weight = 0.0;
    for (Index i = 0; i < ps.size(); ++i) {
        if (ps.kind[i] == ParticleKind::Fluid) {
            on_fluid += ps.mass[i] * (sim.acceleration()[i] - g);
            weight += ps.mass[i] * g.norm();
        } else
            on_walls += sim.wall_load(i);
    }
    // The fluid is (nearly) held up by the walls ...
    EXPECT_NEAR(on_fluid[1] / weight, 1.0, 0.05);
    // ... and the walls' loads are exactly the reaction: only the summation order differs.
    EXPECT_LT((on_fluid + on_walls).norm(), 1e-11 * weight);
}

INSTANTIATE_TEST_SUITE_P(MlsAndPlainKernel, WallLoadOf,
                         ::testing::Values(MlsDerivative::Full, MlsDerivative::Kernel));

TEST(WallLoad, FacesOfATankAtRestReadTheHydrostaticPressure) {
    const CaseSpec spec = tank_case(0.0);
    Sim2 sim = test::make_simulation<Sim2>(spec, test::spacing_settings(spec));
    sim.evaluate_rates();
    const Real rho_g = 1000.0 * 9.81, H = 0.5;
    // The floor's middle half, and a face on the left wall 0.1 to 0.2 m up.
    const Real floor = wall_face_pressure(sim, Vec<2>(0.25, 0.0), Vec<2>(0.75, 0.0));
    const Real side = wall_face_pressure(sim, Vec<2>(0.0, 0.1), Vec<2>(0.0, 0.2));
    // Measured 3.6e-4 (floor) and 8e-5 (side). The pressure of the first fluid layer, at dx/2
    // above the surface, would be 2.5 % low on the floor (dx / 2H): 2e-3 says the load is the
    // pressure at the wall surface, as the hydrostatic balance of (9) at the walls makes it.
    EXPECT_NEAR(floor / (rho_g * H), 1.0, 2e-3);
    EXPECT_NEAR(side / (rho_g * (H - 0.15)), 1.0, 2e-3);
}

TEST(WallLoad, AFaceMustLieAlongAWall) {
    const CaseSpec spec = tank_case(0.0);
    Sim2 sim = test::make_simulation<Sim2>(spec, test::spacing_settings(spec));
    EXPECT_TRUE(wall_face_along_wall(sim, Vec<2>(0.0, 0.1), Vec<2>(0.0, 0.2)));
    EXPECT_FALSE(wall_face_along_wall(sim, Vec<2>(0.5, 0.1), Vec<2>(0.5, 0.2))); // in the fluid
    EXPECT_FALSE(wall_face_along_wall(sim, Vec<2>(0.0, 0.1), Vec<2>(0.1, 0.2))); // slanted
}

TEST(ShepardProbe, CoversTheSupportInTheBulkAndHalfOfItOnAWallFace) {
    const CaseSpec spec = tank_case(0.0);
    Sim2 sim = test::make_simulation<Sim2>(spec, test::spacing_settings(spec));
    sim.evaluate_rates();
    const auto& ps = sim.particles();
    const Real dx = sim.settings().dx;
    // The kernel's partition of unity on the lattice: the sum of W dx^2 is 1 up to the lattice
    // error of the quadrature (0.993 in the bulk, 0.497 to 0.499 on the face at h = 1.3 dx).
    const auto bulk = shepard_probe(ps, sim.kernel(), sim.domain(), Vec<2>(0.5, 0.25), dx);
    EXPECT_NEAR(bulk.coverage, 1.0, 0.02);
    for (Real y = 0.1; y <= 0.2 + 1e-12; y += 0.5 * dx) {
        const auto face = shepard_probe(ps, sim.kernel(), sim.domain(), Vec<2>(0.0, y), dx);
        EXPECT_NEAR(face.coverage, 0.5, 0.03) << "y = " << y;
        // Above the floor the reading is the plain Shepard average.
        Real sw = 0, sp = 0;
        for (Index i = 0; i < ps.size(); ++i) {
            const Real r = (ps.position[i] - Vec<2>(0.0, y)).norm();
            if (ps.kind[i] == ParticleKind::Fluid && r < sim.kernel().support_radius()) {
                sw += sim.kernel().value(r);
                sp += sim.kernel().value(r) * ps.pressure[i];
            }
        }
        EXPECT_EQ(face.pressure, sp / sw) << "y = " << y;
    }
}

TEST(ShepardProbe, ALoneParticleReadsItsShareOfTheFloorNotItsFullPressure) {
    const Real dx = 0.01;
    const WendlandC2<2> W(1.3 * dx);
    ParticleSet<2> ps;
    // A droplet at 1.5 dx from the probe point, at 5 kPa and moving up the wall; a wall particle
    // closer to the point, at a higher pressure, which the probe must not see.
    const Index drop =
        ps.add(Vec<2>(-1.5 * dx, 0.0), Vec<2>(0.0, 2.0), 0.1, 1e-4, 0, ParticleKind::Fluid);
    ps.pressure[drop] = 5000.0;
    const Index wall =
        ps.add(Vec<2>(0.5 * dx, 0.0), Vec<2>::Zero(), 0.1, 1e-4, 0, ParticleKind::Wall);
    ps.pressure[wall] = 9000.0;
    const auto s = shepard_probe(ps, W, Domain<2>{}, Vec<2>(0.0, 0.0), dx);
    const Real share = W.value(1.5 * dx) * dx * dx;
    ASSERT_LT(share, kProbeCoverageFloor); // the case the floor is for
    EXPECT_DOUBLE_EQ(s.coverage, share);
    EXPECT_DOUBLE_EQ(s.pressure, 5000.0 * share / kProbeCoverageFloor);
    EXPECT_DOUBLE_EQ(s.velocity[1], 2.0); // the velocity is the fluid's where there is fluid
    // Out of reach: a dry probe reads 0.
    const auto dry =
        shepard_probe(ps, W, Domain<2>{}, Vec<2>(-1.5 * dx - W.support_radius(), 0.0), dx);
    EXPECT_EQ(dry.pressure, 0.0);
    EXPECT_EQ(dry.coverage, 0.0);
}

TEST(ShepardProbe, SeesTheNearestImageAcrossAPeriodicBoundary) {
    const Real dx = 0.01;
    const WendlandC2<2> W(1.3 * dx);
    ParticleSet<2> ps;
    const Index i = ps.add(Vec<2>(0.995, 0.5), Vec<2>::Zero(), 0.1, 1e-4, 0, ParticleKind::Fluid);
    ps.pressure[i] = 700.0;
    Domain<2> periodic;
    periodic.box = Box<2>{Vec<2>(0.0, 0.0), Vec<2>(1.0, 1.0)};
    periodic.periodic = {true, false};
    // 0.01 from the particle through the boundary at x = 0 (1, not 0.99, away in open space).
    const auto across = shepard_probe(ps, W, periodic, Vec<2>(0.005, 0.5), dx);
    EXPECT_NEAR(across.coverage, W.value(0.01) * dx * dx, 1e-12); // the image distance rounds
    EXPECT_EQ(shepard_probe(ps, W, Domain<2>{}, Vec<2>(0.005, 0.5), dx).coverage, 0.0);
}
