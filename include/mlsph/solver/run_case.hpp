#pragma once
// Running a whole case: scene, solver, output, progress and summary. This is what mlsph-run
// does after parsing its command line; it is in the library so that tests and other programs
// can run cases too.
#include "mlsph/case/case_spec.hpp"

#include <csignal>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace mlsph {

struct RunOptions {
    std::optional<std::filesystem::path> output_directory; ///< overrides [output] directory
    int threads = 0;                                       ///< 0: OpenMP's default
    bool dry_run = false; ///< build the scene, print the summary, do not run
    bool quiet = false;   ///< no progress, only errors and the final summary line
    /// Progress as a bar rewritten in place (a terminal) or as periodic log lines.
    enum class Progress { Auto, Bar, Lines, None } progress = Progress::Auto;
    double log_interval_seconds = 10.0; ///< log lines: at most one per this wall time
    std::int64_t max_steps = -1;        ///< stop after this many steps (tests); -1: no limit
    /// Continue the run saved in this checkpoint (docs/restart.md); the spec must be the case
    /// stored in it (restart_case gives it).
    std::optional<std::filesystem::path> restart;
    /// The case as read, stored in every checkpoint so that a restart runs the same case: the
    /// file's text (empty: spec.source_file is read) and the --set options.
    std::string case_text;
    std::vector<std::string> case_overrides;
    /// Polled after every step: nonzero (set by a signal handler) finishes the run there with a
    /// checkpoint and exit_interrupted. Only a flag, so the handler stays async-signal-safe.
    const volatile std::sig_atomic_t* stop_request = nullptr;
};

/// What a run did (also printed as the summary).
struct RunSummary {
    int exit_code = 0;
    std::int64_t steps = 0;
    double simulated_time = 0.0;
    double wall_seconds = 0.0;
    double particle_steps_per_second = 0.0;
    std::int64_t particles = 0, fluid_particles = 0;
    std::vector<double> mass_change;   ///< relative, per fluid
    std::vector<double> volume_change; ///< relative, per fluid
    double energy_start = 0.0, energy_end = 0.0, energy_max = 0.0;
    double energy_scale = 0.0; ///< initial potential energy above the lowest fluid particle
    /// The energy budget at the end (docs/formulation.md, "Energy budget"): the cumulative work
    /// of each non-conservative term (EnergyBudget::names), J (J/m in 2D), the measured
    /// time-integration error, and the residual energy_end - energy_start - sum of the work.
    std::vector<std::pair<std::string, double>> energy_work;
    double energy_time_integration = 0.0, energy_residual = 0.0;
    std::vector<double> momentum;
    std::int64_t fallbacks = 0;
    std::int64_t wall_corrections = 0;
    /// wall_corrections / (fluid_particles x steps): how often the push-out, a safety net, holds
    /// a wall instead of the pressure (docs/formulation.md, Sec. 6)
    double wall_corrections_per_fluid_step = 0.0;
    std::int64_t density_reinits = 0;   ///< number-density re-initialisations over the run
    std::int64_t particles_lost = 0;    ///< non-finite, or inside a wall
    std::int64_t particles_escaped = 0; ///< left the tank over the top of a wall
    std::int64_t rejected_steps = 0;
    double min_wall_distance = 0.0; ///< over the run, in units of dx (walls only)
    std::int64_t neighbour_builds = 0;
    std::int64_t pairs = 0; ///< of the neighbour table at the end
    /// Bytes held by the run's arrays at the end, by owner (Simulation::memory_account and the
    /// runner's last-good copy of the state).
    std::vector<std::pair<std::string, double>> memory;
    double min_dt = 0.0;
    std::int64_t frames = 0;
    std::filesystem::path output_directory;
    std::string error;                ///< the diagnosis of a run that stopped
    std::filesystem::path checkpoint; ///< the last checkpoint written (empty: none)
    /// A run that stopped itself: the checkpoint of the state at the start of the failing step
    /// (empty if it could not be written) and its time and step.
    std::filesystem::path last_good_checkpoint;
    double last_good_time = 0.0;
    std::int64_t last_good_step = -1;
    bool last_good_frame = false; ///< that state was written as the series' last frame
};

/// Exit codes of mlsph-run.
enum ExitCode : int {
    exit_ok = 0,
    exit_failure = 1,   ///< I/O or internal error
    exit_bad_input = 2, ///< the case file (or command line) is invalid
    exit_unstable = 3,  ///< the run stopped itself with a diagnosis (non-finite state, dt collapse)
    exit_interrupted = 4, ///< SIGINT / SIGTERM: stopped after a step, with a checkpoint to restart
};

/// The checkpoint file of a case's runs in an output directory: DIR/NAME.checkpoint.h5; the
/// state before a failed step goes to DIR/NAME.last_good.h5.
std::filesystem::path checkpoint_path(const std::filesystem::path& dir, const std::string& name);
std::filesystem::path last_good_path(const std::filesystem::path& dir, const std::string& name);

/// The case of a restart from `checkpoint`: the case text and --set options stored in it, plus
/// `overrides`, which may only set time.end and checkpoint.* (anything else would not continue
/// the same run). With `case_file`, its text must be the stored one and the other overrides the
/// stored ones. Fills options.restart, case_text and case_overrides. Throws CheckpointError
/// (unusable checkpoint, another case) or CaseError (a bad override).
CaseSpec restart_case(const std::filesystem::path& checkpoint,
                      const std::optional<std::filesystem::path>& case_file,
                      const std::vector<std::string>& overrides, RunOptions& options);

/// Runs spec; writes output and the CSV time series; prints progress and the summary to `out`
/// (errors to `err`). Throws CaseError for problems found while building the scene.
RunSummary run_case(const CaseSpec& spec, const RunOptions& options, std::ostream& out,
                    std::ostream& err);

} // namespace mlsph
