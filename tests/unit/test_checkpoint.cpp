// Checkpoints: the file keeps every value exactly, and a Simulation restored from it continues
// with the same bits as one that never stopped (the whole-program version with output files is
// tests/cases/check_restart.py).
#include "mlsph/io/checkpoint.hpp"
#include "mlsph/kernels/wendland_c2.hpp"
#include "support/case_fixtures.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <filesystem>
#include <fstream>
#include <limits>

using namespace mlsph;
namespace fs = std::filesystem;

namespace {

using Sim2 = Simulation<2, WendlandC2<2>>;

const std::string tank_case = test::water_column.toml();

Sim2 make_sim(TimeIntegrator integrator = TimeIntegrator::Midpoint) {
    const CaseSpec spec = parse_case(tank_case, "tank.toml");
    SolverSettings s = test::spacing_settings(spec);
    s.reorder_interval = 2; // sorts often, so the sort schedule matters
    s.integrator = integrator;
    return test::make_simulation<Sim2>(spec, s);
}

fs::path temp_dir(const std::string& name) {
    const fs::path d = fs::path(MLSPH_BINARY_DIR) / "test_checkpoint" / name;
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

template <int Dim>
void expect_same(const ParticleSet<Dim>& a, const ParticleSet<Dim>& b) {
    ASSERT_EQ(a.size(), b.size());
    for (Index i = 0; i < a.size(); ++i) {
        ASSERT_EQ(a.id[i], b.id[i]) << i;
        ASSERT_EQ(a.kind[i], b.kind[i]) << i;
        ASSERT_EQ(a.fluid[i], b.fluid[i]) << i;
        for (int d = 0; d < Dim; ++d) {
            ASSERT_EQ(a.position[i][d], b.position[i][d]) << i;
            ASSERT_EQ(a.velocity[i][d], b.velocity[i][d]) << i;
        }
        ASSERT_EQ(a.density[i], b.density[i]) << i;
        ASSERT_EQ(a.mass[i], b.mass[i]) << i;
        ASSERT_EQ(a.volume[i], b.volume[i]) << i;
        ASSERT_EQ(a.pressure[i], b.pressure[i]) << i;
    }
}

} // namespace

// With either integrator: PEC carries the last midpoint's rates into the next step, and the
// checkpoint keeps them (with the midpoint rule it has none to keep).
class CheckpointContinue : public ::testing::TestWithParam<TimeIntegrator> {};

TEST_P(CheckpointContinue, RestoredSimulationContinuesWithTheSameBits) {
    const TimeIntegrator scheme = GetParam();
    const fs::path dir =
        temp_dir(scheme == TimeIntegrator::Pec ? "continue_pec" : "continue_midpoint");
    omp_set_num_threads(1); // the bits do not depend on it; a loaded machine runs faster so
    Sim2 a = make_sim(scheme);
    for (int k = 0; k < 25; ++k)
        a.step();
    SolverState<2> saved;
    a.save_state(saved);
    EXPECT_EQ(saved.carried.has_value(), scheme == TimeIntegrator::Pec);
    CheckpointCase h;
    h.case_text = tank_case;
    h.reason = "periodic";
    write_checkpoint<2>(dir / "tank.checkpoint.h5", h, saved, OutputState{});
    for (int k = 0; k < 40; ++k)
        a.step();

    Sim2 b = make_sim(scheme);
    b.evaluate_rates(); // as the case runner does before restoring: it must not matter
    b.restore_state(read_checkpoint<2>(dir / "tank.checkpoint.h5").solver);
    for (int k = 0; k < 40; ++k)
        b.step();
    expect_same(a.particles(), b.particles());
    EXPECT_GT(a.neighbour_builds(), saved.neighbour_builds + 2); // rebuilds (and sorts) happened
    EXPECT_EQ(a.neighbour_builds(), b.neighbour_builds());
    EXPECT_EQ(a.rate_evaluations(), b.rate_evaluations());
    EXPECT_EQ(a.wall_corrections(), b.wall_corrections());
    EXPECT_EQ(a.fallback_total(), b.fallback_total());
    EXPECT_EQ(a.rejected_steps(), b.rejected_steps());
    EXPECT_EQ(a.min_dt_seen(), b.min_dt_seen());
    EXPECT_EQ(a.time(), b.time());
    EXPECT_EQ(a.steps(), b.steps());
    omp_set_num_threads(omp_get_num_procs());
}

INSTANTIATE_TEST_SUITE_P(Integrators, CheckpointContinue,
                         ::testing::Values(TimeIntegrator::Midpoint, TimeIntegrator::Pec),
                         [](const auto& info) {
                             return info.param == TimeIntegrator::Pec ? "pec" : "midpoint";
                         });

TEST(Checkpoint, FileKeepsEveryValueExactly) {
    const fs::path dir = temp_dir("roundtrip");
    Sim2 a = make_sim();
    for (int k = 0; k < 5; ++k)
        a.step();
    SolverState<2> s;
    a.save_state(s);
    s.particles.pressure[3] = -0.0;
    s.particles.velocity[7][1] = std::numeric_limits<double>::denorm_min();
    s.min_dt_seen = std::numeric_limits<double>::infinity();
    CheckpointCase h;
    h.case_text = tank_case + "# naïve ünïcode\n";
    h.case_source = "cases/tank.toml";
    h.overrides = {"time.end=2", "case.description=a = b, c"};
    h.reason = "signal";
    OutputState o;
    o.frame_times = {0.0, 0.05, 0.1};
    o.next_frame = 0.15;
    o.next_csv = 0.105;
    o.last_frame_time = 0.1;
    o.csv_rows = 21;
    o.csv_bytes = 4321;
    o.energy_start = -12.5;
    o.energy_max = 3.25;
    o.energy_scale = 7.0;
    o.min_wall_distance = 0.0125;
    o.mass0 = {240.0};
    o.volume0 = {0.24};
    const fs::path path = dir / "tank.checkpoint.h5";
    write_checkpoint<2>(path, h, s, o);

    const CheckpointCase hr = read_checkpoint_case(path);
    EXPECT_EQ(hr.case_text, h.case_text);
    EXPECT_EQ(hr.case_source, h.case_source);
    EXPECT_EQ(hr.overrides, h.overrides);
    EXPECT_EQ(hr.reason, "signal");
    EXPECT_EQ(hr.dimension, 2);
    EXPECT_EQ(hr.format_version, checkpoint_format_version);
    const Checkpoint<2> c = read_checkpoint<2>(path);
    expect_same(s.particles, c.solver.particles);
    EXPECT_TRUE(std::signbit(c.solver.particles.pressure[3]));
    EXPECT_EQ(c.solver.time, s.time);
    EXPECT_EQ(c.solver.dt, s.dt);
    EXPECT_EQ(c.solver.first_dt, s.first_dt);
    EXPECT_EQ(c.solver.min_dt_seen, s.min_dt_seen);
    EXPECT_EQ(c.solver.steps, s.steps);
    EXPECT_EQ(c.solver.evaluations, s.evaluations);
    EXPECT_EQ(c.solver.wall_corrections, s.wall_corrections);
    EXPECT_EQ(c.solver.fallback_total, s.fallback_total);
    EXPECT_EQ(c.solver.rejected_steps, s.rejected_steps);
    EXPECT_EQ(c.solver.rebuilds_since_sort, s.rebuilds_since_sort);
    EXPECT_EQ(c.solver.neighbour_builds, s.neighbour_builds);
    EXPECT_EQ(c.solver.rebuild_reference, s.rebuild_reference);
    EXPECT_EQ(c.output.frame_times, o.frame_times);
    EXPECT_EQ(c.output.next_frame, o.next_frame);
    EXPECT_EQ(c.output.next_csv, o.next_csv);
    EXPECT_EQ(c.output.last_frame_time, o.last_frame_time);
    EXPECT_EQ(c.output.csv_rows, o.csv_rows);
    EXPECT_EQ(c.output.csv_bytes, o.csv_bytes);
    EXPECT_EQ(c.output.energy_start, o.energy_start);
    EXPECT_EQ(c.output.energy_max, o.energy_max);
    EXPECT_EQ(c.output.energy_scale, o.energy_scale);
    EXPECT_EQ(c.output.min_wall_distance, o.min_wall_distance);
    EXPECT_EQ(c.output.mass0, o.mass0);
    EXPECT_EQ(c.output.volume0, o.volume0);
    // A 2D checkpoint is not read as a 3D one.
    EXPECT_THROW(read_checkpoint<3>(path), CheckpointError);
}

TEST(Checkpoint, ReplacesTheFileWholeAndLeavesNoTemporary) {
    const fs::path dir = temp_dir("atomic");
    Sim2 a = make_sim();
    SolverState<2> s;
    a.save_state(s);
    CheckpointCase h;
    h.case_text = tank_case;
    const fs::path path = dir / "tank.checkpoint.h5";
    write_checkpoint<2>(path, h, s, OutputState{});
    a.step();
    a.save_state(s);
    write_checkpoint<2>(path, h, s, OutputState{});
    EXPECT_EQ(read_checkpoint_case(path).step, 1);
    int files = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
        ++files;
        EXPECT_EQ(e.path().filename(), "tank.checkpoint.h5");
    }
    EXPECT_EQ(files, 1);
    // A failed write (no such directory) throws naming the file and creates nothing.
    try {
        write_checkpoint<2>(dir / "missing" / "x.h5", h, s, OutputState{});
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("x.h5"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir / "missing"));
}
