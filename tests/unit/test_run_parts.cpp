// The runner's parts that can be checked alone (src/run/): the sizes and durations it prints,
// the progress line's percentage, rate and ETA, the particle counts and the energy scale of the
// summary, and the summary text's energy figures.
#include "run/human_units.hpp"
#include "run/particle_census.hpp"
#include "run/progress_display.hpp"
#include "run/run_summary.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <string>

using namespace mlsph;
using namespace mlsph::run_detail;

TEST(RunUnits, SecondsInTheLargestUnitThatFits) {
    EXPECT_EQ(human_seconds(42.0), "42s");
    EXPECT_EQ(human_seconds(187.0), "3m07s");
    EXPECT_EQ(human_seconds(7500.0), "2h05m");
    // An ETA not known yet (no simulated time so far) is -1; a NaN or an infinity is no time.
    EXPECT_EQ(human_seconds(-1.0), "?");
    EXPECT_EQ(human_seconds(std::numeric_limits<double>::quiet_NaN()), "?");
    EXPECT_EQ(human_seconds(std::numeric_limits<double>::infinity()), "?");
}

TEST(RunUnits, BytesInBinaryUnits) {
    EXPECT_EQ(human_bytes(512.0), "512.0 B");
    EXPECT_EQ(human_bytes(1536.0), "1.5 KiB");
    EXPECT_EQ(human_bytes(3.0 * 1024 * 1024 * 1024), "3.0 GiB");
    EXPECT_EQ(human_bytes(2048.0 * 1024 * 1024 * 1024 * 1024), "2048.0 TiB"); // no unit past TiB
}

namespace {

ProgressFigures quarter_done() {
    ProgressFigures f;
    f.time = 0.25;
    f.end_time = 1.0;
    f.steps = 50;
    f.dt = 1e-3;
    f.particles = 1000.0;
    f.wall = 10.0;
    return f;
}

} // namespace

TEST(ProgressLine, EtaFromTheRateInSimulatedTime) {
    // A quarter of the simulated time in 10 s: three quarters left take 30 s.
    const std::string line = progress_line(quarter_done(), false);
    EXPECT_EQ(line, "  t 0.2500 s (25.0%)  step 50  dt 1.00e-03  5e+03 particle-steps/s  "
                    "ETA 30s\n");
    ProgressFigures start = quarter_done();
    start.time = 0.0;
    EXPECT_NE(progress_line(start, false).find("ETA ?"), std::string::npos);
}

TEST(ProgressLine, BarFillsWithTheFractionAndStopsAtTheEnd) {
    const std::string bar = progress_line(quarter_done(), true);
    // 30 cells, a quarter of them (7.5, rounded down) filled.
    EXPECT_EQ(bar.substr(0, 34), "\r[" + std::string(7, '#') + std::string(23, '.') + "] ");
    EXPECT_EQ(bar.find('\n'), std::string::npos); // rewritten in place
    ProgressFigures past = quarter_done();
    past.time = 1.5; // a last step that went past the end: still 100 %
    const std::string full = progress_line(past, true);
    EXPECT_EQ(full.substr(0, 40), "\r[" + std::string(30, '#') + "] 100.0%");
    EXPECT_NE(full.find("ETA 0s"), std::string::npos);
}

TEST(ProgressLine, EscapedParticlesOnlyWhenThereAreSome) {
    ProgressFigures f = quarter_done();
    EXPECT_EQ(progress_line(f, false).find("escaped"), std::string::npos);
    f.escaped = 3;
    EXPECT_NE(progress_line(f, false).find("ETA 30s  escaped 3\n"), std::string::npos);
}

namespace {

ParticleSet<2> two_fluid_one_wall() {
    ParticleSet<2> ps;
    ps.add(Vec2d(0.5, 0.0), Vec2d::Zero(), 3.0, 1.0, 0, ParticleKind::Fluid);
    ps.add(Vec2d(0.5, 2.0), Vec2d::Zero(), 3.0, 1.0, 0, ParticleKind::Fluid);
    ps.add(Vec2d(0.5, -5.0), Vec2d::Zero(), 100.0, 1.0, -1, ParticleKind::Wall);
    return ps;
}

} // namespace

TEST(ParticleCensus, PotentialEnergyAboveTheLowestFluidParticle) {
    const ParticleSet<2> ps = two_fluid_one_wall();
    // m g h of the upper particle, 2 m above the lower one; the wall particle does not count.
    EXPECT_DOUBLE_EQ(potential_energy_scale(ps, {0.0, -9.81, 0.0}), 3.0 * 9.81 * 2.0);
    // Gravity along x: both particles at the same height.
    EXPECT_DOUBLE_EQ(potential_energy_scale(ps, {-9.81, 0.0, 0.0}), 0.0);
    EXPECT_DOUBLE_EQ(potential_energy_scale(ps, {0.0, 0.0, 0.0}), 0.0);
}

TEST(ParticleCensus, EscapedAreFluidOutsideTheTank) {
    ParticleSet<2> ps = two_fluid_one_wall();
    RegionSpec tank;
    tank.box_min = {0.0, 0.0, 0.0};
    tank.box_max = {1.0, 1.0, 0.0};
    EXPECT_EQ(count_escaped(ps, std::optional<RegionSpec>(tank)), 1); // the one at y = 2
    EXPECT_EQ(count_escaped(ps, std::optional<RegionSpec>()), 0);     // no tank, no escape
}

TEST(ParticleCensus, LostAreNonFiniteOrInsideAWall) {
    ParticleSet<2> ps = two_fluid_one_wall();
    WallGeometry<2> walls;
    walls.add_box(Box<2>{Vec2d(0.0, 1.5), Vec2d(1.0, 3.0)}); // holds the upper fluid particle
    EXPECT_EQ(count_lost(ps, walls), 1);
    EXPECT_EQ(count_lost(ps, WallGeometry<2>()), 0);
    ps.position[0] = Vec2d(std::numeric_limits<double>::quiet_NaN(), 0.0);
    EXPECT_EQ(count_lost(ps, WallGeometry<2>()), 1);
}

namespace {

std::string summary_text(const RunSummary& s, std::string* err_text = nullptr) {
    CaseSpec spec;
    spec.fluids.resize(1);
    spec.fluids[0].name = "water";
    std::ostringstream out, err;
    print_summary(out, err, spec, s);
    if (err_text)
        *err_text = err.str();
    return out.str();
}

} // namespace

TEST(SummaryText, EnergyFiguresOverThePotentialEnergyScale) {
    RunSummary s;
    s.mass_change = {0.0};
    s.volume_change = {0.0};
    s.energy_start = 10.0;
    s.energy_end = 12.0;
    s.energy_scale = 4.0;
    s.energy_work = {{"viscous", 0.0}, {"shifting", -2.0}};
    s.energy_residual = 1.0;
    const std::string t = summary_text(s);
    EXPECT_NE(t.find("energy change +5.000e-01 of the potential energy"), std::string::npos) << t;
    // Only the terms that did work, each over the scale.
    EXPECT_NE(t.find("energy budget, work of:  shifting -5.000e-01\n"), std::string::npos) << t;
    EXPECT_NE(t.find("energy residual +2.500e-01 of the potential energy"), std::string::npos);
    EXPECT_EQ(t.find("density re-initialisations"), std::string::npos);
    s.energy_work = {{"viscous", 0.0}};
    s.density_reinits = 7;
    const std::string none = summary_text(s);
    EXPECT_NE(none.find("energy budget, work of:  (none)\n"), std::string::npos) << none;
    EXPECT_NE(none.find("  density re-initialisations 7\n"), std::string::npos) << none;
}

TEST(SummaryText, WithoutAScaleTheEnergyChangeIsZeroAndTheBudgetInJoules) {
    RunSummary s;
    s.energy_start = 10.0;
    s.energy_end = 12.0;
    s.energy_work = {{"viscous", -2.0}};
    const std::string t = summary_text(s);
    EXPECT_NE(t.find("energy change +0.000e+00"), std::string::npos) << t;
    EXPECT_NE(t.find("work of:  viscous -2.000e+00"), std::string::npos) << t;
}

TEST(SummaryText, AnInterruptedRunSaysHowToContinue) {
    RunSummary s;
    s.exit_code = exit_interrupted;
    s.steps = 12;
    s.simulated_time = 0.5;
    s.checkpoint = "out/case.checkpoint.h5";
    std::string err;
    summary_text(s, &err);
    EXPECT_EQ(err,
              "mlsph-run: interrupted at t = 0.5 s, step 12; checkpoint out/case.checkpoint.h5; "
              "continue with: mlsph-run --restart out/case.checkpoint.h5\n");
}
