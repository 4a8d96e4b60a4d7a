// Features the validation cases need (docs/case-files.md, docs/validation.md):
//  - analytic initial fields per fluid region (velocity, pressure, inside; muParser): read, and
//    evaluated at each particle by the scene builder; the density follows the pressure through
//    the EOS and the mass follows the density (V stays the lattice volume);
//  - the perturbed lattice: bounded, deterministic, wrapped into a periodic box;
//  - a periodic domain in the solver: the MLS divergence of a periodic field is as accurate at
//    the seam as inside (a missing periodic image would make the seam stencil one-sided);
//  - no-slip walls: a uniform stream along a wall is dragged in the first fluid layer, while a
//    free-slip wall leaves it exactly uniform;
//  - segment probes (a pressure sensor's face) are read, with names unique over all probes.
#include "mlsph/case/case_error.hpp"
#include "mlsph/kernels/wendland_c2.hpp"
#include "support/case_fixtures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

using namespace mlsph;

namespace {

constexpr double pi = std::numbers::pi;

const std::string drop_case = R"toml(
[case]
name = "drop"
dimension = 2
[particles]
spacing = 0.05
[physics]
gravity = [0, 0]
[[fluid]]
name = "drop"
density = 1.0
sound_speed = 1400.0
hydrostatic = false
  [[fluid.region]]
  box = { min = [-1, -1], max = [1, 1] }
  inside = "x^2 + y^2 < 1"
  velocity = ["-100 * x", 100]
  pressure = "0.5 * 100^2 * (1 - x^2 - y^2)"
[time]
end = 1
)toml";

// A 1 m x 1 m periodic box of a viscous fluid with u = sin(2 pi x), on a lattice jittered by
// `jitter` dx.
std::string periodic_case(double jitter) {
    return test::BoxCase{.name = "tg",
                         .spacing = 0.05,
                         .jitter = jitter,
                         .zero_gravity = true,
                         .fluid = "f",
                         .density = 1.0,
                         .viscosity = 0.01,
                         .sound_speed = 10.0,
                         .hydrostatic = false,
                         .region_keys = "  velocity = [\"sin(2*_pi*x)\", \"0\"]\n",
                         .domain = test::Box2{{0.0, 0.0}, {1.0, 1.0}}}
        .toml();
}

using Sim2 = Simulation<2, WendlandC2<2>>;

Sim2 make_sim(const CaseSpec& spec) {
    SolverSettings s = test::spacing_settings(spec);
    s.gravity = Vec<3>(spec.gravity[0], spec.gravity[1], 0.0);
    s.wall_condition = spec.walls.condition;
    s.hydrostatic_init = false;
    return test::make_simulation<Sim2>(spec, s);
}

} // namespace

TEST(InitialFields, ReaderKeepsTheExpressions) {
    const CaseSpec spec = parse_case(drop_case, "drop.toml");
    const RegionSpec& r = spec.fluids[0].regions[0];
    EXPECT_EQ(r.inside, "x^2 + y^2 < 1");
    ASSERT_EQ(r.velocity.size(), 2u);
    EXPECT_EQ(r.velocity[0], "-100 * x");
    EXPECT_EQ(r.velocity[1], "100"); // a plain number is kept as its text
    EXPECT_EQ(r.pressure, "0.5 * 100^2 * (1 - x^2 - y^2)");
    EXPECT_EQ(r.velocity_where.key, "fluid[0].region[0].velocity");
    EXPECT_EQ(r.pressure_where.line, 18);
}

TEST(InitialFields, BadExpressionsNameTheKeyAndLine) {
    std::string bad = drop_case;
    bad.replace(bad.find("\"-100 * x\""), 10, "\"-100 * w\"");
    try {
        (void)parse_case(bad, "drop.toml");
        FAIL() << "no error";
    } catch (const CaseError& e) {
        ASSERT_EQ(e.diagnostics().size(), 1u);
        const Diagnostic& d = e.diagnostics()[0];
        EXPECT_EQ(d.key, "fluid[0].region[0].velocity[0]");
        EXPECT_EQ(d.line, 17);
        EXPECT_NE(d.message.find("invalid expression"), std::string::npos) << d.message;
    }
}

TEST(InitialFields, SceneEvaluatesVelocityPressureAndInside) {
    const CaseSpec spec = parse_case(drop_case, "drop.toml");
    const auto sc = build_scene<2>(spec);
    const auto& ps = sc.particles;
    const double dx = spec.spacing, V = dx * dx;
    // The disc cut from the box: the lattice count is the area over dx^2 up to the rim cells.
    const double n_disc = pi / V, rim = 2 * pi / dx;
    EXPECT_NEAR(static_cast<double>(ps.size()), n_disc, rim);
    const TaitEos eos(1.0, spec.fluids[0].eos.bulk_modulus, 7.0);
    for (Index i = 0; i < ps.size(); ++i) {
        const auto& x = ps.position[i];
        ASSERT_LT(x.squaredNorm(), 1.0);
        EXPECT_DOUBLE_EQ(ps.velocity[i][0], -100 * x[0]);
        EXPECT_DOUBLE_EQ(ps.velocity[i][1], 100);
        const double p = 0.5 * 1e4 * (1 - x.squaredNorm());
        EXPECT_NEAR(ps.density[i], eos.density(p), 1e-14);
        EXPECT_GT(ps.density[i], 1.0); // compressed where p > 0
        EXPECT_NEAR(ps.mass[i], ps.density[i] * V, 1e-15);
        EXPECT_DOUBLE_EQ(ps.volume[i], V);
    }
}

TEST(InitialFields, PerturbedLatticeIsBoundedDeterministicAndWrapped) {
    const CaseSpec plain = parse_case(periodic_case(0.0), "tg.toml");
    const CaseSpec pert = parse_case(periodic_case(0.3), "tg.toml");
    const auto a = build_scene<2>(plain), b = build_scene<2>(pert), c = build_scene<2>(pert);
    ASSERT_EQ(a.particles.size(), 400);
    ASSERT_EQ(b.particles.size(), a.particles.size());
    double largest = 0.0;
    for (Index i = 0; i < a.particles.size(); ++i) {
        const Vec2d d = b.domain.displacement(b.particles.position[i], a.particles.position[i]);
        largest = std::max(largest, d.cwiseAbs().maxCoeff());
        EXPECT_EQ(b.particles.position[i], c.particles.position[i]); // same seed, same particles
        for (int k = 0; k < 2; ++k) {
            EXPECT_GE(b.particles.position[i][k], 0.0);
            EXPECT_LT(b.particles.position[i][k], 1.0);
        }
        // The field is evaluated where the particle is, not at its lattice point (0.1 apart at
        // 0.3 dx); muParser's _pi and bytecode differ from std::numbers::pi by ~1e-12 here.
        EXPECT_NEAR(b.particles.velocity[i][0], std::sin(2 * pi * b.particles.position[i][0]),
                    1e-9);
    }
    EXPECT_LE(largest, 0.3 * plain.spacing * (1 + 1e-12));
    EXPECT_GT(largest, 0.2 * plain.spacing); // 800 draws in [-0.3, 0.3) dx do reach past 0.2 dx
}

TEST(PeriodicDomain, MlsDivergenceIsAsAccurateAtTheSeamAsInside) {
    Sim2 sim = make_sim(parse_case(periodic_case(0.0), "tg.toml"));
    sim.evaluate_rates();
    std::vector<Real> div, vort, shear;
    sim.velocity_gradient_invariants(div, vort, shear);
    const auto& ps = sim.particles();
    const double dx = 0.05;
    double err_seam = 0.0, err_inside = 0.0;
    for (Index i = 0; i < ps.size(); ++i) {
        const double x = ps.position[i][0];
        const double e = std::abs(div[i] - 2 * pi * std::cos(2 * pi * x)) / (2 * pi);
        const bool seam = x < dx || x > 1 - dx;
        (seam ? err_seam : err_inside) = std::max(seam ? err_seam : err_inside, e);
    }
    std::printf("[ periodic ] divergence error: seam %.3e, inside %.3e (of 2 pi)\n", err_seam,
                err_inside);
    // Second-order MLS on a symmetric lattice: (k h)^2 / 6 with k = 2 pi, h = 0.065 is 2.8 %.
    EXPECT_LT(err_inside, 0.03);
    // The same stencil across the seam: equal to round-off, not merely small.
    EXPECT_NEAR(err_seam, err_inside, 1e-9);
}

TEST(NoSlipWalls, DragTheFirstLayerWhereFreeSlipLeavesAUniformStream) {
    // A stream along the bottom wall of a channel, periodic along it.
    auto channel_case = [](const std::string& condition) {
        return test::BoxCase{.name = "channel",
                             .spacing = 0.05,
                             .zero_gravity = true,
                             .fluid = "f",
                             .density = 1000.0,
                             .viscosity = 1.0,
                             .sound_speed = 10.0,
                             .hydrostatic = false,
                             .fluid_keys = "initial_velocity = [1.0, 0.0]\n",
                             .region = {{0.0, 0.0}, {1.0, 0.5}},
                             .tank = test::Box2{{0.0, 0.0}, {1.0, 0.5}},
                             .walls_keys =
                                 "sides = [\"bottom\"]\ncondition = \"" + condition + "\"\n",
                             .domain = test::Box2{{0.0, -1.0}, {1.0, 1.0}},
                             .periodic = {true, false}}
            .toml();
    };
    auto first_layer_speed = [&](const std::string& condition) {
        Sim2 sim = make_sim(parse_case(channel_case(condition), "channel.toml"));
        sim.evaluate_rates();
        const auto& ps = sim.particles();
        double lo = 1e9, hi = -1e9;
        for (Index i = 0; i < ps.size(); ++i)
            if (ps.kind[i] == ParticleKind::Fluid && ps.position[i][1] < 0.05) {
                lo = std::min(lo, sim.particle_velocity()[i][0]);
                hi = std::max(hi, sim.particle_velocity()[i][0]);
            }
        return std::pair{lo, hi};
    };
    const auto [fs_lo, fs_hi] = first_layer_speed("free_slip");
    EXPECT_NEAR(fs_lo, 1.0, 1e-12); // mirrored normal component only: the stream is untouched
    EXPECT_NEAR(fs_hi, 1.0, 1e-12);
    const auto [ns_lo, ns_hi] = first_layer_speed("no_slip");
    // The mirrored wall velocity -v makes the interpolated velocity vanish at the wall surface,
    // half a spacing below the first layer: that layer moves clearly slower than the stream.
    EXPECT_LT(ns_hi, 0.9);
    EXPECT_GT(ns_lo, 0.0);
    EXPECT_NEAR(ns_hi - ns_lo, 0.0, 1e-9); // uniform along the periodic direction
}

TEST(SegmentProbe, IsReadWithItsEnds) {
    std::string text = drop_case + R"toml(
[[probe.segment]]
name = "P1"
start = [1.0, 0.1]
end = [1.0, 0.2]
)toml";
    const CaseSpec spec = parse_case(text, "drop.toml");
    ASSERT_EQ(spec.segment_probes.size(), 1u);
    EXPECT_EQ(spec.segment_probes[0].name, "P1");
    EXPECT_EQ(spec.segment_probes[0].start[1], 0.1);
    EXPECT_EQ(spec.segment_probes[0].end[1], 0.2);
    // Probe names are unique over every kind of probe.
    text += "\n[[probe.point]]\nname = \"P1\"\nposition = [0, 0]\n";
    EXPECT_THROW((void)parse_case(text, "drop.toml"), CaseError);
}
