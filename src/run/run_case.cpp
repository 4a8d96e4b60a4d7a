// run_case: the CaseSpec -> scene -> Simulation<Dim, Kernel> -> writers pipeline, with
// progress, probes, the CSV time series and the end-of-run summary.
#include "mlsph/solver/run_case.hpp"

#include "io/io_detail.hpp"
#include "mlsph/case/case_error.hpp"
#include "mlsph/case/case_keys.hpp"
#include "mlsph/case/case_reader.hpp"
#include "mlsph/geometry/scene.hpp"
#include "mlsph/io/checkpoint.hpp"
#include "mlsph/io/csv_writer.hpp"
#include "mlsph/io/hdf5_writer.hpp"
#include "mlsph/io/output_frame.hpp"
#include "mlsph/io/vtk_writer.hpp"
#include "mlsph/kernels/kernels.hpp"
#include "mlsph/solver/case_settings.hpp"
#include "mlsph/solver/shepard_probe.hpp"
#include "mlsph/solver/simulation.hpp"
#include "mlsph/solver/wall_load.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

namespace mlsph {

SolverSettings solver_settings(const CaseSpec& spec) {
    SolverSettings s;
    s.dx = spec.spacing;
    s.h = spec.h_over_dx * spec.spacing;
    s.mls.weighting = spec.mls_weighting;
    s.mls.derivative = spec.mls_derivative;
    s.mls.max_condition = spec.mls_max_condition;
    s.wall_condition = spec.walls.condition;
    s.wall_pressure_floor = spec.walls.pressure_floor;
    s.viscous_operator = spec.viscous_operator;
    const bool paper = spec.stabilisation.mode == StabilisationMode::Paper;
    s.bulk_viscosity = paper ? 0.0 : spec.stabilisation.bulk_viscosity;
    s.density_diffusion = paper ? 0.0 : spec.stabilisation.density_diffusion;
    s.density_diffusion_interfaces = spec.stabilisation.density_diffusion_interfaces;
    s.shifting = paper ? 0.0 : spec.stabilisation.shifting;
    s.density_reinit_interval = paper ? 0 : spec.stabilisation.density_reinit_interval;
    s.artificial_viscosity = paper ? 0.0 : spec.stabilisation.artificial_viscosity;
    s.reconstructed_viscosity = paper ? 0.0 : spec.stabilisation.reconstructed_viscosity;
    s.clip_tension = paper ? false : spec.stabilisation.tension_clip;
    s.cfl = spec.time.cfl;
    s.viscous_cfl = spec.time.viscous_cfl;
    s.force_cfl = spec.time.force_cfl;
    s.max_dt = spec.time.max_dt;
    s.min_dt = spec.time.min_dt;
    s.integrator = spec.time.integrator;
    s.gravity = Vec<3>(spec.gravity[0], spec.gravity[1], spec.gravity[2]);
    s.hydrostatic_init = true;
    for (const auto& f : spec.fluids)
        s.hydrostatic_init = s.hydrostatic_init && f.hydrostatic_init;
    return s;
}

std::vector<FluidMaterial> fluid_materials(const CaseSpec& spec) {
    std::vector<FluidMaterial> m;
    for (const auto& f : spec.fluids)
        m.push_back({f.name,
                     TaitEos(f.density, f.eos.bulk_modulus, f.eos.gamma, f.eos.background_pressure),
                     f.viscosity});
    return m;
}

namespace {

using Clock = std::chrono::steady_clock;

std::string human_bytes(double b) {
    const char* unit[] = {"B", "KiB", "MiB", "GiB", "TiB"};
    int u = 0;
    while (b >= 1024.0 && u < 4) {
        b /= 1024.0;
        ++u;
    }
    return fmt::format("{:.1f} {}", b, unit[u]);
}

std::string human_seconds(double s) {
    if (!std::isfinite(s) || s < 0)
        return "?";
    if (s < 60)
        return fmt::format("{:.0f}s", s);
    if (s < 3600)
        return fmt::format("{:.0f}m{:02.0f}s", std::floor(s / 60), std::fmod(s, 60.0));
    return fmt::format("{:.0f}h{:02.0f}m", std::floor(s / 3600), std::fmod(s / 60, 60.0));
}

template <int Dim, class Kernel>
class Runner {
public:
    Runner(const CaseSpec& spec, const RunOptions& opt, std::ostream& out, std::ostream& err)
        : spec_(spec), opt_(opt), out_(out), err_(err) {}

    RunSummary run() {
        RunSummary sum;
        Scene<Dim> scene = build_scene<Dim>(spec_);
        const double estimated_bytes = scene.estimated_bytes;
        const std::vector<Index> fluid_counts = scene.fluid_counts;
        const Index wall_count = scene.wall_count;
        const int wall_layers = scene.wall_layers;
        const Real dx = spec_.spacing;
        const std::vector<std::string> warnings = open_side_warnings(scene);
        sim_ = std::make_unique<Simulation<Dim, Kernel>>(std::move(scene), fluid_materials(spec_),
                                                         solver_settings(spec_));
        auto& sim = *sim_;
        check_segment_probes(sim);
        check_density_reinit(sim);
        sim.evaluate_rates();
        const Real dt0 = std::min(sim.stable_dt(), spec_.time.end_time);
        sum.particles = sim.particles().size();
        sum.fluid_particles = sum.particles - wall_count;
        std::optional<Checkpoint<Dim>> ck;
        if (opt_.restart) {
            ck = read_checkpoint<Dim>(*opt_.restart);
            check_checkpoint(*ck);
        }
        // A restart continues in the directory the checkpoint is in: that is where its frames and
        // CSV rows are.
        const std::filesystem::path ck_dir = opt_.restart && !opt_.restart->parent_path().empty()
                                                 ? opt_.restart->parent_path()
                                                 : std::filesystem::path(".");
        sum.output_directory = opt_.output_directory ? *opt_.output_directory
                               : opt_.restart        ? ck_dir
                                              : std::filesystem::path(spec_.output.directory);
        dir_ = sum.output_directory;

        if (!opt_.quiet || opt_.dry_run) {
            fmt::print(out_, "mlsph-run: case '{}' ({}D), {}\n", spec_.name, Dim,
                       spec_.source_file);
            for (std::size_t f = 0; f < spec_.fluids.size(); ++f) {
                const auto& fl = spec_.fluids[f];
                fmt::print(
                    out_,
                    "  fluid {:<12} {:>9} particles  rho0 {:g} kg/m3  mu {:g} Pa s  c0 {:.4g} "
                    "m/s  B {:.4g} Pa\n",
                    fl.name, fluid_counts[f], fl.density, fl.viscosity, fl.eos.sound_speed,
                    fl.eos.bulk_modulus);
            }
            fmt::print(out_, "  walls              {:>9} particles  ({} layers)\n", wall_count,
                       wall_layers);
            fmt::print(
                out_, "  dx {:g} m  h {:g} m  kernel {}  {}  mode {}  viscous operator {}\n", dx,
                sim.settings().h, Kernel::name,
                spec_.mls_derivative == MlsDerivative::Kernel
                    ? std::string("plain-kernel baseline (no MLS)")
                    : fmt::format("MLS {} / {} derivative",
                                  case_value_text(spec_, "particles.mls_weighting"),
                                  case_value_text(spec_, "particles.mls_derivative")),
                case_value_text(spec_, "stabilisation.mode"),
                case_value_text(spec_, "physics.viscous_operator"));
            fmt::print(out_,
                       "  end time {:g} s  first dt {:.3e} s  estimated steps {:.0f}  estimated "
                       "memory {}  threads {}\n",
                       spec_.time.end_time, dt0, std::ceil(spec_.time.end_time / dt0),
                       human_bytes(estimated_bytes), omp_get_max_threads());
            fmt::print(out_, "  output {}\n", sum.output_directory.string());
            for (const auto& w : warnings)
                fmt::print(out_, "  warning: {}\n", w);
            if (ck)
                fmt::print(
                    out_, "  restart from {} ({}): t = {:.6g} s, step {}, {} frames, {} CSV rows\n",
                    opt_.restart->string(), ck->header.reason, ck->solver.time, ck->solver.steps,
                    ck->output.frame_times.size(), ck->output.csv_rows);
        }
        else
            for (const auto& w : warnings) // --quiet: no banner, but the warnings still
                fmt::print(err_, "mlsph-run: warning: {}\n", w);
        if (opt_.dry_run)
            return sum;

        case_text_ = opt_.case_text;
        if (case_text_.empty()) {
            std::ifstream in(spec_.source_file, std::ios::binary);
            std::ostringstream ss;
            ss << in.rdbuf();
            case_text_ = ss.str();
        }
        out_dt_ = spec_.output.interval;
        const Real end = spec_.time.end_time;
        csv_dt_ = spec_.output.csv_interval > 0.0 ? spec_.output.csv_interval
                  : out_dt_ > 0.0                 ? out_dt_ / 10.0
                                                  : end / 1000.0;
        if (ck) {
            sim.restore_state(ck->solver);
            const OutputState& o = ck->output;
            frame_times_ = o.frame_times;
            next_frame_ = o.next_frame;
            next_csv_ = o.next_csv;
            last_frame_time_ = o.last_frame_time;
            csv_rows_ = o.csv_rows;
            energy_start_ = o.energy_start;
            energy_max_ = o.energy_max;
            energy_scale_ = o.energy_scale;
            min_wall_ = o.min_wall_distance;
            mass0_ = o.mass0;
            vol0_ = o.volume0;
            frames_ = static_cast<std::int64_t>(frame_times_.size());
            open_outputs(sum.output_directory, &o);
        } else {
            open_outputs(sum.output_directory, nullptr);
            const auto q0 = sim.globals();
            energy_start_ = q0.total_energy();
            energy_scale_ = potential_energy_scale();
            mass0_ = q0.mass;
            vol0_ = q0.volume;
            write_outputs(true);
        }
        sum.energy_start = energy_start_;
        sum.energy_max = energy_start_;
        sum.energy_scale = energy_scale_;

        const auto t_start = Clock::now();
        auto last_log = t_start;
        const bool bar = opt_.progress == RunOptions::Progress::Bar ||
                         (opt_.progress == RunOptions::Progress::Auto && isatty(STDERR_FILENO));
        std::int64_t lost = 0;
        const CheckpointSpec& cks = spec_.checkpoint;
        const bool checkpoints = cks.every_steps > 0 || cks.every_seconds > 0.0;
        auto last_checkpoint = t_start;
        bool interrupted = false, failed = false;
        try {
            while (sim.time() < end * (1.0 - 1e-12)) {
                if (opt_.stop_request && *opt_.stop_request != 0) {
                    interrupted = true;
                    break;
                }
                if (opt_.max_steps >= 0 && sim.steps() >= opt_.max_steps)
                    break;
                sim.save_state(last_good_); // what a failing step leaves behind
                sim.step(end - sim.time());
                min_wall_ = std::min(min_wall_, sim.wall_distance_after_step());
                write_outputs(false);
                if ((cks.every_steps > 0 && sim.steps() % cks.every_steps == 0) ||
                    (cks.every_seconds > 0.0 &&
                     std::chrono::duration<double>(Clock::now() - last_checkpoint).count() >=
                         cks.every_seconds)) {
                    periodic_checkpoint(sum, bar);
                    last_checkpoint = Clock::now();
                }
                const auto now = Clock::now();
                const double since = std::chrono::duration<double>(now - last_log).count();
                if (!opt_.quiet && opt_.progress != RunOptions::Progress::None &&
                    (bar ? since > 0.5 : since > opt_.log_interval_seconds)) {
                    last_log = now;
                    progress(bar, std::chrono::duration<double>(now - t_start).count());
                }
            }
        } catch (const SimulationError& e) {
            sum.exit_code = exit_unstable;
            sum.error = e.what();
            failed = true;
        }
        if (bar && !opt_.quiet && opt_.progress != RunOptions::Progress::None)
            fmt::print(err_, "\n");
        const double wall = std::chrono::duration<double>(Clock::now() - t_start).count();
        if (failed) {
            // The failed state may hold NaN: what is written is the state before the step.
            save_last_good(sum);
        } else if (interrupted) {
            // No frame at this off-schedule time: a restart then writes exactly the frames an
            // uninterrupted run would have.
            sum.exit_code = exit_interrupted;
            const auto path = checkpoint_path(dir_, spec_.name);
            SolverState<Dim> s;
            sim.save_state(s);
            write_checkpoint<Dim>(path, checkpoint_header("signal"), s, output_state());
            sum.checkpoint = path;
        } else {
            write_outputs(true);
            if (checkpoints && cks.at_end && sim.time() >= end * (1.0 - 1e-12)) {
                const auto path = checkpoint_path(dir_, spec_.name);
                SolverState<Dim> s;
                sim.save_state(s);
                write_checkpoint<Dim>(path, checkpoint_header("end"), s, output_state());
                sum.checkpoint = path;
            }
        }

        const auto q = sim.globals();
        lost = count_lost();
        sum.particles_escaped = count_escaped();
        sum.steps = sim.steps();
        sum.simulated_time = sim.time();
        sum.wall_seconds = wall;
        sum.particle_steps_per_second =
            wall > 0 ? static_cast<double>(sum.particles) * static_cast<double>(sum.steps) / wall
                     : 0;
        for (std::size_t f = 0; f < q.mass.size(); ++f) {
            sum.mass_change.push_back((q.mass[f] - mass0_[f]) / mass0_[f]);
            sum.volume_change.push_back((q.volume[f] - vol0_[f]) / vol0_[f]);
        }
        sum.energy_end = q.total_energy();
        sum.energy_max = std::max(sum.energy_max, energy_max_);
        const EnergyBudget& budget = sim.energy_budget();
        for (int k = 0; k < EnergyBudget::terms; ++k)
            sum.energy_work.emplace_back(EnergyBudget::names[k], budget.work[k]);
        sum.energy_time_integration = budget.time_integration;
        sum.energy_residual = budget.residual(sum.energy_end, sum.energy_start);
        for (int k = 0; k < Dim; ++k)
            sum.momentum.push_back(q.momentum[k]);
        sum.fallbacks = sim.fallback_total();
        sum.wall_corrections = sim.wall_corrections();
        if (sum.fluid_particles > 0 && sum.steps > 0)
            sum.wall_corrections_per_fluid_step =
                static_cast<double>(sum.wall_corrections) /
                (static_cast<double>(sum.fluid_particles) * static_cast<double>(sum.steps));
        // Every interval-th step of the whole run, a restarted one included (the count in the
        // Simulation starts again at a restore).
        if (const int n = solver_settings(spec_).density_reinit_interval; n > 0)
            sum.density_reinits = sim.steps() / n;
        sum.particles_lost = lost;
        sum.min_wall_distance = std::isfinite(min_wall_) ? min_wall_ / dx : 0.0;
        sum.neighbour_builds = sim.neighbour_builds();
        sum.pairs = sim.table().num_pairs();
        for (const auto& m : sim.memory_account())
            sum.memory.emplace_back(m.name, static_cast<double>(m.bytes));
        sum.memory.emplace_back(
            "last good state",
            static_cast<double>(last_good_.particles.memory_bytes() +
                                last_good_.rebuild_reference.capacity() * sizeof(Vec<Dim>)));
        sum.rejected_steps = sim.rejected_steps();
        sum.min_dt = sim.min_dt_seen();
        sum.frames = frames_;
        print_summary(sum);
        write_summary_json(sum);
        return sum;
    }

private:
    void open_outputs(const std::filesystem::path& dir, const OutputState* resume) {
        const auto& f = spec_.output.formats;
        // A restart keeps the frames written before the checkpoint; later ones (of a run that
        // went on after it) are overwritten as the restarted run writes them again.
        auto existing = [&](const char* ext) {
            std::vector<SeriesEntry> e;
            if (!resume)
                return e;
            for (std::size_t k = 0; k < resume->frame_times.size(); ++k) {
                const std::string file = io_detail::frame_stem(spec_.name, k) + ext;
                if (!std::filesystem::exists(dir / file))
                    restart_error(fmt::format("its frame {} is missing from the output directory "
                                              "'{}' (restart in the run's directory or give it "
                                              "with -o)",
                                              file, dir.string()));
                e.emplace_back(resume->frame_times[k], file);
            }
            return e;
        };
        if (std::find(f.begin(), f.end(), "vtk") != f.end())
            vtk_ = std::make_unique<VtkSeriesWriter>(dir, spec_.name, existing(".vtp"));
        if (std::find(f.begin(), f.end(), "hdf5") != f.end()) {
            auto e = existing(".h5");
            try {
                h5_ = std::make_unique<Hdf5SeriesWriter>(dir, spec_.name, std::move(e));
            } catch (const std::runtime_error& x) {
                if (!resume)
                    throw;
                restart_error(std::string("a frame it lists cannot be read: ") + x.what());
            }
        }
        std::vector<std::string> cols{
            "time",        "dt", "step", "kinetic_energy", "potential_energy", "internal_energy",
            "total_energy"};
        const char* axis[] = {"x", "y", "z"};
        for (int k = 0; k < Dim; ++k)
            cols.push_back(std::string("momentum_") + axis[k]);
        cols.push_back("angular_momentum");
        cols.push_back("max_speed");
        for (const auto& fl : spec_.fluids) {
            cols.push_back("mass_" + fl.name);
            cols.push_back("volume_" + fl.name);
            cols.push_back("front_min_x_" + fl.name);
            cols.push_back("front_max_x_" + fl.name);
        }
        for (const auto& p : spec_.point_probes) {
            cols.push_back("p_" + p.name);
            for (int k = 0; k < Dim; ++k)
                cols.push_back(std::string("v") + axis[k] + "_" + p.name);
        }
        for (const auto& l : spec_.line_probes)
            cols.push_back("height_" + l.name);
        for (const auto& sp : spec_.segment_probes)
            cols.push_back("p_" + sp.name);
        cols.push_back("mls_fallbacks");
        cols.push_back("wall_corrections");
        // The energy budget, cumulative (docs/output.md): total_energy - total_energy(0) =
        // sum of work_* + energy_residual.
        for (const char* name : EnergyBudget::names)
            cols.push_back(std::string("work_") + name);
        cols.push_back("time_integration_error");
        cols.push_back("energy_residual");
        const auto csv_path = dir / (spec_.name + "_globals.csv");
        if (resume) {
            // Rows after the checkpoint belong to the part of the run that is done again.
            cut_csv(csv_path, *resume);
            csv_ = std::make_unique<CsvTimeSeries>(csv_path, cols, CsvTimeSeries::Mode::Append);
        } else {
            csv_ = std::make_unique<CsvTimeSeries>(csv_path, cols);
        }
    }

    [[noreturn]] void restart_error(const std::string& what) const {
        throw CheckpointError(fmt::format("checkpoint '{}': {}", opt_.restart->string(), what));
    }

    void cut_csv(const std::filesystem::path& path, const OutputState& o) const {
        std::ifstream in(path, std::ios::binary);
        if (!in)
            restart_error(fmt::format("its time series '{}' cannot be read (restart in the run's "
                                      "directory or give it with -o)",
                                      path.string()));
        std::string head(static_cast<std::size_t>(o.csv_bytes), '\0');
        in.read(head.data(), o.csv_bytes);
        const auto lines = std::count(head.begin(), head.end(), '\n');
        if (in.gcount() != o.csv_bytes || lines != o.csv_rows + 1 ||
            (!head.empty() && head.back() != '\n'))
            restart_error(fmt::format("its time series '{}' does not hold the {} rows ({} bytes) "
                                      "written before it",
                                      path.string(), o.csv_rows, o.csv_bytes));
        in.close();
        std::error_code ec;
        std::filesystem::resize_file(path, static_cast<std::uintmax_t>(o.csv_bytes), ec);
        if (ec)
            restart_error(fmt::format("cannot cut '{}' back to {} bytes: {}", path.string(),
                                      o.csv_bytes, ec.message()));
    }

    void write_outputs(bool force) {
        auto& sim = *sim_;
        const Real t = sim.time();
        const Real eps = 1e-9 * std::max<Real>(1.0, spec_.time.end_time);
        if (force || t >= next_csv_ - eps) {
            csv_row();
            while (next_csv_ <= t + eps)
                next_csv_ += csv_dt_;
        }
        if (out_dt_ > 0.0 && (t >= next_frame_ - eps || (force && t > last_frame_time_))) {
            frame();
            while (next_frame_ <= t + eps)
                next_frame_ += out_dt_;
        }
    }

    CheckpointCase checkpoint_header(std::string reason) const {
        CheckpointCase h;
        h.dimension = Dim;
        h.case_text = case_text_;
        h.case_source = spec_.source_file;
        h.overrides = opt_.case_overrides;
        h.reason = std::move(reason);
        return h;
    }

    OutputState output_state() const {
        OutputState o;
        o.frame_times = frame_times_;
        o.next_frame = next_frame_;
        o.next_csv = next_csv_;
        o.last_frame_time = last_frame_time_;
        o.csv_rows = csv_rows_;
        std::error_code ec;
        const auto bytes = std::filesystem::file_size(csv_->path(), ec);
        if (ec)
            throw std::runtime_error("checkpoint: cannot size '" + csv_->path().string() +
                                     "': " + ec.message());
        o.csv_bytes = static_cast<std::int64_t>(bytes);
        o.energy_start = energy_start_;
        o.energy_max = energy_max_;
        o.energy_scale = energy_scale_;
        o.min_wall_distance = min_wall_;
        o.mass0 = mass0_;
        o.volume0 = vol0_;
        return o;
    }

    // A failed periodic checkpoint leaves the previous one intact; the run itself is fine, so
    // it goes on.
    void periodic_checkpoint(RunSummary& sum, bool bar) {
        const auto path = checkpoint_path(dir_, spec_.name);
        const auto t0 = Clock::now();
        try {
            SolverState<Dim> s;
            sim_->save_state(s);
            write_checkpoint<Dim>(path, checkpoint_header("periodic"), s, output_state());
            sum.checkpoint = path;
        } catch (const std::exception& e) {
            fmt::print(err_, "{}mlsph-run: warning: {}\n", bar ? "\n" : "", e.what());
            return;
        }
        if (!opt_.quiet && opt_.progress != RunOptions::Progress::None && !bar) {
            std::error_code ec;
            const auto bytes = std::filesystem::file_size(path, ec);
            fmt::print(out_, "  checkpoint at t {:.4f} s, step {}: {} ({}, {:.3f} s)\n",
                       sim_->time(), sim_->steps(), path.string(),
                       human_bytes(static_cast<double>(bytes)),
                       std::chrono::duration<double>(Clock::now() - t0).count());
        }
    }

    // The step that failed started from last_good_: keep that state as a checkpoint (to look at
    // or to rerun the failing step) and as the series' last frame, never the failed one.
    void save_last_good(RunSummary& sum) {
        sum.last_good_time = last_good_.time;
        sum.last_good_step = last_good_.steps;
        const auto path = last_good_path(dir_, spec_.name);
        try {
            write_checkpoint<Dim>(path, checkpoint_header("last good state"), last_good_,
                                  output_state());
            sum.last_good_checkpoint = path;
        } catch (const std::exception& e) {
            fmt::print(err_, "mlsph-run: could not write the last good state: {}\n", e.what());
        }
        try {
            sim_->restore_state(last_good_);
            sim_->evaluate_rates(); // the frame's diagnostic fields belong to that state too
            if (out_dt_ > 0.0 && sim_->time() > last_frame_time_) {
                frame();
                sum.last_good_frame = true;
            }
        } catch (const std::exception& e) {
            fmt::print(err_, "mlsph-run: could not write the last good state as a frame: {}\n",
                       e.what());
        }
    }

    // The checkpoint must be of this scene: same particles (by id), walls where the scene has
    // them, a time before the end.
    void check_checkpoint(const Checkpoint<Dim>& c) const {
        const auto& ps = sim_->particles();
        const auto& cp = c.solver.particles;
        if (cp.size() != ps.size())
            restart_error(fmt::format("it holds {} particles, the scene of case '{}' has {}",
                                      cp.size(), spec_.name, ps.size()));
        std::vector<Index> where(static_cast<std::size_t>(ps.size()), -1);
        for (Index i = 0; i < ps.size(); ++i) {
            const std::int64_t id = ps.id[i];
            if (id >= 0 && id < ps.size())
                where[static_cast<std::size_t>(id)] = i;
        }
        for (Index k = 0; k < cp.size(); ++k) {
            const Index i = where[static_cast<std::size_t>(cp.id[k])];
            const bool wall = cp.kind[k] == ParticleKind::Wall;
            if (i < 0 || cp.kind[k] != ps.kind[i] || cp.fluid[k] != ps.fluid[i] ||
                (wall && (cp.position[k] != ps.position[i] || cp.mass[k] != ps.mass[i])))
                restart_error(
                    fmt::format("particle id {} ({} {}) does not match the scene of case '{}'",
                                cp.id[k], wall ? "wall" : "fluid", cp.fluid[k], spec_.name));
        }
        if (c.output.mass0.size() != spec_.fluids.size())
            restart_error(fmt::format("it has references for {} fluids, the case has {}",
                                      c.output.mass0.size(), spec_.fluids.size()));
        if (!(c.solver.time < spec_.time.end_time * (1.0 - 1e-12)))
            restart_error(fmt::format("it is at t = {} s, not before time.end = {} s; continue "
                                      "further with --set time.end=LATER",
                                      c.solver.time, spec_.time.end_time));
    }

    void frame() {
        auto& sim = *sim_;
        std::vector<std::string> base;
        bool want_fallback = false, want_grad = false;
        for (const auto& f : spec_.output.fields) {
            if (f == "fallback")
                want_fallback = true;
            else if (f == "velocity_gradient")
                want_grad = true;
            else
                base.push_back(f);
        }
        const auto& ps = sim.particles();
        OutputFrame fr = make_frame(ps, sim.time(), sim.steps(), base, spec_.output.write_walls);
        std::vector<std::size_t> sel;
        for (std::size_t i = 0; i < static_cast<std::size_t>(ps.size()); ++i)
            if (spec_.output.write_walls || ps.kind[i] == ParticleKind::Fluid)
                sel.push_back(i);
        if (want_fallback) {
            const auto& fb = sim.shape_functions().fallback;
            std::vector<std::int32_t> v(sel.size(), 0);
            for (std::size_t k = 0; k < sel.size(); ++k)
                v[k] = fb.size() == static_cast<std::size_t>(ps.size()) ? fb[sel[k]] : 0;
            fr.add_int("mls_fallback", v);
        }
        if (want_grad) {
            std::vector<Real> div, vort, shear;
            sim.velocity_gradient_invariants(div, vort, shear);
            auto pick = [&](const std::vector<Real>& a) {
                std::vector<double> v(sel.size());
                for (std::size_t k = 0; k < sel.size(); ++k)
                    v[k] = a[sel[k]];
                return v;
            };
            fr.add_scalar("velocity_divergence", pick(div));
            fr.add_scalar("vorticity", pick(vort));
            fr.add_scalar("shear_rate", pick(shear));
        }
        if (vtk_)
            vtk_->write(fr);
        if (h5_)
            h5_->write(fr);
        ++frames_;
        frame_times_.push_back(sim.time());
        last_frame_time_ = sim.time();
    }

    void csv_row() {
        auto& sim = *sim_;
        const auto q = sim.globals();
        energy_max_ = std::max(energy_max_, q.total_energy()); // sampled at the CSV rows
        std::vector<double> row{q.time,          q.dt,        static_cast<double>(sim.steps()),
                                q.kinetic,       q.potential, q.internal,
                                q.total_energy()};
        for (int k = 0; k < Dim; ++k)
            row.push_back(q.momentum[k]);
        row.push_back(q.angular_momentum);
        row.push_back(q.max_speed);
        const auto& ps = sim.particles();
        // Fronts over the fluid inside the tank: a splash that escaped over a wall is not a front.
        std::vector<Real> fmin = q.front_min, fmax = q.front_max;
        if (spec_.walls.tank) {
            const auto& tk = *spec_.walls.tank;
            std::fill(fmin.begin(), fmin.end(), std::numeric_limits<Real>::infinity());
            std::fill(fmax.begin(), fmax.end(), -std::numeric_limits<Real>::infinity());
            for (Index i = 0; i < ps.size(); ++i) {
                if (ps.kind[i] != ParticleKind::Fluid)
                    continue;
                bool inside = true;
                for (int k = 0; k < Dim; ++k)
                    inside = inside && ps.position[i][k] >= tk.box_min[k] &&
                             (ps.position[i][k] <= tk.box_max[k] || k == Dim - 1);
                if (!inside)
                    continue;
                const auto f = static_cast<std::size_t>(ps.fluid[i]);
                fmin[f] = std::min(fmin[f], ps.position[i][0]);
                fmax[f] = std::max(fmax[f], ps.position[i][0]);
            }
        }
        for (std::size_t f = 0; f < spec_.fluids.size(); ++f) {
            row.push_back(q.mass[f]);
            row.push_back(q.volume[f]);
            row.push_back(std::isfinite(fmin[f]) ? fmin[f] : 0.0);
            row.push_back(std::isfinite(fmax[f]) ? fmax[f] : 0.0);
        }
        auto sample = [&](const Vec<Dim>& x, Real& p, Vec<Dim>& v) {
            const ProbeSample<Dim> s =
                shepard_probe(ps, sim.kernel(), sim.domain(), x, sim.settings().dx);
            p = s.pressure;
            v = s.velocity;
        };
        for (const auto& pr : spec_.point_probes) {
            Vec<Dim> x;
            for (int k = 0; k < Dim; ++k)
                x[k] = pr.position[k];
            Real p;
            Vec<Dim> v;
            sample(x, p, v);
            row.push_back(p);
            for (int k = 0; k < Dim; ++k)
                row.push_back(v[k]);
        }
        for (const auto& lp : spec_.line_probes) {
            Vec<Dim> a, b;
            for (int k = 0; k < Dim; ++k) {
                a[k] = lp.start[k];
                b[k] = lp.end[k];
            }
            const Vec<Dim> u = b - a;
            const Real L = u.norm();
            const Vec<Dim> e = u / L;
            Real height = 0.0;
            for (Index i = 0; i < ps.size(); ++i) {
                if (ps.kind[i] != ParticleKind::Fluid)
                    continue;
                const Vec<Dim> d = ps.position[i] - a;
                const Real s = d.dot(e);
                if (s < 0.0 || s > L)
                    continue;
                if ((d - s * e).norm() <= sim.settings().h)
                    height = std::max(height, s + 0.5 * spec_.spacing);
            }
            row.push_back(std::min(height, L));
        }
        for (const auto& sp : spec_.segment_probes) {
            Vec<Dim> a, b;
            for (int k = 0; k < Dim; ++k) {
                a[k] = sp.start[k];
                b[k] = sp.end[k];
            }
            if constexpr (Dim == 2)
                if (sp.method == SegmentMethod::WallForce) { // the reader allows it in 2D only
                    row.push_back(wall_face_pressure(sim, a, b));
                    continue;
                }
            // A sensor face: the mean of the point value at points at most dx/2 apart along the
            // segment, ends included (a dry point counts as 0, as a dry sensor reads 0).
            const int n = 1 + static_cast<int>(std::ceil((b - a).norm() / (0.5 * spec_.spacing)));
            Real sum = 0.0;
            for (int m = 0; m <= n; ++m) {
                Real p;
                Vec<Dim> v;
                sample(a + (b - a) * (static_cast<Real>(m) / n), p, v);
                sum += p;
            }
            row.push_back(sum / (n + 1));
        }
        row.push_back(static_cast<double>(sim.fallbacks()));
        row.push_back(static_cast<double>(sim.wall_corrections()));
        const EnergyBudget& budget = sim.energy_budget();
        for (const Real w : budget.work)
            row.push_back(w);
        row.push_back(budget.time_integration);
        row.push_back(budget.residual(q.total_energy(), energy_start_));
        csv_->append(row);
        ++csv_rows_;
    }

    // The number-density re-initialisation lowers the density wherever the support is truncated:
    // at the start every fluid particle must see a full lattice (fluid or wall) around it.
    void check_density_reinit(Simulation<Dim, Kernel>& sim) const {
        if (solver_settings(spec_).density_reinit_interval <= 0)
            return;
        const std::vector<Real> ratio = sim.number_density_ratio();
        const auto& ps = sim.particles();
        Index worst = -1;
        for (Index i = 0; i < ps.size(); ++i)
            if (ps.kind[i] == ParticleKind::Fluid &&
                (worst < 0 ||
                 ratio[static_cast<std::size_t>(i)] < ratio[static_cast<std::size_t>(worst)]))
                worst = i;
        const Real r = worst < 0 ? 1.0 : ratio[static_cast<std::size_t>(worst)];
        if (r >= min_reinit_number_density)
            return;
        std::ostringstream at;
        at << ps.position[worst].transpose();
        throw CaseError(Diagnostic{
            spec_.source_file, 0, "stabilisation.density_reinit_interval",
            fmt::format("{}", spec_.stabilisation.density_reinit_interval),
            fmt::format("the number-density re-initialisation needs fluid that fills its "
                        "domain on the lattice (walls or periodic sides all round, no free "
                        "surface, no jitter), but the fluid particle at ({}) sees {:.3f} of the "
                        "lattice's kernel number density at the start; set it to 0",
                        at.str(), r)});
    }
    // A full support gives 1 up to round-off. A free surface's top row sees 0.79 of it and
    // the row below 0.995 (Wendland C2, h = 1.3 dx: the figures test_density_reinit prints, its
    // corners less), the jittered Taylor-Green start 0.92 (its refusal message).
    static constexpr Real min_reinit_number_density = 0.99;

    // A wall-force face must lie along a wall surface (docs/case-files.md, [[probe.segment]]).
    void check_segment_probes(const Simulation<Dim, Kernel>& sim) const {
        std::vector<Diagnostic> bad;
        for (std::size_t k = 0; k < spec_.segment_probes.size(); ++k) {
            const auto& sp = spec_.segment_probes[k];
            if constexpr (Dim == 2) {
                if (sp.method != SegmentMethod::WallForce)
                    continue;
                if (!wall_face_along_wall(sim, Vec<2>(sp.start[0], sp.start[1]),
                                          Vec<2>(sp.end[0], sp.end[1])))
                    bad.push_back({spec_.source_file, 0, fmt::format("probe.segment[{}].method", k),
                                   "\"wall_force\"",
                                   fmt::format("the face '{}' must lie along a wall surface, "
                                               "within dx/2 of it",
                                               sp.name)});
            }
        }
        if (!bad.empty())
            throw CaseError(bad);
    }

    // Potential energy of the fluid above its lowest particle: the scale against which energy
    // drift is measured (the total energy itself depends on the origin).
    double potential_energy_scale() const {
        const auto& ps = sim_->particles();
        Vec<Dim> g;
        for (int k = 0; k < Dim; ++k)
            g[k] = spec_.gravity[k];
        const Real gn = g.norm();
        if (gn == 0.0)
            return 0.0;
        Real lo = std::numeric_limits<Real>::infinity();
        for (Index i = 0; i < ps.size(); ++i)
            if (ps.kind[i] == ParticleKind::Fluid)
                lo = std::min(lo, -g.dot(ps.position[i]) / gn);
        double e = 0.0;
        for (Index i = 0; i < ps.size(); ++i)
            if (ps.kind[i] == ParticleKind::Fluid)
                e += ps.mass[i] * gn * (-g.dot(ps.position[i]) / gn - lo);
        return e;
    }

    // A particle is lost when it is non-finite or has left the tank through a walled side.
    // The tank's open sides (no wall and not periodic) that a fluid touches (its particles
    // within one spacing of the side) or that gravity points out through: one warning each.
    std::vector<std::string> open_side_warnings(const Scene<Dim>& scene) const {
        std::vector<std::string> w;
        if (!spec_.walls.tank)
            return w;
        const RegionSpec& tank = *spec_.walls.tank;
        const Real dx = spec_.spacing;
        const auto& ps = scene.particles;
        const std::size_t nf = spec_.fluids.size();
        // Per fluid, the extent of its particles.
        std::vector<Vec<Dim>> lo(nf, Vec<Dim>::Constant(std::numeric_limits<Real>::infinity()));
        std::vector<Vec<Dim>> hi(nf, Vec<Dim>::Constant(-std::numeric_limits<Real>::infinity()));
        for (Index i = 0; i < ps.size(); ++i) {
            if (ps.kind[i] != ParticleKind::Fluid || ps.fluid[i] < 0 ||
                static_cast<std::size_t>(ps.fluid[i]) >= nf)
                continue;
            const auto f = static_cast<std::size_t>(ps.fluid[i]);
            lo[f] = lo[f].cwiseMin(ps.position[i]);
            hi[f] = hi[f].cwiseMax(ps.position[i]);
        }
        double g_norm = 0.0;
        for (int k = 0; k < Dim; ++k)
            g_norm = std::max(g_norm, std::abs(spec_.gravity[static_cast<std::size_t>(k)]));
        const auto& sides = spec_.walls.tank_sides;
        for (int k = 0; k < Dim; ++k) {
            const auto ku = static_cast<std::size_t>(k);
            if (spec_.domain.periodic[ku])
                continue;
            for (int up = 0; up < 2; ++up) {
                const auto e = static_cast<std::size_t>(2 * k + up);
                const std::string_view word = tank_side_words[e];
                if (std::find(sides.begin(), sides.end(), word) != sides.end())
                    continue;
                const std::string side = fmt::format("{} ({})", word, tank_side_axes[e]);
                for (std::size_t f = 0; f < nf; ++f) {
                    if (!(lo[f][k] <= hi[f][k]))
                        continue; // no particles
                    const bool touches = up ? hi[f][k] >= tank.box_max[ku] - dx
                                            : lo[f][k] <= tank.box_min[ku] + dx;
                    if (touches)
                        w.push_back(fmt::format(
                            "fluid '{}' touches the open side {} of the tank (its particles are "
                            "within one spacing of it; that side has no wall and is not "
                            "periodic): fluid can leave there",
                            spec_.fluids[f].name, side));
                }
                const double g = spec_.gravity[ku];
                if (g_norm > 0.0 && (up ? g : -g) > 1e-12 * g_norm)
                    w.push_back(fmt::format(
                        "gravity points out of the tank through the open side {} (g{} = {:g} "
                        "m/s2; that side has no wall and is not periodic): fluid falls out there",
                        side, "xyz"[k], g));
            }
        }
        return w;
    }

    std::int64_t count_lost() const {
        const auto& ps = sim_->particles();
        std::int64_t lost = 0;
        for (Index i = 0; i < ps.size(); ++i) {
            if (ps.kind[i] != ParticleKind::Fluid)
                continue;
            const auto& x = ps.position[i];
            if (!x.allFinite()) {
                ++lost;
                continue;
            }
            if (!sim_->walls().empty() && sim_->walls().signed_distance(x) < 0.0)
                ++lost;
        }
        return lost;
    }

    // Fluid particles that left the tank over the top of a wall (not through it): outside the
    // tank's extent in a direction that has walls. Reported, not hidden.
    std::int64_t count_escaped() const {
        if (!spec_.walls.tank)
            return 0;
        const auto& t = *spec_.walls.tank;
        const auto& ps = sim_->particles();
        std::int64_t n = 0;
        for (Index i = 0; i < ps.size(); ++i) {
            if (ps.kind[i] != ParticleKind::Fluid)
                continue;
            bool out = false;
            for (int k = 0; k < Dim; ++k)
                out = out || ps.position[i][k] < t.box_min[k] || ps.position[i][k] > t.box_max[k];
            n += out;
        }
        return n;
    }

    void progress(bool bar, double wall) {
        auto& sim = *sim_;
        const double frac = std::clamp(sim.time() / spec_.time.end_time, 0.0, 1.0);
        const double pps = wall > 0 ? static_cast<double>(sim.particles().size()) *
                                          static_cast<double>(sim.steps()) / wall
                                    : 0.0;
        const double eta = frac > 0 ? wall * (1.0 - frac) / frac : -1.0;
        // One pass over the particles, at most once per refresh of this line (throttled by the
        // caller): shown once any fluid particle is outside the tank.
        const std::int64_t n_escaped = count_escaped();
        const std::string escaped =
            n_escaped > 0 ? fmt::format("  escaped {}", n_escaped) : std::string();
        if (bar) {
            const int width = 30;
            const int filled = static_cast<int>(frac * width);
            fmt::print(err_,
                       "\r[{}{}] {:5.1f}%  t {:.4f} s  step {}  dt {:.2e}  {:.3g} particle-steps/s "
                       " ETA {}{}   ",
                       std::string(static_cast<std::size_t>(filled), '#'),
                       std::string(static_cast<std::size_t>(width - filled), '.'), 100 * frac,
                       sim.time(), sim.steps(), sim.dt(), pps, human_seconds(eta), escaped);
            err_.flush();
        } else {
            fmt::print(
                out_,
                "  t {:.4f} s ({:.1f}%)  step {}  dt {:.2e}  {:.3g} particle-steps/s  ETA {}{}\n",
                sim.time(), 100 * frac, sim.steps(), sim.dt(), pps, human_seconds(eta), escaped);
            out_.flush();
        }
    }

    void print_summary(const RunSummary& s) {
        if (!s.error.empty())
            fmt::print(err_, "mlsph-run: the run stopped: {}\n", s.error);
        if (!s.last_good_checkpoint.empty() || s.last_good_frame)
            fmt::print(err_,
                       "mlsph-run: the last good state (t = {:.9g} s, step {}, the start of the "
                       "failing step) is {}{}{}\n",
                       s.last_good_time, s.last_good_step,
                       s.last_good_checkpoint.empty() ? std::string()
                                                      : "in " + s.last_good_checkpoint.string(),
                       !s.last_good_checkpoint.empty() && s.last_good_frame ? " and " : "",
                       s.last_good_frame ? fmt::format("frame {} of the series", s.frames - 1)
                                         : std::string());
        if (s.exit_code == exit_interrupted)
            fmt::print(err_,
                       "mlsph-run: interrupted at t = {:.9g} s, step {}; checkpoint {}; continue "
                       "with: mlsph-run --restart {}\n",
                       s.simulated_time, s.steps, s.checkpoint.string(), s.checkpoint.string());
        fmt::print(out_,
                   "summary: {} steps to t = {:.6g} s in {:.2f} s wall, {:.3g} particle-steps/s, "
                   "{} frames\n",
                   s.steps, s.simulated_time, s.wall_seconds, s.particle_steps_per_second,
                   s.frames);
        for (std::size_t f = 0; f < s.mass_change.size(); ++f)
            fmt::print(out_, "  fluid {:<12} mass change {:+.3e}  volume change {:+.3e}\n",
                       spec_.fluids[f].name, s.mass_change[f], s.volume_change[f]);
        std::string mom;
        for (double m : s.momentum)
            mom += fmt::format(" {:+.4e}", m);
        const double de =
            s.energy_scale > 0 ? (s.energy_end - s.energy_start) / s.energy_scale : 0.0;
        fmt::print(out_, "  momentum{} kg m/s  energy change {:+.3e} of the potential energy\n",
                   mom, de);
        // The energy budget, each entry over the same scale (docs/formulation.md).
        const double scale = s.energy_scale > 0 ? s.energy_scale : 1.0;
        std::string work;
        for (const auto& [name, w] : s.energy_work)
            if (w != 0.0)
                work += fmt::format("  {} {:+.3e}", name, w / scale);
        fmt::print(out_, "  energy budget, work of:{}\n", work.empty() ? "  (none)" : work);
        fmt::print(out_,
                   "  energy residual {:+.3e} of the potential energy (time-integration error "
                   "{:+.3e})\n",
                   s.energy_residual / scale, s.energy_time_integration / scale);
        fmt::print(
            out_,
            "  MLS fallbacks {}  wall corrections {} ({:.2e} per fluid particle-step)  particles "
            "lost {}  escaped over a wall {}  closest approach to a wall {:.3f} dx  neighbour "
            "builds {}  rejected steps {}  smallest dt {:.3e} s\n",
            s.fallbacks, s.wall_corrections, s.wall_corrections_per_fluid_step,
            s.particles_lost, s.particles_escaped,
            s.min_wall_distance, s.neighbour_builds, s.rejected_steps, s.min_dt);
        if (s.density_reinits > 0)
            fmt::print(out_, "  density re-initialisations {}\n", s.density_reinits);
        out_.flush();
    }

    // The summary as JSON beside the output (for scripts and tests), written aside and renamed.
    void write_summary_json(const RunSummary& s) const {
        const auto dir = s.output_directory;
        const auto final_path = dir / (spec_.name + "_summary.json");
        const auto tmp = dir / ("." + spec_.name + "_summary.json.tmp");
        // Every string through io_detail::json_string (quotes, backslashes and control characters
        // escaped); numbers as {:.17g} (they read back to the same double), non-finite as null.
        using io_detail::json_string;
        auto number = [](double v) { return std::isfinite(v) ? fmt::format("{:.17g}", v) : "null"; };
        std::string j = "{\n";
        auto num = [&](const char* k, double v, bool last = false) {
            j += fmt::format("  \"{}\": {}{}\n", k, number(v), last ? "" : ",");
        };
        auto arr = [&](const char* k, const std::vector<double>& v) {
            std::string a;
            for (std::size_t i = 0; i < v.size(); ++i)
                a += fmt::format("{}{}", i ? ", " : "", number(v[i]));
            j += fmt::format("  \"{}\": [{}],\n", k, a);
        };
        j += fmt::format("  \"case\": {},\n", json_string(spec_.name));
        j += fmt::format("  \"dimension\": {},\n", Dim);
        j += fmt::format("  \"settings\": {},\n", case_settings_json(spec_));
        std::string names;
        for (std::size_t f = 0; f < spec_.fluids.size(); ++f)
            names += fmt::format("{}{}", f ? ", " : "", json_string(spec_.fluids[f].name));
        j += fmt::format("  \"fluids\": [{}],\n", names);
        j += fmt::format("  \"error\": {},\n", json_string(s.error));
        j += fmt::format("  \"checkpoint\": {},\n", json_string(s.checkpoint.string()));
        j += fmt::format("  \"last_good_checkpoint\": {},\n",
                         json_string(s.last_good_checkpoint.string()));
        j += fmt::format("  \"last_good_frame\": {},\n", s.last_good_frame ? "true" : "false");
        num("last_good_time", s.last_good_time);
        num("last_good_step", static_cast<double>(s.last_good_step));
        num("exit_code", s.exit_code);
        num("steps", static_cast<double>(s.steps));
        num("simulated_time", s.simulated_time);
        num("end_time", spec_.time.end_time);
        num("wall_seconds", s.wall_seconds);
        num("particle_steps_per_second", s.particle_steps_per_second);
        num("particles", static_cast<double>(s.particles));
        num("fluid_particles", static_cast<double>(s.fluid_particles));
        arr("mass_change", s.mass_change);
        arr("volume_change", s.volume_change);
        arr("momentum", s.momentum);
        num("energy_start", s.energy_start);
        num("energy_end", s.energy_end);
        num("energy_max", s.energy_max);
        num("energy_scale", s.energy_scale);
        {
            std::string w;
            for (std::size_t k = 0; k < s.energy_work.size(); ++k)
                w += fmt::format("{}{}: {}", k ? ", " : "", json_string(s.energy_work[k].first),
                                 number(s.energy_work[k].second));
            j += fmt::format("  \"energy_work\": {{{}}},\n", w);
        }
        num("energy_time_integration", s.energy_time_integration);
        num("energy_residual", s.energy_residual);
        num("energy_residual_relative",
            s.energy_scale > 0 ? s.energy_residual / s.energy_scale : 0.0);
        num("mls_fallbacks", static_cast<double>(s.fallbacks));
        num("wall_corrections", static_cast<double>(s.wall_corrections));
        num("wall_corrections_per_fluid_step", s.wall_corrections_per_fluid_step);
        num("density_reinits", static_cast<double>(s.density_reinits));
        num("particles_lost", static_cast<double>(s.particles_lost));
        num("particles_escaped", static_cast<double>(s.particles_escaped));
        num("rejected_steps", static_cast<double>(s.rejected_steps));
        num("min_wall_distance_dx", s.min_wall_distance);
        num("wall_margin_dx", sim_->settings().wall_margin_factor);
        num("neighbour_builds", static_cast<double>(s.neighbour_builds));
        num("pairs", static_cast<double>(s.pairs));
        {
            double total = 0.0;
            j += "  \"memory_bytes\": {";
            for (std::size_t k = 0; k < s.memory.size(); ++k) {
                j += fmt::format("{}{}: {:.0f}", k ? ", " : "", json_string(s.memory[k].first),
                                 s.memory[k].second);
                total += s.memory[k].second;
            }
            j += "},\n";
            num("memory_bytes_total", total);
        }
        num("min_dt", s.min_dt);
        num("threads", omp_get_max_threads());
        num("frames", static_cast<double>(s.frames), true);
        j += "}\n";
        {
            std::ofstream o(tmp);
            o << j;
            if (!o)
                throw std::runtime_error("cannot write " + tmp.string());
        }
        std::filesystem::rename(tmp, final_path);
    }

    const CaseSpec& spec_;
    const RunOptions& opt_;
    std::ostream& out_;
    std::ostream& err_;
    std::unique_ptr<Simulation<Dim, Kernel>> sim_;
    std::unique_ptr<VtkSeriesWriter> vtk_;
    std::unique_ptr<Hdf5SeriesWriter> h5_;
    std::unique_ptr<CsvTimeSeries> csv_;
    std::int64_t frames_ = 0;
    Real last_frame_time_ = -1.0;
    double energy_max_ = -std::numeric_limits<double>::infinity();
    // What a checkpoint needs besides the solver (OutputState).
    std::filesystem::path dir_;
    std::string case_text_;
    Real out_dt_ = 0.0, csv_dt_ = 0.0, next_frame_ = 0.0, next_csv_ = 0.0;
    std::vector<double> frame_times_;
    std::int64_t csv_rows_ = 0;
    double energy_start_ = 0.0, energy_scale_ = 0.0;
    Real min_wall_ = std::numeric_limits<Real>::infinity();
    std::vector<Real> mass0_, vol0_;
    SolverState<Dim> last_good_;
};

template <int Dim>
RunSummary run_dim(const CaseSpec& spec, const RunOptions& opt, std::ostream& out,
                   std::ostream& err) {
    const Real h = spec.h_over_dx * spec.spacing;
    return with_kernel<Dim>(spec.kernel, h, [&](const auto& k) {
        using K = std::decay_t<decltype(k)>;
        return Runner<Dim, K>(spec, opt, out, err).run();
    });
}

} // namespace

std::filesystem::path checkpoint_path(const std::filesystem::path& dir, const std::string& name) {
    return dir / (name + ".checkpoint.h5");
}

std::filesystem::path last_good_path(const std::filesystem::path& dir, const std::string& name) {
    return dir / (name + ".last_good.h5");
}

namespace {

std::string override_key(const std::string& o) {
    std::string k = o.substr(0, o.find('='));
    const auto b = k.find_first_not_of(" \t");
    const auto e = k.find_last_not_of(" \t");
    return b == std::string::npos ? std::string() : k.substr(b, e - b + 1);
}

// Keys a restart may change: they do not alter the steps already taken or to come.
bool changeable_on_restart(const std::string& key) {
    return key == "time.end" || key.rfind("checkpoint.", 0) == 0;
}

std::string join_overrides(const std::vector<std::string>& v) {
    if (v.empty())
        return "none";
    std::string r;
    for (const auto& o : v)
        r += (r.empty() ? "" : " ") + ("--set " + o);
    return r;
}

} // namespace

CaseSpec restart_case(const std::filesystem::path& checkpoint,
                      const std::optional<std::filesystem::path>& case_file,
                      const std::vector<std::string>& overrides, RunOptions& options) {
    const CheckpointCase h = read_checkpoint_case(checkpoint);
    const std::string where = "checkpoint '" + checkpoint.string() + "'";
    std::vector<std::string> fixed, extra, stored_fixed;
    for (const auto& o : overrides)
        (changeable_on_restart(override_key(o)) ? extra : fixed).push_back(o);
    for (const auto& o : h.overrides)
        if (!changeable_on_restart(override_key(o)))
            stored_fixed.push_back(o);
    if (case_file) {
        std::ifstream in(*case_file, std::ios::binary);
        if (!in)
            throw CaseError(Diagnostic{case_file->string(), 0, "", "", "cannot read the file"});
        std::ostringstream ss;
        ss << in.rdbuf();
        const std::string text = ss.str();
        if (text != h.case_text) {
            int line = 1;
            const auto n = std::min(text.size(), h.case_text.size());
            for (std::size_t i = 0; i < n && text[i] == h.case_text[i]; ++i)
                line += text[i] == '\n';
            throw CheckpointError(fmt::format(
                "{} was written for another case: '{}' differs from the case stored in it "
                "(stored from '{}'; first difference on line {}); restart without a case file "
                "to run the stored case",
                where, case_file->string(), h.case_source, line));
        }
        if (fixed != stored_fixed)
            throw CheckpointError(fmt::format(
                "{} was written with {}, not {} (only time.end and checkpoint.* may change on "
                "a restart)",
                where, join_overrides(stored_fixed), join_overrides(fixed)));
    } else if (!fixed.empty()) {
        throw CheckpointError(fmt::format(
            "{}: --set {} cannot change the case of a restart (only time.end and checkpoint.* "
            "may change; the case is the one stored in the checkpoint)",
            where, fixed.front()));
    }
    std::vector<std::string> all = h.overrides;
    all.insert(all.end(), extra.begin(), extra.end());
    // Problems in the stored case are reported as in the stored file.
    CaseSpec spec =
        parse_case(h.case_text, h.case_source + " (stored in " + checkpoint.string() + ")", all);
    spec.source_file = h.case_source;
    options.restart = checkpoint;
    options.case_text = h.case_text;
    options.case_overrides = all;
    return spec;
}

RunSummary run_case(const CaseSpec& spec, const RunOptions& options, std::ostream& out,
                    std::ostream& err) {
    if (options.threads > 0)
        omp_set_num_threads(options.threads);
    if (spec.dimension == 2)
        return run_dim<2>(spec, options, out, err);
    if (spec.dimension == 3)
        return run_dim<3>(spec, options, out, err);
    throw std::invalid_argument("run_case: dimension must be 2 or 3");
}

} // namespace mlsph
