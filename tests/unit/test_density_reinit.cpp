// The number-density re-initialisation (Simulation::reinit_density, Hu & Adams 2006, eq. (4)):
// the lattice keeps its densities, a squeezed arrangement gains the ratio of the areas, a
// truncated support is seen as such, and a restart continues with the same bits.
#include "mlsph/io/checkpoint.hpp"
#include "mlsph/kernels/wendland_c2.hpp"
#include "support/case_fixtures.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <filesystem>

using namespace mlsph;
namespace fs = std::filesystem;

namespace {

using Sim2 = Simulation<2, WendlandC2<2>>;

// A periodic unit square filled with fluid at rest, no gravity: nothing moves, so every change
// of density is the re-initialisation's.
const test::BoxCase periodic{.name = "periodic",
                             .spacing = 0.05,
                             .zero_gravity = true,
                             .density = 1000.0,
                             .sound_speed = 20.0,
                             .hydrostatic = false,
                             .domain = test::Box2{{0.0, 0.0}, {1.0, 1.0}}};

Sim2 make_sim(const test::BoxCase& c, int interval) {
    const CaseSpec spec = c.spec();
    SolverSettings s = test::spacing_settings(spec);
    s.density_reinit_interval = interval;
    s.gravity = Vec<3>(spec.gravity[0], spec.gravity[1], spec.gravity[2]);
    return test::make_simulation<Sim2>(spec, s);
}

} // namespace

TEST(DensityReinit, TheLatticeKeepsItsDensity) {
    Sim2 sim = make_sim(periodic, 1);
    const std::vector<Real> ratio = sim.number_density_ratio();
    const auto& ps = sim.particles();
    for (Index i = 0; i < ps.size(); ++i)
        ASSERT_NEAR(ratio[static_cast<std::size_t>(i)], 1.0, 1e-12) << i;
    const std::vector<Real> rho = ps.density;
    sim.reinit_density();
    for (Index i = 0; i < ps.size(); ++i)
        ASSERT_NEAR(ps.density[i], rho[static_cast<std::size_t>(i)], 1e-12 * rho[0]) << i;
    EXPECT_EQ(sim.density_reinits(), 1);
}

// The lattice squeezed to 0.9 of its spacing along x (the particles keep their masses): away
// from the seam the squeeze leaves at x = 0.9-1, a particle's kernel sum is that of a lattice
// 0.9 dx by dx, i.e. 1 / 0.9 of the regular one up to the quadrature error of a lattice sum of
// the kernel, measured at 2.4e-3 here for Wendland C2 at h = 1.3 dx (the printed figure). The
// bound 1e-2 leaves room for it, while a re-initialisation that ignored the packing (ratio 1)
// or used the area the wrong way (0.9) would be 10 % off.
TEST(DensityReinit, ASqueezedLatticeGainsTheRatioOfTheAreas) {
    Sim2 sim = make_sim(periodic, 1);
    auto& ps = sim.particles();
    for (Index i = 0; i < ps.size(); ++i)
        ps.position[i][0] *= 0.9;
    const std::vector<Real> rho = ps.density;
    const std::vector<Real> ratio = sim.number_density_ratio();
    sim.reinit_density();
    const Real reach = 2.0 * 1.3 * 0.05; // the support radius
    Real worst = 0.0;
    int inner = 0;
    for (Index i = 0; i < ps.size(); ++i) {
        const Real x = ps.position[i][0];
        if (x < reach || x > 0.9 - reach)
            continue;
        ++inner;
        const std::size_t k = static_cast<std::size_t>(i);
        worst = std::max(worst, std::abs(ps.density[i] / rho[k] * 0.9 - 1.0));
        ASSERT_NEAR(ratio[k], ps.density[i] / rho[k], 1e-12) << i;
    }
    std::printf("[ reinit ] %d inner particles: |rho'/rho 0.9 - 1| at most %.2e\n", inner, worst);
    EXPECT_GT(inner, 100);
    EXPECT_LT(worst, 1e-2);
}

// A free surface truncates the support: the top row of a column sees only part of the lattice.
// The runner refuses the re-initialisation for such a start (cases_bad_scene/
// density_reinit_free_surface.toml); here the ratio it reads.
TEST(DensityReinit, AFreeSurfaceRowSeesATruncatedSupport) {
    const test::BoxCase column{.name = "column",
                               .spacing = 0.05,
                               .density = 1000.0,
                               .sound_speed = 20.0,
                               .region = {{0.0, 0.0}, {0.4, 0.6}},
                               .tank = test::Box2{{0.0, 0.0}, {1.0, 1.0}}};
    Sim2 sim = make_sim(column, 1);
    const std::vector<Real> ratio = sim.number_density_ratio();
    const auto& ps = sim.particles();
    Real top = 1.0, top_middle = 1.0, below_top = 1.0, bottom_left = 0.0;
    for (Index i = 0; i < ps.size(); ++i) {
        if (ps.kind[i] != ParticleKind::Fluid)
            continue;
        const Real r = ratio[static_cast<std::size_t>(i)];
        const Real x = ps.position[i][0], y = ps.position[i][1];
        const bool middle = x > 0.1 && x < 0.3; // away from the corners
        if (y > 0.6 - 0.05) {
            top = std::min(top, r);
            if (middle)
                top_middle = std::min(top_middle, r);
        } else if (y > 0.6 - 0.1 && middle) { // the second row
            below_top = std::min(below_top, r);
        }
        if (x < 0.05 && y < 0.05)
            bottom_left = r; // the corner: walls on two sides continue the lattice
    }
    std::printf("[ reinit ] of the lattice's number density: top row %.3f (%.3f at its corner), "
                "the row below %.3f\n",
                top_middle, top, below_top);
    EXPECT_LT(top, 0.8);
    EXPECT_NEAR(bottom_left, 1.0, 1e-12);
}

// A closed box filled with water (no free surface) re-initialised every 7 steps, saved at step
// 25 (between two re-initialisations), restored and continued: the same bits as the run that
// never stopped.
TEST(DensityReinit, RestoredSimulationContinuesWithTheSameBits) {
    const test::BoxCase box{.name = "box",
                            .spacing = 0.05,
                            .density = 1000.0,
                            .sound_speed = 20.0,
                            .region = {{0.0, 0.0}, {0.6, 0.6}},
                            .region_keys = "  velocity = [0.5, 0.0]\n",
                            .tank = test::Box2{{0.0, 0.0}, {0.6, 0.6}},
                            .walls_keys = "sides = [\"left\", \"right\", \"bottom\", \"top\"]\n"};
    const fs::path dir = fs::path(MLSPH_BINARY_DIR) / "test_density_reinit";
    fs::remove_all(dir);
    fs::create_directories(dir);
    omp_set_num_threads(1);
    Sim2 a = make_sim(box, 7);
    for (int k = 0; k < 25; ++k)
        a.step();
    SolverState<2> saved;
    a.save_state(saved);
    CheckpointCase h;
    h.case_text = box.toml();
    h.reason = "periodic";
    write_checkpoint<2>(dir / "box.checkpoint.h5", h, saved, OutputState{});
    for (int k = 0; k < 40; ++k)
        a.step();
    Sim2 b = make_sim(box, 7);
    b.evaluate_rates();
    b.restore_state(read_checkpoint<2>(dir / "box.checkpoint.h5").solver);
    for (int k = 0; k < 40; ++k)
        b.step();
    EXPECT_EQ(a.density_reinits(), 9); // steps 7, 14, ..., 63
    EXPECT_EQ(b.density_reinits(), 6); // 28, ..., 63 after the restore
    const auto &pa = a.particles(), &pb = b.particles();
    ASSERT_EQ(pa.size(), pb.size());
    for (Index i = 0; i < pa.size(); ++i) {
        ASSERT_EQ(pa.position[i], pb.position[i]) << i;
        ASSERT_EQ(pa.velocity[i], pb.velocity[i]) << i;
        ASSERT_EQ(pa.density[i], pb.density[i]) << i;
    }
    omp_set_num_threads(omp_get_num_procs());
}

// The same in 3D: a periodic cube filled on the lattice keeps its density (the lattice sum runs
// over the integer offsets in three dimensions).
TEST(DensityReinit, The3DLatticeKeepsItsDensity) {
    const std::string text = R"([case]
name = "cube"
dimension = 3
[particles]
spacing = 0.1
[physics]
gravity = [0.0, 0.0, 0.0]
[[fluid]]
name = "water"
density = 1000.0
sound_speed = 20.0
hydrostatic = false
  [[fluid.region]]
  box = { min = [0.0, 0.0, 0.0], max = [1.0, 1.0, 1.0] }
[domain]
min = [0.0, 0.0, 0.0]
max = [1.0, 1.0, 1.0]
periodic = [true, true, true]
[time]
end = 1.0
)";
    const CaseSpec spec = parse_case(text, "cube.toml");
    SolverSettings s = test::spacing_settings(spec);
    s.gravity = Vec<3>(0.0, 0.0, 0.0);
    s.density_reinit_interval = 1;
    Simulation<3, WendlandC2<3>> sim(build_scene<3>(spec), fluid_materials(spec), s);
    const std::vector<Real> ratio = sim.number_density_ratio();
    ASSERT_EQ(ratio.size(), 1000u);
    for (std::size_t i = 0; i < ratio.size(); ++i)
        ASSERT_NEAR(ratio[i], 1.0, 1e-12) << i;
}
