// The pairwise artificial viscosity and its reconstructed form
// (`stabilisation.artificial_viscosity_velocity = "reconstructed"`: the velocities of a pair
// extrapolated to its midpoint with limited MLS gradients, Frontiere, Raskin & Owen 2017,
// J. Comput. Phys. 332, 160, Sec. 2.4; docs/formulation.md, "Stabilisation"):
//  - a linear velocity field feels none of it (to round-off), where the nodal form brakes it;
//  - the odd-even mode of the particle layers, which the MLS gradient does not see, feels all of
//    it: exactly the force of the nodal form;
//  - on a free blob with a smooth random velocity field the pair forces still cancel in sum and
//    in torque (to round-off) and linear momentum is constant over 1000 steps.
#include "mlsph/case/case_reader.hpp"
#include "mlsph/geometry/scene.hpp"
#include "mlsph/kernels/wendland_c2.hpp"
#include "mlsph/solver/simulation.hpp"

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
    const std::string text = R"(
[case]
name = "lattice"
dimension = 2
[particles]
spacing = 0.03125
[[fluid]]
name = "f"
density = 1000.0
sound_speed = 20.0
hydrostatic = false
  [[fluid.region]]
  box = { min = [0.0, 0.0], max = [1.0, 1.0] }
[domain]
min = [0.0, 0.0]
max = [1.0, 1.0]
periodic = [true, true]
[time]
end = 1.0
)";
    const CaseSpec spec = parse_case(text, "lattice.toml");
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

// A free blob with a smooth random velocity field plus a rigid rotation: the reconstructed pair
// force is still central (along x_ij) and antisymmetric, so the force and torque sums vanish to
// round-off at every evaluation and linear momentum stays constant over 1000 steps (as the
// FreeBlob tests of test_solver.cpp assert for the nodal form).
TEST(ArtificialViscosity, ReconstructedFormKeepsForceAndTorqueBalance) {
    const Real dx = 0.05;
    auto v = [](const Vec2d& x) -> Vec2d {
        return Vec2d(0.3 * std::sin(2.1 * x[1] + 0.4) - 0.8 * x[1],
                     -0.2 * std::cos(1.7 * x[0]) + 0.8 * x[0]);
    };
    auto s = av_only(dx, 0.5, true);
    s.bulk_viscosity = 0.05;
    s.density_diffusion = 0.1;
    Sim2 sim(disc(0.5, dx, 3, v), water(), s);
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
        if (step % 50 != 0)
            continue;
        sim.evaluate_rates();
        Vec2d F_sum = Vec2d::Zero();
        Real torque = 0.0, f_scale = 0.0, t_scale = 0.0;
        for (Index i = 0; i < ps.size(); ++i) {
            const Vec2d F = ps.mass[i] * sim.acceleration()[i];
            F_sum += F;
            torque += ps.position[i][0] * F[1] - ps.position[i][1] * F[0];
            f_scale += F.norm();
            t_scale += ps.position[i].norm() * F.norm();
        }
        ASSERT_GT(f_scale, 0.0);
        ASSERT_LT(F_sum.norm(), 1e-12 * f_scale) << "step " << step;
        ASSERT_LT(std::abs(torque), 1e-12 * t_scale) << "step " << step;
    }
    EXPECT_LT((momentum() - P0).norm(), 1e-12 * P_scale);
}
