#pragma once
// The end-of-run summary: its figures from the solver and the run's references, the text
// mlsph-run prints, and NAME_summary.json beside the output (docs/output.md).
#include "mlsph/case/case_spec.hpp"
#include "mlsph/io/checkpoint.hpp"
#include "mlsph/solver/case_settings.hpp"
#include "mlsph/solver/run_case.hpp"
#include "mlsph/solver/simulation.hpp"
#include "run/particle_census.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iosfwd>
#include <limits>
#include <vector>

namespace mlsph::run_detail {

/// What the summary measures against, fixed at t = 0 or gathered over the run; a checkpoint
/// keeps them (OutputState), so a restarted run's summary is the uninterrupted run's.
struct SummaryReferences {
    double energy_start = 0.0;
    double energy_max = -std::numeric_limits<double>::infinity(); ///< sampled at the CSV rows
    double energy_scale = 0.0;                             ///< potential_energy_scale at t = 0
    Real min_wall = std::numeric_limits<Real>::infinity(); ///< closest approach to a wall, m
    std::vector<Real> mass0, volume0;                      ///< per fluid, at t = 0

    static SummaryReferences from(const OutputState& o);
    void store(OutputState& o) const;
};

/// The figures of the summary at the end of a run, from the solver and the references; `wall`
/// is the run's wall-clock seconds, `frames` the frames written, `last_good_bytes` the runner's
/// copy of the state. What the run itself decided (exit code, error, checkpoints, output
/// directory, particle counts) is already in sum.
template <int Dim, class Kernel>
void end_of_run_figures(RunSummary& sum, const Simulation<Dim, Kernel>& sim, const CaseSpec& spec,
                        const SummaryReferences& refs, double wall, std::int64_t frames,
                        double last_good_bytes) {
    const auto q = sim.globals();
    const auto& ps = sim.particles();
    sum.energy_start = refs.energy_start;
    sum.energy_scale = refs.energy_scale;
    sum.particles_escaped = count_escaped(ps, spec.walls.tank);
    sum.steps = sim.steps();
    sum.simulated_time = sim.time();
    sum.wall_seconds = wall;
    sum.particle_steps_per_second =
        wall > 0 ? static_cast<double>(sum.particles) * static_cast<double>(sum.steps) / wall : 0;
    for (std::size_t f = 0; f < q.mass.size(); ++f) {
        sum.mass_change.push_back((q.mass[f] - refs.mass0[f]) / refs.mass0[f]);
        sum.volume_change.push_back((q.volume[f] - refs.volume0[f]) / refs.volume0[f]);
    }
    sum.energy_end = q.total_energy();
    sum.energy_max = std::max(refs.energy_start, refs.energy_max);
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
    if (const int n = solver_settings(spec).density_reinit_interval; n > 0)
        sum.density_reinits = sim.steps() / n;
    sum.particles_lost = count_lost(ps, sim.walls());
    sum.min_wall_distance = std::isfinite(refs.min_wall) ? refs.min_wall / spec.spacing : 0.0;
    sum.neighbour_builds = sim.neighbour_builds();
    sum.pairs = sim.table().num_pairs();
    for (const auto& m : sim.memory_account())
        sum.memory.emplace_back(m.name, static_cast<double>(m.bytes));
    sum.memory.emplace_back("last good state", last_good_bytes);
    sum.rejected_steps = sim.rejected_steps();
    sum.min_dt = sim.min_dt_seen();
    sum.frames = frames;
}

/// The summary text: the diagnosis of a stopped run, the last good state and the interruption
/// on `err`, the figures on `out`. The energy figures are over the potential-energy scale.
void print_summary(std::ostream& out, std::ostream& err, const CaseSpec& spec, const RunSummary& s);

/// s as JSON in s.output_directory / NAME_summary.json, written aside and renamed; numbers read
/// back to the same double, non-finite ones as null. wall_margin_dx is the solver's
/// wall_margin_factor.
void write_summary_json(const CaseSpec& spec, int dimension, double wall_margin_dx,
                        const RunSummary& s);

} // namespace mlsph::run_detail
