#pragma once
// The checkpoints of a run (docs/restart.md): when a periodic one is due, writing one with the
// case stored in it, and on a restart the check that a checkpoint belongs to the scene built.
#include "mlsph/case/case_spec.hpp"
#include "mlsph/core/particle_set.hpp"
#include "mlsph/io/checkpoint.hpp"
#include "mlsph/solver/run_case.hpp"
#include "mlsph/solver/solver_state.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace mlsph::run_detail {

/// CheckpointError "checkpoint 'PATH': what": a restart from it cannot go on.
[[noreturn]] void restart_error(const std::filesystem::path& checkpoint, const std::string& what);

/// The checkpoint must be of this scene: same particles (by id), walls where the scene has them,
/// the case's fluids, a time before the end. restart_error otherwise.
template <int Dim>
void check_checkpoint_scene(const Checkpoint<Dim>& c, const ParticleSet<Dim>& ps,
                            const CaseSpec& spec, const std::filesystem::path& checkpoint) {
    const auto& cp = c.solver.particles;
    if (cp.size() != ps.size())
        restart_error(checkpoint,
                      fmt::format("it holds {} particles, the scene of case '{}' has {}", cp.size(),
                                  spec.name, ps.size()));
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
                checkpoint,
                fmt::format("particle id {} ({} {}) does not match the scene of case '{}'",
                            cp.id[k], wall ? "wall" : "fluid", cp.fluid[k], spec.name));
    }
    if (c.output.mass0.size() != spec.fluids.size())
        restart_error(checkpoint, fmt::format("it has references for {} fluids, the case has {}",
                                              c.output.mass0.size(), spec.fluids.size()));
    if (!(c.solver.time < spec.time.end_time * (1.0 - 1e-12)))
        restart_error(checkpoint,
                      fmt::format("it is at t = {} s, not before time.end = {} s; continue "
                                  "further with --set time.end=LATER",
                                  c.solver.time, spec.time.end_time));
}

/// Writes a run's checkpoints into its output directory, each with the case as read (its text
/// and --set options) so that a restart runs the same case.
class CheckpointWriter {
public:
    using Clock = std::chrono::steady_clock;

    /// The case text is options.case_text, or else spec.source_file's bytes.
    CheckpointWriter(const CaseSpec& spec, const RunOptions& options,
                     std::filesystem::path directory);

    /// NAME.checkpoint.h5 and NAME.last_good.h5 in the output directory.
    std::filesystem::path checkpoint() const;
    std::filesystem::path last_good() const;

    /// Whether a periodic checkpoint is due after this step (checkpoint.every_steps, or
    /// checkpoint.every_seconds since the last one or the start).
    bool periodic_due(std::int64_t steps) const;
    /// The run reached time.end and the case wants a checkpoint there (checkpoint.at_end, with
    /// periodic checkpoints on).
    bool wanted_at_end() const;
    /// Starts the clock of checkpoint.every_seconds again.
    void restart_clock() { last_ = Clock::now(); }

    /// Writes `state` to path with the case and `reason` ("periodic", "signal", "end", "last
    /// good state"); std::runtime_error if it cannot, leaving an earlier file intact.
    template <int Dim>
    void write(const std::filesystem::path& path, std::string reason, const SolverState<Dim>& state,
               const OutputState& output) const {
        CheckpointCase h = header(std::move(reason));
        h.dimension = Dim;
        write_checkpoint<Dim>(path, h, state, output);
    }

private:
    CheckpointCase header(std::string reason) const;

    const CaseSpec& spec_;
    const RunOptions& options_;
    std::filesystem::path directory_;
    std::string case_text_;
    Clock::time_point last_;
};

} // namespace mlsph::run_detail
