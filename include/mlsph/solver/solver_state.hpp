#pragma once
// Everything of a Simulation that later steps depend on, as plain data: what a checkpoint
// stores and what a restart puts back (Simulation::save_state / restore_state). Quantities the
// solver recomputes at the start of every step (MLS shape functions, active rows; the rates too
// with the midpoint rule, while PEC carries them: CarriedRates) are not part of it; everything
// that decides *when* something happens (neighbour rebuilds, cell sorts, the dt floor) is, because
// a restart that only restored the particles would rebuild and sort at other steps and drift away
// from the uninterrupted run in the last bits.
#include "mlsph/core/particle_set.hpp"
#include "mlsph/core/types.hpp"
#include "mlsph/solver/energy_budget.hpp"

#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

namespace mlsph {

/// The rates of the last midpoint evaluation, which the one-evaluation integrator (PEC) starts
/// the next step from: part of its state, in the particles' current order.
template <int Dim>
struct CarriedRates {
    std::vector<Vec<Dim>> acceleration, particle_velocity;
    std::vector<Real> density_rate;
    std::vector<float> dissipation_rate; ///< the dissipative terms' bound, for the next step's dt
};

template <int Dim>
struct SolverState {
    ParticleSet<Dim> particles; ///< every field, in the solver's current particle order
    Real time = 0.0;
    Real dt = 0.0;       ///< the last step taken
    Real first_dt = 0.0; ///< sets the default dt floor (1e-6 of it)
    Real min_dt_seen = std::numeric_limits<Real>::infinity();
    std::int64_t steps = 0;
    std::int64_t evaluations = 0;
    std::int64_t wall_corrections = 0;
    std::int64_t fallback_total = 0;
    std::int64_t rejected_steps = 0;
    std::int64_t rebuilds_since_sort = 0; ///< the cell-sort schedule
    std::int64_t neighbour_builds = 0;
    EnergyBudget energy; ///< cumulative: a restart goes on adding to the same sums
    /// Positions at the last neighbour build, in the current order: they decide when the next
    /// rebuild (and so the next sort) happens, and the table is rebuilt from them on restore.
    std::vector<Vec<Dim>> rebuild_reference;
    std::optional<CarriedRates<Dim>> carried; ///< PEC only
};

} // namespace mlsph
