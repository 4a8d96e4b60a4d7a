// The load the fluid puts on the walls (Simulation::wall_load) and the wall-force sensor face
// built on it (wall_face_pressure, [[probe.segment]] method = "wall_force"):
//  - the loads on all wall particles are minus the stress term's force on the fluid, to
//    round-off, on a jittered lattice (the identity that makes it the momentum balance's force);
//  - a face on the floor and one on a side wall of a tank at rest read the hydrostatic pressure;
//  - a face must lie along a wall.
#include "mlsph/kernels/wendland_c2.hpp"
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

TEST(WallLoad, IsMinusTheStressForceOnTheFluid) {
    // At rest (v = 0) the pairwise viscosity, the bulk viscosity and the push-out do nothing, so
    // m_i (a_i - g) is the stress term of (9) alone; jittered, so that nothing cancels by symmetry.
    const CaseSpec spec = tank_case(0.2);
    Sim2 sim = test::make_simulation<Sim2>(spec, test::spacing_settings(spec));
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
