#pragma once
// The globals time series NAME_globals.csv (docs/output.md): its columns, a row of the run's
// state, and on a restart the series cut back to the rows written before the checkpoint.
#include "mlsph/case/case_spec.hpp"
#include "mlsph/io/checkpoint.hpp"
#include "mlsph/io/csv_writer.hpp"
#include "mlsph/solver/simulation.hpp"
#include "run/probes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace mlsph::run_detail {

/// The columns: time, step, energies, momentum, per fluid mass, volume and fronts, the probes,
/// the MLS fallbacks and wall corrections, and the energy budget.
std::vector<std::string> globals_columns(const CaseSpec& spec, int dimension);

/// On a restart from `checkpoint`: checks that the series at `path` holds the rows `o` says were
/// written before it and cuts it back to them (the rows after belong to the part of the run
/// that is done again). CheckpointError if it cannot.
void cut_time_series(const std::filesystem::path& path, const OutputState& o,
                     const std::filesystem::path& checkpoint);

/// Per fluid, the extent in x of its particles inside the tank (a splash that escaped over a
/// wall is not a front); without a tank, the solver's fronts over all of them.
template <int Dim>
void fronts_inside_tank(const ParticleSet<Dim>& ps, const CaseSpec& spec, std::vector<Real>& fmin,
                        std::vector<Real>& fmax) {
    if (!spec.walls.tank)
        return;
    const auto& tk = *spec.walls.tank;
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

template <int Dim, class Kernel>
class GlobalsSeries {
public:
    explicit GlobalsSeries(const CaseSpec& spec) : spec_(spec) {}

    /// A new series in dir, or (resume) the one of the run a checkpoint continues.
    void open(const std::filesystem::path& dir, const OutputState* resume,
              const std::filesystem::path& checkpoint) {
        const auto path = dir / (spec_.name + "_globals.csv");
        const auto cols = globals_columns(spec_, Dim);
        if (resume) {
            cut_time_series(path, *resume, checkpoint);
            csv_ = std::make_unique<CsvTimeSeries>(path, cols, CsvTimeSeries::Mode::Append);
            rows_ = resume->csv_rows;
        } else {
            csv_ = std::make_unique<CsvTimeSeries>(path, cols);
        }
    }

    /// A row of the state now; q is sim.globals(), energy_start the total energy at t = 0.
    void append(const Simulation<Dim, Kernel>& sim, const GlobalQuantities<Dim>& q,
                double energy_start) {
        std::vector<double> row{q.time,          q.dt,        static_cast<double>(sim.steps()),
                                q.kinetic,       q.potential, q.internal,
                                q.total_energy()};
        for (int k = 0; k < Dim; ++k)
            row.push_back(q.momentum[k]);
        row.push_back(q.angular_momentum);
        row.push_back(q.max_speed);
        std::vector<Real> fmin = q.front_min, fmax = q.front_max;
        fronts_inside_tank(sim.particles(), spec_, fmin, fmax);
        for (std::size_t f = 0; f < spec_.fluids.size(); ++f) {
            row.push_back(q.mass[f]);
            row.push_back(q.volume[f]);
            row.push_back(std::isfinite(fmin[f]) ? fmin[f] : 0.0);
            row.push_back(std::isfinite(fmax[f]) ? fmax[f] : 0.0);
        }
        probe_values(sim, spec_, row);
        row.push_back(static_cast<double>(sim.fallbacks()));
        row.push_back(static_cast<double>(sim.wall_corrections()));
        const EnergyBudget& budget = sim.energy_budget();
        for (const Real w : budget.work)
            row.push_back(w);
        row.push_back(budget.time_integration);
        row.push_back(budget.residual(q.total_energy(), energy_start));
        csv_->append(row);
        ++rows_;
    }

    /// Data rows in the file (a restarted run's included).
    std::int64_t rows() const { return rows_; }
    /// The file's size now (what a checkpoint records to cut it back to).
    std::int64_t bytes() const {
        std::error_code ec;
        const auto bytes = std::filesystem::file_size(csv_->path(), ec);
        if (ec)
            throw std::runtime_error("checkpoint: cannot size '" + csv_->path().string() +
                                     "': " + ec.message());
        return static_cast<std::int64_t>(bytes);
    }

private:
    const CaseSpec& spec_;
    std::unique_ptr<CsvTimeSeries> csv_;
    std::int64_t rows_ = 0;
};

} // namespace mlsph::run_detail
