// The pairwise artificial viscosity and its reconstructed form
// (`stabilisation.artificial_viscosity_velocity = "reconstructed"`: the velocities of a pair
// extrapolated to its midpoint with limited MLS gradients, Frontiere, Raskin & Owen 2017,
// J. Comput. Phys. 332, 160, Sec. 2.4; docs/formulation.md, "Stabilisation"):
//  - a linear velocity field feels none of it (to round-off), where the nodal form brakes it;
//  - the odd-even mode of the particle layers, which the MLS gradient does not see, feels all of
//    it: exactly the force of the nodal form;
// (That its pair forces cancel in sum and in torque and keep linear momentum over 1000 steps is
// the FreeBlob instance with reconstructed viscosity 0.5 in test_solver.cpp.)
#include "mlsph/case/case_reader.hpp"
#include "mlsph/geometry/scene.hpp"
#include "mlsph/kernels/wendland_c2.hpp"
#include "mlsph/solver/simulation.hpp"
#include "support/case_fixtures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

using namespace mlsph;

namespace {

using Sim2 = Simulation<2, WendlandC2<2>>;

// Only the pairwise viscosity acts: no gravity, no bulk viscosity, no density diffusion, and
// every particle at its rest density (zero gauge pressure).
SolverSettings av_only(Real dx, Real alpha, bool reconstructed) {
    SolverSettings s;
    s.dx = dx;
    s.h = 1.3 * dx;
    s.gravity = Vec<3>::Zero();
    s.hydrostatic_init = false;
    s.bulk_viscosity = 0.0;
    s.density_diffusion = 0.0;
    s.artificial_viscosity = reconstructed ? 0.0 : alpha;
    s.reconstructed_viscosity = reconstructed ? alpha : 0.0;
    return s;
}

std::vector<FluidMaterial> water() {
    const Real c0 = 20.0;
    return {FluidMaterial{"water", TaitEos(1000.0, 1000.0 * c0 * c0 / 7.0, 7.0), 0.0}};
}

// A disc of radius R on a lattice jittered by up to 0.15 dx, velocity v(x).
template <class Velocity>
Scene<2> disc(Real R, Real dx, unsigned seed, Velocity v) {
    Scene<2> sc;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<Real> u(-0.15, 0.15);
    const int m = static_cast<int>(std::ceil(R / dx));
    for (int i = -m; i <= m; ++i)
        for (int j = -m; j <= m; ++j) {
            const Vec2d x((i + u(rng)) * dx, (j + u(rng)) * dx);
            if (x.norm() <= R)
                sc.particles.add(x, v(x), 1000.0 * dx * dx, dx * dx, 0, ParticleKind::Fluid);
        }
    sc.fluid_counts = {sc.particles.size()};
    return sc;
}

Real max_acceleration(const Sim2& sim) {
    Real a = 0.0;
    for (const auto& ai : sim.acceleration())
        a = std::max(a, ai.norm());
    return a;
}

} // namespace

// v = A x with A neither symmetric nor traceless (compression, shear and rotation). The MLS fit
// with the linear basis reproduces it exactly at every particle, the free edge included, so
// L_i = A everywhere, the limiter is 1 and the reconstructed jump is v_ij . x_ij itself: the
// viscosity vanishes to round-off. The nodal form brakes the same field with an acceleration of
// order alpha c0 h |A| / h = alpha c0 |A| (measured 0.42 m/s2 here).
TEST(ArtificialViscosity, ReconstructedFormLeavesALinearFieldUndamped) {
    const Real dx = 0.05;
    Eigen::Matrix2d A;
    A << 0.3, 1.1, -0.4, -0.2;
    auto v = [&](const Vec2d& x) -> Vec2d { return A * x; };
    Sim2 nodal(disc(0.5, dx, 7, v), water(), av_only(dx, 0.1, false));
    Sim2 recon(disc(0.5, dx, 7, v), water(), av_only(dx, 0.1, true));
    nodal.evaluate_rates();
    recon.evaluate_rates();
    const Real a_nodal = max_acceleration(nodal), a_recon = max_acceleration(recon);
    std::printf("[ linear field ] largest acceleration: nodal %.4e, reconstructed %.4e m/s2\n",
                a_nodal, a_recon);
    EXPECT_EQ(recon.fallbacks(), 0);
    EXPECT_GT(a_nodal, 0.1 * 0.1 * 20.0 * A.norm()); // the nodal form does brake it
    // Round-off: each pair term is a difference of two O(|A| r^2) numbers, times alpha c0 / r^2
    // of the pair and about 20 pairs.
    EXPECT_LT(a_recon, 1e-10 * a_nodal);
}

// The odd-even mode u = U (-1)^k of the layers k on a periodic lattice: its symmetric MLS
// gradient is zero, so nothing is reconstructed and the reconstructed form exerts the nodal
// form's force. This is the mode that grows at the side walls of the hydrostatic tank
// (docs/validation.md) and that the viscosity exists to damp.
TEST(ArtificialViscosity, ReconstructedFormDampsTheOddEvenModeLikeTheNodalForm) {
    test::BoxCase c;
    c.name = "lattice";
    c.spacing = 0.03125;
    c.hydrostatic = false;
    c.domain = test::Box2{};
    const CaseSpec spec = c.spec();
    const Real dx = spec.spacing;
    auto make = [&](bool reconstructed) {
        auto scene = build_scene<2>(spec);
        for (Index i = 0; i < scene.particles.size(); ++i) {
            const Vec2d x = scene.particles.position[i];
            // Lattice points at (k + 1/2) dx: sin(pi y / dx) = (-1)^k; the tangential odd-even
            // mode along x (the sliding layers) plus a normal one along y.
            scene.particles.velocity[i] = Vec2d(0.01 * std::sin(std::numbers::pi * x[1] / dx),
                                                0.02 * std::sin(std::numbers::pi * x[0] / dx));
        }
        auto s = av_only(dx, 0.1, reconstructed);
        s.hydrostatic_init = false;
        return Sim2(std::move(scene), water(), s);
    };
    Sim2 nodal = make(false), recon = make(true);
    nodal.evaluate_rates();
    recon.evaluate_rates();
    const Real scale = max_acceleration(nodal);
    ASSERT_GT(scale, 0.0);
    Real worst = 0.0, damping = 0.0;
    const auto& ps = nodal.particles();
    for (Index i = 0; i < ps.size(); ++i) {
        worst = std::max(worst, (nodal.acceleration()[i] - recon.acceleration()[i]).norm());
        damping += ps.velocity[i].dot(nodal.acceleration()[i]);
    }
    std::printf("[ odd-even ] largest acceleration %.4e, largest difference %.3e\n", scale, worst);
    EXPECT_LT(damping, 0.0); // it takes energy out of the mode
    // The MLS gradient of the mode is zero only to round-off (1e-16 of U / dx), so is the part
    // reconstructed away.
    EXPECT_LT(worst, 1e-10 * scale);
}
