#pragma once
// The integrator of Simulation (included by simulation.hpp): Monaghan's predictor-corrector
// (the explicit midpoint rule) with its step rejection, the start-of-step copies the predictor,
// the corrector and a rejected step start from, the corrector's per-particle work (the shift,
// the wall push-out, the closest approach, the finiteness check) and the energy budget's step
// tallies; with time.integrator = "pec" its predictor takes the carried rates of the last step's
// midpoint instead of evaluating them at t_n.
#include "mlsph/solver/simulation.hpp"

namespace mlsph {

/// One step of Monaghan's predictor-corrector: rates at t_n, half step, rates at
/// t_{n+1/2}; the corrector to t_{n+1/2} followed by the extrapolation y_{n+1} =
/// 2 y_{n+1/2} - y_n is written in its equivalent one-line form y_{n+1} = y_n + dt
/// f(y_{n+1/2}) (the explicit midpoint rule, second order in dt).
/// dt_cap bounds this step (to land on the end time). If the state at the half step asks
/// for a step less than half of the one taken (a splash accelerating violently), the step
/// is redone from t_n with the smaller dt (at most three times; counted as rejections).
///
/// With integrator = Pec (predict-evaluate-correct, as PySPH's PECIntegrator) the predictor
/// takes the rates of the previous step's midpoint instead of evaluating them at t_n: one
/// evaluation a step, still second order (the lagged slope errs by O(dt) in a half step of
/// O(dt), so the midpoint state errs by O(dt^2) and the corrector step by O(dt^3)). The rates
/// are then carried from step to step (carries_rates()); the first step, and the one after a
/// rejection, evaluates them at t_n.
template <int Dim, class Kernel, class Walls>
void Simulation<Dim, Kernel, Walls>::step(Real dt_cap) {
    const bool pec = s_.integrator == TimeIntegrator::Pec;
    maybe_reorder();
    if (!pec || !carried_) {
        evaluate_rates();
        carried_ = true;
    } else if (active_built_ != search_.builds()) {
        mark_active(); // the fluid list after a cell sort or a restore, for the predictor
    }
    keep_start_of_step(); // after the evaluation: its fluid list is the current order's
    const Real dt_stable = stable_dt();
    check_dt(dt_stable);
    Real dt = std::min(dt_stable, dt_cap);
    const Index n = ps_.size();
    for (int attempt = 0;; ++attempt) {
        advance(0.5 * dt); // predictor to t + dt/2 with the rates at t (PEC: carried)
        tally_ = true;     // the midpoint's rates also fill the energy budget's rows
        evaluate_rates();
        tally_ = false;
        const Real dt_half = stable_dt();
        if (dt <= 2.0 * dt_half || attempt == 3)
            break;
        ++rejected_;
        dt = dt_half;
        check_dt(dt);
        restore_start_of_step();
        // The rates at t again: they are not kept through the step (40 bytes a particle),
        // and a rejected step is rare (one more evaluation each).
        evaluate_rates();
    }
    dt_ = dt;
    add_rate_tally(dt);
    // Corrector y_{n+1} = y_n + dt f(y_{n+1/2}), then per particle the shift, the wall
    // push-out, its distance to the walls (for the run's closest approach) and the
    // finiteness check: one parallel loop instead of five passes over the particles (four
    // parallel regions and a serial check). Each particle sees the same operations in the
    // same order as in separate passes, so the bits do not change.
    const bool shifting = s_.shifting > 0.0, walls = !walls_.empty();
    const Real shift_scale = s_.shifting * s_.h * dt, shift_cap = 0.1 * s_.dx;
    std::int64_t moved = 0;
    Index first_bad = n;
    Real closest = std::numeric_limits<Real>::infinity();
    const Index nf = static_cast<Index>(fluid_list_.size());
#pragma omp parallel for schedule(static) reduction(+ : moved) reduction(min : first_bad, closest)
    for (Index b = 0; b < tally_blocks(nf); ++b) {
        Tally part{}; // the energy budget's sums over this block, in order
        const Index k_end = std::min(nf, (b + 1) * tally_block);
        for (Index k = b * tally_block; k < k_end; ++k) {
            const Index i = fluid_list_[static_cast<std::size_t>(k)];
            tally_step(i, dt, part); // from the midpoint state, before it is overwritten
            ps_.velocity[i] = v0_[i] + dt * acc_[i];
            ps_.density[i] = bounded_density(i, rho0_[i] + dt * drho_[i]);
            ps_.position[i] = domain_.wrap(x0_[i] + dt * xdot_[i]);
            if (shifting)
                part[TallySlot::step_shift] -=
                    ps_.mass[i] * g_.dot(shift_particle(i, shift_scale, shift_cap));
            if (walls) {
                Real removed = 0.0;
                if (walls_.push_out(ps_, i, g_, &removed))
                    ++moved;
                part[TallySlot::step_push_out] += removed;
                closest = std::min(closest, walls_.geometry().signed_distance(ps_.position[i]));
            }
            if (!state_is_finite(i))
                first_bad = std::min(first_bad, i);
        }
        tally_fluid_[static_cast<std::size_t>(b)] = part;
    }
    wall_corrections_ += moved;
    add_step_tally();
    wall_distance_after_step_ = closest;
    time_ += dt;
    ++steps_;
    min_dt_seen_ = std::min(min_dt_seen_, dt);
    if (first_bad < n)
        check_state(); // throws, naming the first such particle
    if (s_.density_reinit_interval > 0 && steps_ % s_.density_reinit_interval == 0) {
        reinit_density();
        check_state();
    }
}


template <int Dim, class Kernel, class Walls>
void Simulation<Dim, Kernel, Walls>::add_rate_tally(Real dt) {
    Tally s{};
    add_blocks(s, tally_active_, active_list_.size()); // pass 1: every active row
    add_blocks(s, tally_fluid_, fluid_list_.size());   // pass 2: the fluid rows
    auto& w = budget_.work;
    w[EnergyBudget::BulkViscosity] += dt * s[TallySlot::rate_bulk];
    w[EnergyBudget::TensionClip] += dt * s[TallySlot::rate_clip];
    w[EnergyBudget::Pressure] += dt * s[TallySlot::rate_pressure];
    w[EnergyBudget::PhysicalViscosity] += dt * s[TallySlot::rate_physical];
    w[EnergyBudget::ArtificialViscosity] += dt * s[TallySlot::rate_artificial];
    w[EnergyBudget::DensityDiffusion] += dt * s[TallySlot::rate_diffusion];
}

// The corrector's share of fluid particle i from the midpoint state: gravity's work with v
// against the potential energy's change with x_dot, and the time-integration error, E's
// change over the step less dt times the midpoint power (kinetic: m dt (v_bar - v_half) . a;
// internal: the change of e over the step by Simpson's rule on p / rho^2, exact to
// O(drho^5), less dt (p / rho^2) drho/dt at the midpoint), and the density floor's change of
// the internal energy.
template <int Dim, class Kernel, class Walls>
void Simulation<Dim, Kernel, Walls>::tally_step(Index i, Real dt, Tally& t) const {
    const Real m = ps_.mass[i];
    const VecD& vh = ps_.velocity[i];
    const VecD v1 = v0_[i] + dt * acc_[i];
    const auto& eos = fluids_[ps_.fluid[i]].eos;
    const Real r0 = rho0_[i], rh = ps_.density[i], r1 = r0 + dt * drho_[i];
    const Real rm = 0.5 * (r0 + r1);
    auto f = [&eos](Real r) { return eos.pressure(r) / (r * r); };
    const Real du = m * (r1 - r0) / 6.0 * (f(r0) + 4.0 * f(rm) + f(r1));
    t[TallySlot::step_motion] += dt * m * g_.dot(vh - xdot_[i]);
    t[TallySlot::step_integration] += m * dt * (0.5 * (v0_[i] + v1) - vh).dot(acc_[i]) + du -
                           dt * m * ps_.pressure[i] / (rh * rh) * drho_[i];
    const Real rb = bounded_density(i, r1);
    if (rb != r1)
        t[TallySlot::step_clip] += m * (eos.internal_energy(rb) - eos.internal_energy(r1));
}

template <int Dim, class Kernel, class Walls>
void Simulation<Dim, Kernel, Walls>::add_step_tally() {
    Tally s{};
    add_blocks(s, tally_fluid_, fluid_list_.size()); // the corrector's loop
    auto& w = budget_.work;
    w[EnergyBudget::Motion] += s[TallySlot::step_motion];
    w[EnergyBudget::TensionClip] += s[TallySlot::step_clip];
    w[EnergyBudget::Shifting] += s[TallySlot::step_shift];
    w[EnergyBudget::PushOut] += s[TallySlot::step_push_out];
    budget_.time_integration += s[TallySlot::step_integration];
}

// The state of the fluid particles at the start of the step, which the predictor, the
// corrector and a rejected step start from (walls do not change within a step).
//
// The loops that update the fluid particles (this one, the predictor, the corrector) run
// over the fluid list with a static split, as pass 2 of rates() does: each thread then
// updates the particles whose rates it has just written, in its own core's cache. Split
// over all particles instead, a wall-interleaved index range put many of them on the other
// thread, and the predictor took longer on two threads than on one (docs/performance.md).
template <int Dim, class Kernel, class Walls>
void Simulation<Dim, Kernel, Walls>::keep_start_of_step() {
    const Index n = ps_.size();
    if (static_cast<Index>(x0_.size()) != n) { // the first step only
        x0_.resize(static_cast<std::size_t>(n));
        v0_.resize(static_cast<std::size_t>(n));
        rho0_.resize(static_cast<std::size_t>(n));
    }
    const Index nf = static_cast<Index>(fluid_list_.size());
#pragma omp parallel for schedule(static)
    for (Index k = 0; k < nf; ++k) {
        const Index i = fluid_list_[static_cast<std::size_t>(k)];
        x0_[i] = ps_.position[i];
        v0_[i] = ps_.velocity[i];
        rho0_[i] = ps_.density[i];
    }
}

template <int Dim, class Kernel, class Walls>
void Simulation<Dim, Kernel, Walls>::restore_start_of_step() {
    const Index nf = static_cast<Index>(fluid_list_.size());
#pragma omp parallel for schedule(static)
    for (Index k = 0; k < nf; ++k) {
        const Index i = fluid_list_[static_cast<std::size_t>(k)];
        ps_.position[i] = x0_[i];
        ps_.velocity[i] = v0_[i];
        ps_.density[i] = rho0_[i];
    }
}

// The predictor from the start of the step with the rates at its start (the last evaluation).
// The wall push-out is done in the same loop (as in the corrector).
template <int Dim, class Kernel, class Walls>
void Simulation<Dim, Kernel, Walls>::advance(Real dt) {
    const bool walls = !walls_.empty();
    std::int64_t moved = 0;
    const Index nf = static_cast<Index>(fluid_list_.size());
#pragma omp parallel for schedule(static) reduction(+ : moved)
    for (Index k = 0; k < nf; ++k) {
        const Index i = fluid_list_[static_cast<std::size_t>(k)];
        ps_.velocity[i] = v0_[i] + dt * acc_[i];
        ps_.density[i] = bounded_density(i, rho0_[i] + dt * drho_[i]);
        ps_.position[i] = domain_.wrap(x0_[i] + dt * xdot_[i]);
        if (walls && walls_.push_out(ps_, i, g_))
            ++moved;
    }
    wall_corrections_ += moved;
}

// Without tension (clip_tension) a liquid cannot expand below the density of zero gauge
// pressure: an expanding splash would otherwise keep losing density, and when it rejoins
// the bulk its inflated volume V = m / rho would kick its neighbours through (9).
template <int Dim, class Kernel, class Walls>
Real Simulation<Dim, Kernel, Walls>::bounded_density(Index i, Real rho) const {
    if (!s_.clip_tension)
        return rho;
    return std::max(rho, rho_floor_[static_cast<std::size_t>(ps_.fluid[i])]);
}

// The no-penetration guarantee: a fluid particle closer than margin to a wall surface is
// put back at distance margin and its velocity component into the wall removed.
template <int Dim, class Kernel, class Walls>
void Simulation<Dim, Kernel, Walls>::enforce_walls() {
    if (walls_.empty())
        return;
    const Index n = ps_.size();
    std::int64_t moved = 0;
#pragma omp parallel for schedule(static) reduction(+ : moved)
    for (Index i = 0; i < n; ++i)
        if (ps_.kind[i] == ParticleKind::Fluid && walls_.push_out(ps_, i, g_))
            ++moved;
    wall_corrections_ += moved;
}

template <int Dim, class Kernel, class Walls>
void Simulation<Dim, Kernel, Walls>::check_dt(Real dt) {
    if (steps_ == 0 && first_dt_ == 0.0)
        first_dt_ = dt;
    const Real floor = s_.min_dt > 0.0 ? s_.min_dt : 1e-6 * first_dt_;
    if (!(dt > floor) || !std::isfinite(dt)) {
        std::ostringstream os;
        os << "time step collapsed at t = " << time_ << " (step " << steps_ << "): dt = " << dt
           << " below the floor " << floor << "; " << describe_worst_acceleration(*this)
           << describe_stiffest(*this);
        throw SimulationError(os.str());
    }
}


template <int Dim, class Kernel, class Walls>
bool Simulation<Dim, Kernel, Walls>::state_is_finite(Index i) const {
    return ps_.position[i].allFinite() && ps_.velocity[i].allFinite() &&
           std::isfinite(ps_.density[i]) && ps_.density[i] > 0.0;
}

template <int Dim, class Kernel, class Walls>
void Simulation<Dim, Kernel, Walls>::check_state() const {
    for (Index i = 0; i < ps_.size(); ++i) {
        if (ps_.kind[i] != ParticleKind::Fluid || state_is_finite(i))
            continue;
        const char* what = !ps_.position[i].allFinite()   ? "position"
                           : !ps_.velocity[i].allFinite() ? "velocity"
                                                          : "density";
        std::ostringstream os;
        os << what << " of particle id " << ps_.id[i] << " (fluid "
           << fluids_[ps_.fluid[i]].name
           << ") became non-finite or non-positive at t = " << time_ << " (step " << steps_
           << "), last position (" << x0_[i].transpose()
           << "); at the last evaluation: density rate " << drho_[i] << " from " << rho0_[i]
           << " kg/m3, MLS divergence " << div_[i] << " 1/s, acceleration " << acc_[i].norm()
           << " m/s2, " << table_.row_size(i) << " neighbours"
           << (mls_.fallback[i] ? " (order-0 fallback)" : "") << ", dt " << dt_;
        throw SimulationError(os.str());
    }
}


// Particle shifting (see the header): grad C of the half-step evaluation, the velocity of the
// new state; the fields are not corrected for the shift (docs/formulation.md, Sec. 7).
// scale = A h dt, cap = the largest shift (step() calls it in its corrector loop).
// Returns the shift.
template <int Dim, class Kernel, class Walls>
auto Simulation<Dim, Kernel, Walls>::shift_particle(Index i, Real scale, Real cap) -> VecD {
    VecD dr = -(scale * ps_.velocity[i].norm()) * grad_c_[i];
    const Real len = dr.norm();
    if (len > cap)
        dr *= cap / len;
    ps_.position[i] = domain_.wrap(ps_.position[i] + dr);
    return dr;
}

} // namespace mlsph
