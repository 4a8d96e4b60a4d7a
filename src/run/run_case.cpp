// run_case: the CaseSpec -> scene -> Simulation<Dim, Kernel> -> writers pipeline. The Runner
// orchestrates the parts in this folder: the banner, the progress display, the globals time
// series with its probes, the frames, the checkpoints and the summary.
#include "mlsph/solver/run_case.hpp"

#include "mlsph/case/case_error.hpp"
#include "mlsph/case/case_reader.hpp"
#include "mlsph/geometry/scene.hpp"
#include "mlsph/io/checkpoint.hpp"
#include "mlsph/kernels/kernels.hpp"
#include "mlsph/solver/case_settings.hpp"
#include "mlsph/solver/simulation.hpp"
#include "run/banner.hpp"
#include "run/frames.hpp"
#include "run/particle_census.hpp"
#include "run/probes.hpp"
#include "run/progress_display.hpp"
#include "run/run_checkpoints.hpp"
#include "run/run_summary.hpp"
#include "run/start_checks.hpp"
#include "run/time_series.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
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

using namespace run_detail;

template <int Dim, class Kernel>
class Runner {
public:
    Runner(const CaseSpec& spec, const RunOptions& opt, std::ostream& out, std::ostream& err)
        : spec_(spec), opt_(opt), out_(out), err_(err), frames_(spec), series_(spec) {}

    RunSummary run() {
        RunSummary sum;
        Scene<Dim> scene = build_scene<Dim>(spec_);
        BannerFacts facts;
        facts.dimension = Dim;
        facts.fluid_counts = scene.fluid_counts;
        facts.wall_count = scene.wall_count;
        facts.wall_layers = scene.wall_layers;
        facts.estimated_bytes = scene.estimated_bytes;
        facts.warnings = open_side_warnings(scene, spec_);
        sim_ = std::make_unique<Simulation<Dim, Kernel>>(std::move(scene), fluid_materials(spec_),
                                                         solver_settings(spec_));
        auto& sim = *sim_;
        check_segment_probes(sim, spec_);
        check_density_reinit(sim, spec_);
        sim.evaluate_rates();
        sum.particles = sim.particles().size();
        sum.fluid_particles = sum.particles - facts.wall_count;
        std::optional<Checkpoint<Dim>> ck;
        if (opt_.restart) {
            ck = read_checkpoint<Dim>(*opt_.restart);
            check_checkpoint_scene(*ck, sim.particles(), spec_, *opt_.restart);
            facts.restart = BannerFacts::Restart{*opt_.restart,
                                                 ck->header.reason,
                                                 ck->solver.time,
                                                 ck->solver.steps,
                                                 ck->output.frame_times.size(),
                                                 ck->output.csv_rows};
        }
        // A restart continues in the directory the checkpoint is in: that is where its frames and
        // CSV rows are.
        const std::filesystem::path ck_dir = opt_.restart && !opt_.restart->parent_path().empty()
                                                 ? opt_.restart->parent_path()
                                                 : std::filesystem::path(".");
        sum.output_directory = opt_.output_directory ? *opt_.output_directory
                               : opt_.restart        ? ck_dir
                                              : std::filesystem::path(spec_.output.directory);
        facts.h = sim.settings().h;
        facts.kernel_name = Kernel::name;
        facts.first_dt = std::min(sim.stable_dt(), spec_.time.end_time);
        facts.threads = omp_get_max_threads();
        facts.output_directory = sum.output_directory;
        print_start(out_, err_, spec_, facts, !opt_.quiet || opt_.dry_run);
        if (opt_.dry_run)
            return sum;

        checkpoints_.emplace(spec_, opt_, sum.output_directory);
        const Real end = spec_.time.end_time;
        frame_dt_ = spec_.output.interval;
        csv_dt_ = spec_.output.csv_interval > 0.0 ? spec_.output.csv_interval
                  : frame_dt_ > 0.0               ? frame_dt_ / 10.0
                                                  : end / 1000.0;
        const std::filesystem::path restart_file = opt_.restart.value_or(std::filesystem::path());
        if (ck) {
            sim.restore_state(ck->solver);
            const OutputState& o = ck->output;
            next_frame_ = o.next_frame;
            next_csv_ = o.next_csv;
            refs_ = SummaryReferences::from(o);
            frames_.open(sum.output_directory, &o, restart_file);
            series_.open(sum.output_directory, &o, restart_file);
        } else {
            frames_.open(sum.output_directory, nullptr, restart_file);
            series_.open(sum.output_directory, nullptr, restart_file);
            const auto q0 = sim.globals();
            refs_.energy_start = q0.total_energy();
            refs_.energy_scale = potential_energy_scale(sim.particles(), spec_.gravity);
            refs_.mass0 = q0.mass;
            refs_.volume0 = q0.volume;
            write_outputs(true);
        }

        ProgressDisplay display(opt_, out_, err_);
        checkpoints_->restart_clock();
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
                refs_.min_wall = std::min(refs_.min_wall, sim.wall_distance_after_step());
                write_outputs(false);
                if (checkpoints_->periodic_due(sim.steps())) {
                    periodic_checkpoint(sum, display);
                    checkpoints_->restart_clock();
                }
                if (const auto wall = display.refresh_due())
                    display.show({sim.time(), end, sim.steps(), sim.dt(),
                                  static_cast<double>(sim.particles().size()), *wall,
                                  // one pass over the particles, at most once per refresh
                                  count_escaped(sim.particles(), spec_.walls.tank)});
            }
        } catch (const SimulationError& e) {
            sum.exit_code = exit_unstable;
            sum.error = e.what();
            failed = true;
        }
        display.finish();
        const double wall = display.elapsed();
        if (failed) {
            // The failed state may hold NaN: what is written is the state before the step.
            save_last_good(sum);
        } else if (interrupted) {
            // No frame at this off-schedule time: a restart then writes exactly the frames an
            // uninterrupted run would have.
            sum.exit_code = exit_interrupted;
            sum.checkpoint = checkpoint_now("signal");
        } else {
            write_outputs(true);
            if (checkpoints_->wanted_at_end() && sim.time() >= end * (1.0 - 1e-12))
                sum.checkpoint = checkpoint_now("end");
        }

        const double last_good_bytes =
            static_cast<double>(last_good_.particles.memory_bytes() +
                                last_good_.rebuild_reference.capacity() * sizeof(Vec<Dim>));
        end_of_run_figures(sum, sim, spec_, refs_, wall, frames_.count(), last_good_bytes);
        print_summary(out_, err_, spec_, sum);
        write_summary_json(spec_, Dim, sim.settings().wall_margin_factor, sum);
        return sum;
    }

private:
    // A CSV row every csv interval and a frame every output interval, on schedule (and both at
    // the start and the end: force).
    void write_outputs(bool force) {
        const Real t = sim_->time();
        const Real eps = 1e-9 * std::max<Real>(1.0, spec_.time.end_time);
        if (force || t >= next_csv_ - eps) {
            const auto q = sim_->globals();
            refs_.energy_max = std::max(refs_.energy_max, q.total_energy());
            series_.append(*sim_, q, refs_.energy_start);
            while (next_csv_ <= t + eps)
                next_csv_ += csv_dt_;
        }
        if (frame_dt_ > 0.0 && (t >= next_frame_ - eps || (force && t > frames_.last_time()))) {
            frames_.write(solver_frame(*sim_, spec_));
            while (next_frame_ <= t + eps)
                next_frame_ += frame_dt_;
        }
    }

    // What a checkpoint needs besides the solver.
    OutputState output_state() const {
        OutputState o;
        o.frame_times = frames_.times();
        o.next_frame = next_frame_;
        o.next_csv = next_csv_;
        o.last_frame_time = frames_.last_time();
        o.csv_rows = series_.rows();
        o.csv_bytes = series_.bytes();
        refs_.store(o);
        return o;
    }

    std::filesystem::path checkpoint_now(std::string reason) {
        const auto path = checkpoints_->checkpoint();
        SolverState<Dim> s;
        sim_->save_state(s);
        checkpoints_->write<Dim>(path, std::move(reason), s, output_state());
        return path;
    }

    // A failed periodic checkpoint leaves the previous one intact; the run itself is fine, so
    // it goes on.
    void periodic_checkpoint(RunSummary& sum, ProgressDisplay& display) {
        const auto t0 = std::chrono::steady_clock::now();
        try {
            sum.checkpoint = checkpoint_now("periodic");
        } catch (const std::exception& e) {
            display.warning(e.what());
            return;
        }
        std::error_code ec;
        const auto bytes = std::filesystem::file_size(sum.checkpoint, ec);
        display.checkpoint_written(
            sim_->time(), sim_->steps(), sum.checkpoint, static_cast<double>(bytes),
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }

    // The step that failed started from last_good_: keep that state as a checkpoint (to look at
    // or to rerun the failing step) and as the series' last frame, never the failed one.
    void save_last_good(RunSummary& sum) {
        sum.last_good_time = last_good_.time;
        sum.last_good_step = last_good_.steps;
        const auto path = checkpoints_->last_good();
        try {
            checkpoints_->write<Dim>(path, "last good state", last_good_, output_state());
            sum.last_good_checkpoint = path;
        } catch (const std::exception& e) {
            fmt::print(err_, "mlsph-run: could not write the last good state: {}\n", e.what());
        }
        try {
            sim_->restore_state(last_good_);
            sim_->evaluate_rates(); // the frame's diagnostic fields belong to that state too
            if (frame_dt_ > 0.0 && sim_->time() > frames_.last_time()) {
                frames_.write(solver_frame(*sim_, spec_));
                sum.last_good_frame = true;
            }
        } catch (const std::exception& e) {
            fmt::print(err_, "mlsph-run: could not write the last good state as a frame: {}\n",
                       e.what());
        }
    }

    const CaseSpec& spec_;
    const RunOptions& opt_;
    std::ostream& out_;
    std::ostream& err_;
    std::unique_ptr<Simulation<Dim, Kernel>> sim_;
    FrameSeries frames_;
    GlobalsSeries<Dim, Kernel> series_;
    std::optional<CheckpointWriter> checkpoints_;
    SummaryReferences refs_;
    Real frame_dt_ = 0.0, csv_dt_ = 0.0, next_frame_ = 0.0, next_csv_ = 0.0;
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
