#pragma once
// MLSPH time integration of Cueto-Felgueroso, Colominas, Mosqueira, Navarrina & Casteleiro,
// "Modelling free-surface flows by a Galerkin based SPH formulation" (2004):
//   mass (8)      drho_i/dt = -rho_i sum_j v_j . grad N_j(x_i)              (+ delta-SPH term)
//   momentum (9)  m_i dv_i/dt = -sum_j V_j sigma_j grad N_i(x_j) + m_i g   (sign: see docs)
//   motion (10)   dx_i/dt = sum_j v_j N_j(x_i)
//   stress (11)   sigma = -(p + q) I + 2 mu (D - tr(D)/3 I),  q = -alpha rho c0 h div v
// or, with viscous_operator = Morris, the viscous part of (11) replaced by the pairwise
// Laplacian of Morris, Fox & Zhu, "Modeling low Reynolds number incompressible flows using SPH",
// J. Comput. Phys. 136 (1997) 214-226 (the viscous term of their momentum equation):
//   (1/rho div(mu grad v))_i = sum_j m_j (mu_i + mu_j) x_ij . grad_i W_ij v_ij
//                                    / (rho_i rho_j (|x_ij|^2 + 0.01 h^2)),
// x_ij = x_i - x_j, v_ij = v_i - v_j; no dimension factor (Brookshaw's factor 2 is the same in
// 2D and 3D; docs/formulation.md, Sec. 4, derives the sign and the consistency). MorrisNormalised
// divides each pair by the mean of the two particles' discrete second moments
// M_i = -(1/d) sum_j V_j x_ij . grad_i W_ij |x_ij|^2 / (|x_ij|^2 + 0.01 h^2) (1 in the continuum),
// which removes the lattice-quadrature and 0.01 h^2 bias of (8) (-3.7 % at h = 1.3 dx).
//   EOS (12)      gauge Tait form (TaitEos)
// Optional particle shifting (stabilisation.shifting = A): after each step, fluid particle i moves
// by dr_i = -A h |v_i| dt grad C_i, grad C_i = sum_j V_j (1 + 0.2 (W_ij / W(dx))^4) grad_i W_ij
// (Lind, Xu, Stansby & Rogers 2012, J. Comput. Phys. 231, 1499; coefficient form of Skillen et
// al. 2013), not where the kernel sum C_i < 0.9 (a free surface) and at most 0.1 dx per step.
// with fixed wall particles that take part in the MLS fits (pressure and velocity extrapolated
// from the fluid, Adami, Hu & Adams 2012, eqs. (22)-(27)), and Monaghan's predictor-corrector.
// Every loop gathers into the particle it updates, so results do not depend on the thread
// count. docs/formulation.md derives every term and sign.
#include "mlsph/case/case_spec.hpp"
#include "mlsph/core/domain.hpp"
#include "mlsph/core/particle_set.hpp"
#include "mlsph/geometry/scene.hpp"
#include "mlsph/mls/mls_shape_functions.hpp"
#include "mlsph/neighbors/neighbor_search.hpp"
#include "mlsph/physics/tait_eos.hpp"
#include "mlsph/solver/energy_budget.hpp"
#include "mlsph/solver/solver_state.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace mlsph {

/// Per-fluid material.
struct FluidMaterial {
    std::string name;
    TaitEos eos;
    Real viscosity = 0.0; ///< dynamic, Pa s
};

/// A run that cannot go on: names the particle, where it is and what went wrong.
class SimulationError : public std::runtime_error {
public:
    explicit SimulationError(const std::string& what) : std::runtime_error(what) {}
};

/// Settings the solver reads from a CaseSpec (kept separate so tests can build them by hand).
struct SolverSettings {
    Real dx = 0.0;
    Real h = 0.0;
    MlsSettings mls;
    WallCondition wall_condition = WallCondition::FreeSlip;
    Real wall_pressure_floor = 0.0;
    ViscousOperator viscous_operator = ViscousOperator::Mls; ///< physics.viscous_operator
    Real bulk_viscosity = 0.05;                              ///< alpha
    Real artificial_viscosity = 0.05; ///< alpha of Monaghan's pairwise viscosity
    /// alpha of the same pairwise viscosity acting on the velocities reconstructed to the pair's
    /// midpoint with the limited MLS gradients (Frontiere, Raskin & Owen 2017): it damps what a
    /// linear field does not explain, chiefly the odd-even modes the MLS gradient does not see.
    Real reconstructed_viscosity = 0.0;
    bool clip_tension = true;     ///< fluid stress uses max(p, 0): no tension at free surfaces
    Real density_diffusion = 0.1; ///< delta
    Real shifting = 1.0;          ///< A of the particle shifting; 0 = off
    /// Every N steps the density is re-initialised from the particles' kernel number density
    /// (reinit_density); 0 = off. For domains without a free surface.
    int density_reinit_interval = 0;
    bool density_diffusion_interfaces = false; ///< across fluids, on the pressure
    Real cfl = 0.25, viscous_cfl = 0.125, force_cfl = 0.25;
    Real max_dt = 1.0;
    Real min_dt = 0.0;
    Real skin_factor = 0.1;         ///< neighbour skin as a fraction of the support radius
    Real wall_margin_factor = 0.25; ///< fluid particles are kept this many dx off wall surfaces
    int reorder_interval = 50;      ///< sort particles by cell every N neighbour rebuilds
    Vec<3> gravity = Vec<3>(0, -9.81, 0);
    bool hydrostatic_init = true;
    TimeIntegrator integrator = TimeIntegrator::Midpoint; ///< time.integrator
};

/// The largest |lambda dt| on the negative real axis for which a scheme's step of y' = lambda y
/// does not grow: 2 for the explicit midpoint rule (1 + z + z^2/2), 1 for the PEC scheme, whose
/// step has the characteristic polynomial mu^2 - (1 + 3z/2) mu + z/2 (docs/formulation.md,
/// "Time integration").
constexpr Real real_axis_stability_limit(TimeIntegrator scheme) {
    return scheme == TimeIntegrator::Pec ? 1.0 : 2.0;
}

template <int Dim>
struct GlobalQuantities {
    Real time = 0.0, dt = 0.0;
    Real kinetic = 0.0, potential = 0.0, internal = 0.0;
    Vec<Dim> momentum = Vec<Dim>::Zero();
    Real angular_momentum = 0.0; ///< z component (2D) or norm (3D)
    Real max_speed = 0.0;
    std::vector<Real> mass, volume;         ///< per fluid
    std::vector<Real> front_min, front_max; ///< per fluid, along x
    Real total_energy() const { return kinetic + potential + internal; }
};

template <int Dim, class Kernel>
class Simulation {
public:
    using VecD = Vec<Dim>;
    using MatD = Mat<Dim>;

    Simulation(Scene<Dim> scene, std::vector<FluidMaterial> fluids, SolverSettings settings)
        : ps_(std::move(scene.particles)), walls_(std::move(scene.walls)), domain_(scene.domain),
          fluids_(std::move(fluids)), s_(settings), kernel_(settings.h),
          search_(kernel_.support_radius(), domain_,
                  settings.skin_factor * kernel_.support_radius()) {
        if (!(s_.dx > 0.0) || !(s_.h > 0.0))
            throw std::invalid_argument("Simulation: dx and h must be positive");
        for (int k = 0; k < Dim; ++k)
            g_[k] = s_.gravity[k];
        viscous_ = false;
        for (const auto& f : fluids_)
            viscous_ = viscous_ || f.viscosity > 0.0;
        c_max_ = 0.0;
        for (const auto& f : fluids_)
            c_max_ = std::max(c_max_, f.eos.sound_speed());
        multi_fluid_ = fluids_.size() > 1;
        for (const auto& f : fluids_)
            rho_floor_.push_back(f.eos.density(0.0));
        mls_.keep_values = false;                    // N enters only (10), summed in the MLS pass
        lattice_number_density_ = lattice_kernel_sum();
        initialise_state();
    }

    // ---- access ----
    const ParticleSet<Dim>& particles() const { return ps_; }
    ParticleSet<Dim>& particles() { return ps_; }
    const NeighborTable& table() const { return table_; }
    using ShapeFunctions =
        MlsShapeFunctions<Dim, ShapeReal, ShapeReal, KernelGradientStore, KernelPairReal>;
    const ShapeFunctions& shape_functions() const { return mls_; }
    const std::vector<VecD>& acceleration() const { return acc_; }
    const std::vector<VecD>& particle_velocity() const { return xdot_; }
    const std::vector<FluidMaterial>& fluids() const { return fluids_; }
    const WallGeometry<Dim>& walls() const { return walls_; }
    const Domain<Dim>& domain() const { return domain_; }
    const Kernel& kernel() const { return kernel_; }
    const SolverSettings& settings() const { return s_; }
    Real time() const { return time_; }
    Real dt() const { return dt_; }
    std::int64_t steps() const { return steps_; }
    std::int64_t neighbour_builds() const { return search_.builds(); }
    std::int64_t rate_evaluations() const { return evaluations_; }
    std::int64_t wall_corrections() const { return wall_corrections_; }
    Index fallbacks() const { return mls_.fallback_count; }
    std::int64_t fallback_total() const { return fallback_total_; }
    Real min_dt_seen() const { return min_dt_seen_; }
    bool viscous() const { return viscous_; }
    /// The cumulative work of the scheme's non-conservative parts and the measured
    /// time-integration error since the start of the run (docs/formulation.md, "Energy budget").
    const EnergyBudget& energy_budget() const { return budget_; }
    /// Per particle, the discrete second moment M_i of the normalised Morris operator at the last
    /// evaluation (empty with the other operators and in an inviscid scene).
    const std::vector<Real>& viscous_moments() const { return moment_; }
    /// Per particle, a bound (Gershgorin) of the spectral radius of the linearised dissipative
    /// terms (bulk viscosity q, the viscous term) at the last evaluation, 1/s (0 for walls).
    const std::vector<float>& dissipation_rate() const { return dissipation_rate_; }
    /// The load the fluid puts on wall particle w through the stress term of (9), at the last
    /// evaluation: the fluid stresses' push on w, -sum_f V_f sigma_f grad N_w(x_f), plus the
    /// reaction to w's own stress pushing the fluid, V_w sigma_w sum_f grad N_f(x_w). The
    /// grad N of a row sum to zero, so these loads over all walls add up to minus the term's
    /// total force on the fluid (what a pressure transducer measures), and the stress of one wall
    /// particle pushing another, internal to the wall, is left out. The pairwise viscosities and
    /// the wall push-out are not in it.
    VecD wall_load(Index w) const {
        VecD f = VecD::Zero();
        if (ps_.kind[w] == ParticleKind::Fluid || !active_[static_cast<std::size_t>(w)])
            return f; // an idle wall has no fluid within its support
        VecD own = VecD::Zero();
        const bool plain = s_.mls.derivative == MlsDerivative::Kernel;
        for (PairIndex p = table_.begin(w); p < table_.end(w); ++p) {
            const Index j = table_.neighbors[p];
            if (ps_.kind[j] != ParticleKind::Fluid || mls_.dWr[p] == 0)
                continue;
            if (plain) // the symmetric form of rates pass 2: the pair's force on j, reversed
                f.noalias() += ps_.volume[w] * (stress_[j] * grad_N(p));
            else
                f.noalias() -= ps_.volume[j] * (stress_[j] * grad_N(table_.transposed(p, j)));
            own += grad_N(p);
        }
        f.noalias() += ps_.volume[w] * (stress_[w] * own);
        return f;
    }
    /// The step limit of the dissipative terms is dt <= dissipation_step_factor() viscous_cfl /
    /// rate: with the default viscous_cfl 0.125, |lambda| dt <= rate dt <= the scheme's limit on
    /// the negative real axis (2 for the midpoint rule, 1 for PEC).
    Real dissipation_step_factor() const { return 8.0 * real_axis_stability_limit(s_.integrator); }
    /// Rows that take part in the rates (fluid, or wall with fluid within reach of the table).
    const std::vector<std::uint8_t>& active_rows() const { return active_; }

    // ---- single phases of evaluate_rates(), for the micro-benchmarks (bench/bench_solver.cpp):
    // each redoes its phase at the last evaluated state (same table, shape functions and wall
    // values), so that it can be timed alone ----
    void evaluate_eos() { update_pressure_and_volume(); }
    void evaluate_wall_extrapolation() { extrapolate_walls(); }
    /// The rate passes (stress, then momentum and mass) of the inviscid or the viscous branch,
    /// whatever the fluids' viscosity (in an inviscid scene the viscous arrays, not held there,
    /// are made for it: mu = 0, moment 1).
    template <bool Viscous>
    void evaluate_pair_rates() {
        if constexpr (Viscous) {
            const auto n = static_cast<std::size_t>(ps_.size());
            if (mu_.size() != n)
                mu_.assign(n, 0.0);
            if (moment_.size() != n)
                moment_.assign(n, 1.0);
        }
        rates<Viscous>();
    }
    /// Selects the viscous operator of the later evaluations (the micro-benchmarks compare them
    /// on one scene).
    void set_viscous_operator(ViscousOperator op) { s_.viscous_operator = op; }

    /// Bytes held by the solver's arrays (capacities), by owner: what a run's memory is made
    /// of (docs/performance.md, "Memory").
    struct MemoryItem {
        const char* name;
        std::size_t bytes;
    };
    std::vector<MemoryItem> memory_account() const {
        auto cap = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
        return {
            {"particles", ps_.memory_bytes()},
            {"solver per particle",
             cap(acc_) + cap(xdot_) + cap(vel_kin_) + cap(wall_normal_) + cap(active_) +
                 cap(drho_) + cap(div_) + cap(mu_) + cap(stress_) + cap(grad_v_) +
                 cap(reorder_done_) + cap(stiff_) + cap(dissipation_rate_) + cap(reinit_ratio_) +
                 cap(moment_) + cap(grad_c_) + cap(tally_active_) + cap(tally_fluid_)},
            {"integrator copies", cap(x0_) + cap(v0_) + cap(rho0_)},
            {"neighbour search", search_.memory_bytes()},
            {"neighbour table", table_.memory_bytes()},
            {"shape functions", mls_.memory_bytes()},
        };
    }

    /// min_wall_distance() at the end of the last step, computed in its corrector loop (the
    /// runner reads it after every step: no second pass over the particles).
    Real wall_distance_after_step() const { return wall_distance_after_step_; }

    /// Smallest signed distance of a fluid particle to a wall surface (inf without walls).
    Real min_wall_distance() const {
        Real d = std::numeric_limits<Real>::infinity();
        if (walls_.empty())
            return d;
        const Index n = ps_.size();
#pragma omp parallel for schedule(static) reduction(min : d)
        for (Index i = 0; i < n; ++i)
            if (ps_.kind[i] == ParticleKind::Fluid)
                d = std::min(d, walls_.signed_distance(ps_.position[i]));
        return d;
    }

    /// The kernel number density sum_j W_ij of fluid particle i (walls included: they continue
    /// the lattice) over that of the regular lattice, sum_k W(|k| dx). 1 on the initial lattice
    /// away from a free surface; below 1 where the support is truncated or the particles sparse.
    /// Needs a table that holds every pair within the support (refreshed here if stale).
    std::vector<Real> number_density_ratio() {
        std::vector<Real> ratio;
        number_density_ratio(ratio);
        return ratio;
    }
    /// The same into a kept buffer (no allocation once it has the size).
    void number_density_ratio(std::vector<Real>& ratio) {
        if (search_.needs_rebuild(ps_.position))
            search_.build(ps_.position, table_);
        const Real inv_lattice = 1.0 / lattice_number_density_;
        const Index n = ps_.size();
        ratio.assign(static_cast<std::size_t>(n), 0.0);
#pragma omp parallel for schedule(static)
        for (Index i = 0; i < n; ++i) {
            if (ps_.kind[i] != ParticleKind::Fluid)
                continue;
            Real sigma = 0.0;
            for (PairIndex p = table_.begin(i); p < table_.end(i); ++p) {
                const Index j = table_.neighbors[p];
                sigma +=
                    kernel_.value(domain_.displacement(ps_.position[i], ps_.position[j]).norm());
            }
            ratio[static_cast<std::size_t>(i)] = sigma * inv_lattice;
        }
    }

    /// Hu & Adams (2006), "A multi-phase SPH method for macroscopic and mesoscopic flows",
    /// J. Comput. Phys. 213, 844, eq. (4): rho_i = m_i sum_j W_ij, here over the lattice's sum
    /// so that the initial lattice keeps its densities (m_i = rho_i dx^d). The continuity
    /// equation (8) carries the density with the MLS divergence of the interpolated velocity,
    /// while the particles move with (10): nothing ties the density to how the particles are
    /// packed, and in a closed box they can pile up at constant density (docs/formulation.md,
    /// Sec. 7). The number density is the particles' own: a crowded particle gets the higher
    /// density, hence the pressure, that pushes its neighbours apart. Sharp at interfaces (each
    /// particle keeps its own mass), but low wherever the support is truncated: for domains
    /// without a free surface only (run_case refuses it otherwise).
    void reinit_density() {
        std::vector<Real>& ratio = reinit_ratio_;
        number_density_ratio(ratio);
        const Real cell = std::pow(s_.dx, Dim);
        const Index n = ps_.size();
#pragma omp parallel for schedule(static)
        for (Index i = 0; i < n; ++i)
            if (ps_.kind[i] == ParticleKind::Fluid) {
                const Real before = ps_.density[i];
                ps_.density[i] =
                    bounded_density(i, ps_.mass[i] / cell * ratio[static_cast<std::size_t>(i)]);
                const auto& eos = fluids_[ps_.fluid[i]].eos;
                // the ratio is read: its slot keeps the particle's change of internal energy
                ratio[static_cast<std::size_t>(i)] =
                    ps_.mass[i] *
                    (eos.internal_energy(ps_.density[i]) - eos.internal_energy(before));
            }
        Real du = 0.0; // summed in index order: the same bits on any thread count
        for (Index i = 0; i < n; ++i)
            if (ps_.kind[i] == ParticleKind::Fluid)
                du += ratio[static_cast<std::size_t>(i)];
        budget_.work[EnergyBudget::DensityReinit] += du;
        ++density_reinits_;
    }
    std::int64_t density_reinits() const {
        return density_reinits_;
    }

    /// sum_k W(|k| dx) over the regular lattice, k integer (self included).
    Real lattice_number_density() const {
        return lattice_number_density_;
    }

    /// Evaluates every rate at the current state (fills acceleration, drho/dt, dx/dt) and the
    /// stable time step; called by step(), public for tests of the discrete operators.
    void evaluate_rates() {
        if (search_.needs_rebuild(ps_.position))
            search_.build(ps_.position, table_);
        if (active_built_ != search_.builds())
            mark_active();
        update_pressure_and_volume();
        extrapolate_walls();
        // The particle velocity of (10), x_dot_i = sum_j N_j(x_i) v~_j, is summed in the MLS pass
        // as N is computed: N is not kept (8 bytes a pair; docs/performance.md, "Memory").
        const auto fluid_row = [this](Index i) { return ps_.kind[i] == ParticleKind::Fluid; };
        mls_.compute_rows(kernel_, ps_.position, ps_.volume, table_, s_.mls, domain_, active_list_,
                          typename ShapeFunctions::template Interpolation<decltype(fluid_row)>{
                              vel_kin_, xdot_, fluid_row});
        fallback_total_ += mls_.fallback_count;
        if (viscous_)
            rates<true>();
        else
            rates<false>();
        ++evaluations_;
    }

    /// The time step allowed by the acoustic, viscous and force conditions and by the spectral
    /// bound of the dissipative terms (dissipation_rate) at the last evaluated state.
    Real stable_dt() const {
        Real vmax2 = 0.0, amax2 = 0.0, rmax = 0.0;
        const Index n = ps_.size();
#pragma omp parallel for schedule(static) reduction(max : vmax2, amax2, rmax)
        for (Index i = 0; i < n; ++i) {
            if (ps_.kind[i] != ParticleKind::Fluid)
                continue;
            vmax2 = std::max(vmax2, ps_.velocity[i].squaredNorm());
            amax2 = std::max(amax2, acc_[i].squaredNorm());
            rmax = std::max(rmax, Real(dissipation_rate_[i]));
        }
        const Real h = s_.h;
        Real dt = s_.cfl * h / (c_max_ + std::sqrt(vmax2));
        if (amax2 > 0.0)
            dt = std::min(dt, s_.force_cfl * std::sqrt(h / std::sqrt(amax2)));
        for (const auto& f : fluids_)
            if (f.viscosity > 0.0)
                dt = std::min(dt, s_.viscous_cfl * f.eos.rest_density() * h * h / f.viscosity);
        // The discrete dissipative operators (q, the viscous term) can be far stiffer than the
        // continuum estimate above: their spectral radius grows with |grad N|^2 where a fit is
        // nearly degenerate. The midpoint rule is stable on the negative real axis up to 2 / dt;
        // rmax bounds the spectral radius (docs/formulation.md, Sec. 7).
        if (rmax > 0.0)
            dt = std::min(dt, dissipation_step_factor() * s_.viscous_cfl / rmax);
        return std::min(dt, s_.max_dt);
    }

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
    void step(Real dt_cap = std::numeric_limits<Real>::infinity()) {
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
        const Real margin = s_.wall_margin_factor * s_.dx;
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
                    part[step_shift] -=
                        ps_.mass[i] * g_.dot(shift_particle(i, shift_scale, shift_cap));
                if (walls) {
                    Real removed = 0.0;
                    if (push_out_of_walls(i, margin, &removed))
                        ++moved;
                    part[step_push_out] += removed;
                    closest = std::min(closest, walls_.signed_distance(ps_.position[i]));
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

    std::int64_t rejected_steps() const {
        return rejected_;
    }
    /// True when the next step starts from carried rates (PEC after its first step).
    bool carries_rates() const {
        return s_.integrator == TimeIntegrator::Pec && carried_;
    }

    GlobalQuantities<Dim> globals() const {
        GlobalQuantities<Dim> q;
        q.time = time_;
        q.dt = dt_;
        const std::size_t nf = fluids_.size();
        q.mass.assign(nf, 0.0);
        q.volume.assign(nf, 0.0);
        q.front_min.assign(nf, std::numeric_limits<Real>::infinity());
        q.front_max.assign(nf, -std::numeric_limits<Real>::infinity());
        for (Index i = 0; i < ps_.size(); ++i) {
            if (ps_.kind[i] != ParticleKind::Fluid)
                continue;
            const auto f = static_cast<std::size_t>(ps_.fluid[i]);
            const Real m = ps_.mass[i];
            const VecD& v = ps_.velocity[i];
            const VecD& x = ps_.position[i];
            q.kinetic += 0.5 * m * v.squaredNorm();
            q.potential -= m * g_.dot(x);
            q.internal += m * fluids_[f].eos.internal_energy(ps_.density[i]);
            q.momentum += m * v;
            if constexpr (Dim == 2)
                q.angular_momentum += m * (x[0] * v[1] - x[1] * v[0]);
            q.max_speed = std::max(q.max_speed, v.norm());
            q.mass[f] += m;
            q.volume[f] += m / ps_.density[i];
            q.front_min[f] = std::min(q.front_min[f], x[0]);
            q.front_max[f] = std::max(q.front_max[f], x[0]);
        }
        if constexpr (Dim == 3) {
            Vec<3> L = Vec<3>::Zero();
            for (Index i = 0; i < ps_.size(); ++i)
                if (ps_.kind[i] == ParticleKind::Fluid)
                    L += ps_.mass[i] * ps_.position[i].cross(ps_.velocity[i]);
            q.angular_momentum = L.norm();
        }
        return q;
    }

    /// Invariants of the MLS velocity gradient at the last evaluated state, per particle:
    /// divergence, vorticity (z component in 2D, magnitude in 3D) and shear rate
    /// sqrt(2 D':D'). Computed on demand (for output), not in the time loop.
    void velocity_gradient_invariants(std::vector<Real>& divergence, std::vector<Real>& vorticity,
                                      std::vector<Real>& shear_rate) const {
        const Index n = ps_.size();
        divergence.assign(static_cast<std::size_t>(n), 0.0);
        vorticity.assign(static_cast<std::size_t>(n), 0.0);
        shear_rate.assign(static_cast<std::size_t>(n), 0.0);
        if (table_.num_particles() != n || mls_.dN.size() != table_.neighbors.size())
            return;
#pragma omp parallel for schedule(static)
        for (Index i = 0; i < n; ++i) {
            MatD L = MatD::Zero();
            for (PairIndex p = table_.begin(i); p < table_.end(i); ++p)
                L.noalias() +=
                    (vel_kin_[table_.neighbors[p]] - vel_kin_[i]) * grad_N(p).transpose();
            const MatD D = 0.5 * (L + L.transpose());
            const MatD Dd = D - (D.trace() / 3.0) * MatD::Identity();
            divergence[i] = L.trace();
            if constexpr (Dim == 2)
                vorticity[i] = L(1, 0) - L(0, 1);
            else
                vorticity[i] =
                    Vec<3>(L(2, 1) - L(1, 2), L(0, 2) - L(2, 0), L(1, 0) - L(0, 1)).norm();
            shear_rate[i] = std::sqrt(2.0 * Dd.cwiseProduct(Dd).sum());
        }
    }

    // ---- checkpoint / restart (SolverState: everything later steps depend on) ----
    void save_state(SolverState<Dim>& s) const {
        s.particles = ps_;
        s.time = time_;
        s.dt = dt_;
        s.first_dt = first_dt_;
        s.min_dt_seen = min_dt_seen_;
        s.steps = steps_;
        s.evaluations = evaluations_;
        s.wall_corrections = wall_corrections_;
        s.fallback_total = fallback_total_;
        s.rejected_steps = rejected_;
        s.rebuilds_since_sort = rebuilds_since_sort_;
        s.neighbour_builds = search_.builds();
        s.rebuild_reference = search_.rebuild_reference();
        s.energy = budget_;
        s.carried.reset();
        if (carries_rates())
            s.carried = CarriedRates<Dim>{acc_, xdot_, drho_, dissipation_rate_};
    }

    /// Puts a saved state back; the next step() then does what the saved run's next step did.
    /// The particles must be those of this scene (same count), possibly in another order.
    void restore_state(const SolverState<Dim>& s) {
        const Index n = s.particles.size();
        if (n != ps_.size() ||
            (s.neighbour_builds > 0 && static_cast<Index>(s.rebuild_reference.size()) != n))
            throw std::invalid_argument("Simulation::restore_state: the saved state has " +
                                        std::to_string(n) + " particles, the scene " +
                                        std::to_string(ps_.size()));
        ps_ = s.particles;
        time_ = s.time;
        dt_ = s.dt;
        first_dt_ = s.first_dt;
        min_dt_seen_ = s.min_dt_seen;
        steps_ = s.steps;
        evaluations_ = s.evaluations;
        wall_corrections_ = s.wall_corrections;
        fallback_total_ = s.fallback_total;
        rejected_ = s.rejected_steps;
        rebuilds_since_sort_ = s.rebuilds_since_sort;
        budget_ = s.energy;
        // Walls do not move, so the normals of the saved order are those of the positions.
        for (Index i = 0; i < n; ++i)
            wall_normal_[i] = ps_.kind[i] == ParticleKind::Wall && !walls_.empty()
                                  ? walls_.outward_normal(ps_.position[i])
                                  : VecD::Zero();
        search_.restore(s.rebuild_reference, s.neighbour_builds, table_);
        active_built_ = -1; // the active rows belong to the table just rebuilt
        carried_ = false;
        if (s_.integrator == TimeIntegrator::Pec && s.carried.has_value()) {
            if (static_cast<Index>(s.carried->acceleration.size()) != n)
                throw std::invalid_argument(
                    "Simulation::restore_state: the carried rates do not match the particles");
            acc_ = s.carried->acceleration;
            xdot_ = s.carried->particle_velocity;
            drho_ = s.carried->density_rate;
            dissipation_rate_ = s.carried->dissipation_rate;
            carried_ = true;
        }
    }

private:
    // The energy budget's sums (docs/formulation.md, "Energy budget"). The loops that fill them
    // run over blocks of tally_block consecutive rows of their list, each block summed in order
    // by one thread into its own Tally; the blocks are then summed in order: the same bits on
    // any thread count, and 1.5 bytes a particle instead of a row of scratch per particle.
    using Tally = std::array<Real, 6>;
    static constexpr Index tally_block = 64;
    static Index tally_blocks(Index rows) {
        return (rows + tally_block - 1) / tally_block;
    }

    // ---- set-up ----
    void initialise_state() {
        const Index n = ps_.size();
        for (Index i = 0; i < n; ++i) {
            if (ps_.kind[i] == ParticleKind::Fluid &&
                (ps_.fluid[i] < 0 || ps_.fluid[i] >= static_cast<std::int32_t>(fluids_.size())))
                throw std::invalid_argument("Simulation: fluid particle with an unknown fluid id");
        }
        // Wall normals (pointing into the fluid) for the mirrored wall kinematics.
        wall_normal_.assign(static_cast<std::size_t>(n), VecD::Zero());
        if (!walls_.empty())
            for (Index i = 0; i < n; ++i)
                if (ps_.kind[i] == ParticleKind::Wall)
                    wall_normal_[i] = walls_.outward_normal(ps_.position[i]);
        // Hydrostatic start: p = rho0 |g| (height of the fluid's top - height), per fluid.
        const Real gnorm = g_.norm();
        if (s_.hydrostatic_init && gnorm > 0.0) {
            const VecD up = -g_ / gnorm;
            std::vector<Real> top(fluids_.size(), -std::numeric_limits<Real>::infinity());
            for (Index i = 0; i < n; ++i)
                if (ps_.kind[i] == ParticleKind::Fluid)
                    top[ps_.fluid[i]] = std::max(top[ps_.fluid[i]], up.dot(ps_.position[i]));
            for (Index i = 0; i < n; ++i) {
                if (ps_.kind[i] != ParticleKind::Fluid)
                    continue;
                const auto& eos = fluids_[ps_.fluid[i]].eos;
                const Real depth = top[ps_.fluid[i]] + 0.5 * s_.dx - up.dot(ps_.position[i]);
                const Real p = eos.rest_density() * gnorm * depth + eos.background();
                ps_.density[i] = eos.density(p);
                // The mass follows the density so that V = m / rho stays the lattice volume:
                // with m = rho0 V the volumes would disagree with the particle spacing by the
                // hydrostatic compression (about g H / c0^2, 1 % at the bottom at Mach 0.1),
                // and the nodal quadrature of (9) would be out of balance by as much.
                ps_.mass[i] = ps_.density[i] * ps_.volume[i];
            }
        }
        wall_corrections_ = 0;
        enforce_walls();
        wall_corrections_ = 0; // the initial lattice never needs a correction; start the count
        acc_.assign(static_cast<std::size_t>(n), VecD::Zero());
        xdot_.assign(static_cast<std::size_t>(n), VecD::Zero());
        drho_.assign(static_cast<std::size_t>(n), 0.0);
        div_.assign(static_cast<std::size_t>(n), 0.0);
        stress_.assign(static_cast<std::size_t>(n), MatD::Zero());
        if (s_.reconstructed_viscosity > 0.0)
            grad_v_.assign(static_cast<std::size_t>(n), MatD::Zero());
        vel_kin_.assign(static_cast<std::size_t>(n), VecD::Zero());
        // Arrays only some scenes read are not held by the others (docs/performance.md, "Memory").
        if (viscous_)
            mu_.assign(static_cast<std::size_t>(n), 0.0);
        stiff_.assign(static_cast<std::size_t>(n), 0.0f);
        dissipation_rate_.assign(static_cast<std::size_t>(n), 0.0f);
        active_list_.reserve(static_cast<std::size_t>(n));
        fluid_list_.reserve(static_cast<std::size_t>(n));
        if (viscous_ && s_.viscous_operator == ViscousOperator::MorrisNormalised)
            moment_.assign(static_cast<std::size_t>(n), 1.0);
        if (s_.shifting > 0.0)
            grad_c_.assign(static_cast<std::size_t>(n), VecD::Zero());
        tally_active_.assign(static_cast<std::size_t>(tally_blocks(n)), Tally{});
        tally_fluid_.assign(static_cast<std::size_t>(tally_blocks(n)), Tally{});
    }

    // Sorting by cell every few rebuilds keeps neighbours close in memory. Only at the start of
    // a step, where the integrator holds no per-particle state of its own.
    void maybe_reorder() {
        if (s_.reorder_interval <= 0 || !search_.needs_rebuild(ps_.position))
            return;
        if (rebuilds_since_sort_++ % s_.reorder_interval != 0)
            return;
        // In place (no second copy of the particle arrays), with a kept byte array of marks and
        // the search's own permutation: no allocation in the time loop
        // (tests/unit/test_step_allocations.cpp).
        const std::vector<Index>& perm = search_.cell_order(ps_.position);
        ps_.reorder_in_place(perm, reorder_done_);
        ParticleSet<Dim>::permute_in_place(wall_normal_, perm, reorder_done_);
        if (s_.integrator == TimeIntegrator::Pec && carried_) {
            // the carried rates follow their particles; the lists of rows are rebuilt from the
            // new order after the rebuild below (mark_active)
            ParticleSet<Dim>::permute_in_place(acc_, perm, reorder_done_);
            ParticleSet<Dim>::permute_in_place(xdot_, perm, reorder_done_);
            ParticleSet<Dim>::permute_in_place(drho_, perm, reorder_done_);
            ParticleSet<Dim>::permute_in_place(dissipation_rate_, perm, reorder_done_);
        }
        // The table refers to the old order: force a rebuild.
        search_.build(ps_.position, table_);
    }

    // A particle takes part in the rates if it is fluid or a wall particle with fluid within
    // reach of the table; every wall particle in some fluid particle's row is active, so no
    // inactive row is ever read. Refreshed after each neighbour build.
    void mark_active() {
        const Index n = ps_.size();
        active_.assign(static_cast<std::size_t>(n), 0);
#pragma omp parallel for schedule(static)
        for (Index i = 0; i < n; ++i) {
            bool a = ps_.kind[i] == ParticleKind::Fluid;
            for (PairIndex p = table_.begin(i); !a && p < table_.end(i); ++p)
                a = ps_.kind[table_.neighbors[p]] == ParticleKind::Fluid;
            active_[i] = a ? 1 : 0;
        }
        // Index lists of the rows that cost work, so that a static split shares them evenly
        // between threads (capacity reserved at the start: no allocation here). Idle walls get
        // their at-rest values once, here, instead of in every pass.
        active_list_.clear();
        fluid_list_.clear();
        for (Index i = 0; i < n; ++i) {
            if (ps_.kind[i] == ParticleKind::Fluid)
                fluid_list_.push_back(i);
            if (active_[i])
                active_list_.push_back(i);
            else {
                ps_.pressure[i] = 0.0;
                vel_kin_[i].setZero();
                if (viscous_)
                    mu_[i] = 0.0;
            }
            if (ps_.kind[i] != ParticleKind::Fluid) {
                acc_[i].setZero();
                drho_[i] = 0.0;
                xdot_[i].setZero();
            }
        }
        active_built_ = search_.builds();
    }

    void update_pressure_and_volume() {
        const Index m = static_cast<Index>(fluid_list_.size());
#pragma omp parallel for schedule(static)
        for (Index k = 0; k < m; ++k) {
            const Index i = fluid_list_[static_cast<std::size_t>(k)];
            const auto& eos = fluids_[ps_.fluid[i]].eos;
            ps_.pressure[i] = eos.pressure(ps_.density[i]);
            ps_.volume[i] = ps_.mass[i] / ps_.density[i];
        }
    }

    // Wall pressure (Adami et al. 2012, eq. (27)) including gravity (static walls: no wall
    // acceleration), clipped below at the floor; wall velocity for the kinematic terms is the
    // fluid velocity extrapolated to the wall and mirrored: normal part reversed (free slip) or
    // the whole vector reversed (no slip), so that a wall neither drags the first fluid layer
    // nor lets it through (docs/formulation.md, "Walls").
    void extrapolate_walls() {
        // Idle walls (out of reach of every fluid particle) were set at rest with no pressure
        // by mark_active().
        const Index m = static_cast<Index>(active_list_.size());
#pragma omp parallel for schedule(static)
        for (Index k = 0; k < m; ++k) {
            const Index i = active_list_[static_cast<std::size_t>(k)];
            if (ps_.kind[i] == ParticleKind::Fluid) {
                vel_kin_[i] = ps_.velocity[i];
                if (viscous_)
                    mu_[i] = fluids_[ps_.fluid[i]].viscosity;
                continue;
            }
            Real sw = 0.0, sp = 0.0, smu = 0.0;
            VecD srho = VecD::Zero(), sv = VecD::Zero();
            for (PairIndex p = table_.begin(i); p < table_.end(i); ++p) {
                const Index j = table_.neighbors[p];
                if (ps_.kind[j] != ParticleKind::Fluid)
                    continue;
                const VecD r = domain_.displacement(ps_.position[i], ps_.position[j]);
                const Real w = kernel_.value(r.norm());
                sw += w;
                sp += ps_.pressure[j] * w;
                srho += ps_.density[j] * r * w;
                sv += ps_.velocity[j] * w;
                if (viscous_) // an inviscid scene takes no per-pair fluid look-up here
                    smu += fluids_[ps_.fluid[j]].viscosity * w;
            }
            if (sw <= 0.0) {
                ps_.pressure[i] = 0.0;
                vel_kin_[i].setZero();
                if (viscous_)
                    mu_[i] = 0.0;
                continue;
            }
            ps_.pressure[i] = std::max(s_.wall_pressure_floor, (sp + g_.dot(srho)) / sw);
            const VecD v = sv / sw;
            const VecD& nrm = wall_normal_[i];
            if (s_.wall_condition == WallCondition::NoSlip)
                vel_kin_[i] = -v;
            else
                vel_kin_[i] = v - 2.0 * v.dot(nrm) * nrm;
            if (viscous_)
                mu_[i] = smu / sw;
        }
    }

    template <bool Viscous>
    void rates() {
        if (s_.mls.derivative == MlsDerivative::Kernel)
            rate_passes<Viscous, true>();
        else
            rate_passes<Viscous, false>();
    }

    // Plain: the plain-kernel baseline (grad N_j(x_i) = V_j grad W_ij), whose momentum takes
    // the symmetric SPH form (docs/formulation.md, "The plain-kernel baseline").
    template <bool Viscous, bool Plain>
    void rate_passes() {
        const Real h = s_.h;
        const Real alpha = s_.bulk_viscosity;
        // The viscous stress in (11) (nested MLS gradients) or the pairwise Morris term in pass 2.
        const bool mls_viscous = Viscous && s_.viscous_operator == ViscousOperator::Mls;
        const bool morris = Viscous && s_.viscous_operator != ViscousOperator::Mls;
        const bool normalise = Viscous && s_.viscous_operator == ViscousOperator::MorrisNormalised;
        const bool reconstruct = !grad_v_.empty();
        const bool need_L = mls_viscous || reconstruct;
        const Real eta2 = 0.01 * h * h;
        const bool tally = tally_;
        // Pass 1: velocity divergence (and gradient), then the stress of every active particle.
        const Index na = static_cast<Index>(active_list_.size());
#pragma omp parallel for schedule(static)
        for (Index b = 0; b < tally_blocks(na); ++b) {
            Tally part{}; // the energy budget's sums over this block, in order
            const Index k_end = std::min(na, (b + 1) * tally_block);
            for (Index k = b * tally_block; k < k_end; ++k) {
                const Index i = active_list_[static_cast<std::size_t>(k)];
                const VecD vi = vel_kin_[i];
                Real div = 0.0, moment = 0.0, gsum = 0.0;
                MatD L = MatD::Zero(); // L_ab = dv_a / dx_b
                // The energy budget's fluid-only gradient, sum over fluid k of v_k grad N_k(x_i)^T
                // (its trace div_f): sum_i v_i . (force of sigma_j on i) = -V_j sigma_j : L_f,j.
                Real div_f = 0.0;
                MatD L_f = MatD::Zero();
                for (PairIndex p = table_.begin(i); p < table_.end(i); ++p) {
                    if (mls_.dWr[p] == 0) // in the skin, beyond the support: grad N_j = 0
                        continue;
                    const Index j = table_.neighbors[p];
                    const VecD dv =
                        vel_kin_[j] - vi; // sum_j grad N_j = 0: differences cut round-off
                    div += dv.dot(grad_N(p));
                    if (need_L)
                        L.noalias() += dv * grad_N(p).transpose();
                    gsum += grad_N(p).norm();
                    if (tally && ps_.kind[j] == ParticleKind::Fluid) {
                        div_f += vel_kin_[j].dot(grad_N(p));
                        if (mls_viscous)
                            L_f.noalias() += vel_kin_[j] * grad_N(p).transpose();
                    }
                    if constexpr (Viscous) {
                        if (normalise && j != i) {
                            const Real r2 = domain_.displacement(ps_.position[i], ps_.position[j])
                                                .squaredNorm();
                            moment -=
                                ps_.volume[j] * mls_.kernel_gradient(p) * r2 * r2 / (r2 + eta2);
                        }
                    }
                }
                div_[i] = div;
                if (reconstruct)
                    grad_v_[i] = L;
                if (normalise) // at most a factor 2: the half-space value of a flat free surface
                    moment_[i] = std::max(moment / Dim, 0.5);
                Real pq = ps_.pressure[i];
                if (s_.clip_tension && ps_.kind[i] == ParticleKind::Fluid)
                    pq = std::max(pq, 0.0);
                const Real p_clipped = pq;
                Real eta_q = 0.0;
                if (ps_.kind[i] == ParticleKind::Fluid && alpha > 0.0) {
                    const auto& eos = fluids_[ps_.fluid[i]].eos;
                    eta_q = alpha * ps_.density[i] * eos.sound_speed() * h;
                    const Real rate_q = eta_q * gsum * gsum / ps_.density[i];
                    const Real cap = c_max_ / (s_.cfl * h);
                    if (rate_q > cap)
                        eta_q *= cap / rate_q;
                    pq += -eta_q * div;
                }
                MatD sigma = -pq * MatD::Identity();
                if (mls_viscous) {
                    const MatD D = 0.5 * (L + L.transpose());
                    sigma += 2.0 * mu_[i] * (D - (D.trace() / 3.0) * MatD::Identity());
                }
                stress_[i] = sigma;
                if (tally) {
                    // Power of each part of sigma_i on the fluid, and the compression work of (8)
                    // against the pressure work of (9) (zero where the two are adjoint).
                    const Real V = ps_.volume[i], p = ps_.pressure[i];
                    if (ps_.kind[i] == ParticleKind::Fluid) {
                        part[rate_bulk] += V * (-eta_q * div) * div_f;
                        part[rate_clip] += V * (p_clipped - p) * div_f;
                        part[rate_pressure] += V * p * (div_f - div);
                    } else {
                        part[rate_pressure] += V * p * div_f;
                    }
                    Real phys = 0.0;
                    if (mls_viscous) {
                        const MatD D = 0.5 * (L + L.transpose());
                        const MatD tau = 2.0 * mu_[i] * (D - (D.trace() / 3.0) * MatD::Identity());
                        phys = -V * tau.cwiseProduct(L_f).sum();
                    }
                    part[rate_physical] += phys;
                }
                // The nested (MLS of MLS) dissipative terms of this row, q and 2 mu D', move the
                // force on a neighbour by at most V_i eta_i |grad N_k(x_i)| |grad N_n(x_i)| per
                // unit velocity of neighbour k, with eta_i = alpha rho c0 h for q and 4 mu / 3 for
                // 2 mu D' (the norm of v -> 2 mu D'(v g^T) n is at most 4/3 mu |v||g||n|): V_i
                // eta_i sum_k |grad N_k(x_i)| is this row's share of the Gershgorin bound of their
                // spectral radius (stable_dt, docs/formulation.md, Sec. 7).
                Real eta = mls_viscous ? (4.0 / 3.0) * mu_[i] : 0.0;
                eta += eta_q;
                stiff_[i] = static_cast<float>(ps_.volume[i] * eta * gsum);
            }
            tally_active_[static_cast<std::size_t>(b)] = part;
        }
        // Pass 2: momentum (9), mass (8) with density diffusion, fluid only (the motion (10) is in
        // the MLS pass).
        const Real delta = s_.density_diffusion;
        const Real alpha_av = s_.artificial_viscosity, alpha_rec = s_.reconstructed_viscosity;
        const bool viscosity = alpha_av > 0.0 || alpha_rec > 0.0;
        const bool shift = s_.shifting > 0.0;
        const Real inv_w_dx = shift ? 1.0 / kernel_.value(s_.dx) : 1.0; // no division a pair
        // (Wall rows keep the zero rates mark_active() gave them.)
        const Index nf = static_cast<Index>(fluid_list_.size());
#pragma omp parallel for schedule(static)
        for (Index b = 0; b < tally_blocks(nf); ++b) {
            Tally part{}; // the energy budget's sums over this block, in order
            const Index k_end = std::min(nf, (b + 1) * tally_block);
            for (Index k = b * tally_block; k < k_end; ++k) {
                const Index i = fluid_list_[static_cast<std::size_t>(k)];
                if (k + 1 < nf) // the next row's, while this one is summed
                    prefetch_transposed_grad_N(fluid_list_[static_cast<std::size_t>(k) + 1]);
                VecD f = VecD::Zero(), gc = VecD::Zero();
                Real diff = 0.0, csum = shift ? ps_.volume[i] * kernel_.value(0.0) : 0.0;
                Real rate =
                    0.0; // Gershgorin bound of the dissipative terms' spectral radius, times m_i
                Real power_av = 0.0, power_visc = 0.0;      // the energy budget's, if tally
                [[maybe_unused]] VecD g_row = VecD::Zero(); // Plain: sum_j V_j grad N_i(x_j)
                const std::int32_t fi = ps_.fluid[i];
                const auto& eos = fluids_[fi].eos;
                const Real rho_i = ps_.density[i];
                const Real c2 = eos.sound_speed() * eos.sound_speed();
                for (PairIndex p = table_.begin(i); p < table_.end(i); ++p) {
                    if (mls_.dWr[p] == 0) // in the skin: N, grad N and grad W all vanish
                        continue;
                    const Index j = table_.neighbors[p];
                    // m_i dv_i/dt = -sum_j V_j sigma_j grad N_i(x_j): grad N_i(x_j) is in row j.
                    const VecD gn_ij = grad_N(table_.transposed(p, j));
                    if constexpr (Plain) {
                        // m_i dv_i/dt = sum_j V_i V_j (sigma_i + sigma_j) grad_i W_ij: the pair
                        // forces are antisymmetric, as the consistent MLS gradients make them in
                        // (9)
                        f.noalias() -= ps_.volume[j] * ((stress_[j] + stress_[i]) * gn_ij);
                        g_row += ps_.volume[j] * gn_ij;
                    } else {
                        f.noalias() -= ps_.volume[j] * (stress_[j] * gn_ij);
                    }
                    rate += stiff_[j] * gn_ij.norm();
                    if (j == i || (!viscosity && delta <= 0.0 && !morris && !shift))
                        continue;
                    // The pairwise terms share one displacement and the kernel gradient (and, for
                    // the shifting, the kernel value) of the MLS pass.
                    const VecD r = domain_.displacement(ps_.position[i], ps_.position[j]);
                    const Real r2 = r.squaredNorm();
                    if (!(r2 > 0.0)) // coincident particles: no direction
                        continue;
                    const Real dwr = mls_.kernel_gradient(p);
                    const VecD gw = dwr * r; // grad_i W_ij
                    const bool wall = ps_.kind[j] != ParticleKind::Fluid;
                    // One division for 1 / (r2 + eta2), which the pairwise terms share, and the
                    // viscosity's 1 / (rho_i + rho_j) (a wall neighbour has i's density): the loop
                    // waited on the divide unit.
                    const Real rho_sum = rho_i + (wall ? rho_i : ps_.density[j]);
                    const Real inv_r2_rho = 1.0 / ((r2 + eta2) * rho_sum);
                    const Real inv_r2 = rho_sum * inv_r2_rho;
                    if (viscosity) {
                        // Monaghan (1992) artificial viscosity without the approaching-pairs
                        // switch: a pairwise, antisymmetric, central force, so linear and angular
                        // momentum are kept; acting on receding pairs too, it also damps the shear
                        // between particle layers that consistent MLS gradients do not see. The
                        // reconstructed part acts on the jump left after the linear reconstruction
                        // (Frontiere et al. 2017); on an order-0 fallback row (spray) the gradient
                        // is not consistent and it acts on the whole nodal jump. a vr is alpha_av
                        // vr + alpha_rec vr_rec (written so that the run without the reconstruction
                        // keeps its bits)
                        Real vr = (vel_kin_[i] - vel_kin_[j]).dot(r), a = alpha_av;
                        if (reconstruct) {
                            Real vr_rec = vr;
                            if (!mls_.fallback[static_cast<std::size_t>(i)] &&
                                !mls_.fallback[static_cast<std::size_t>(j)])
                                vr_rec -= reconstructed_jump(r, grad_v_[i], grad_v_[j]);
                            vr = alpha_av * vr + alpha_rec * vr_rec;
                            a = 1.0;
                        }
                        const Real c_j =
                            wall ? eos.sound_speed() : fluids_[ps_.fluid[j]].eos.sound_speed();
                        // -a (c_i + c_j) / 2 h v_ij . r_ij / (r2 + eta2) / ((rho_i + rho_j) / 2)
                        const Real pi_ij = -a * (eos.sound_speed() + c_j) * h * vr * inv_r2_rho;
                        const Real m_j = wall ? rho_i * ps_.volume[j] : ps_.mass[j];
                        f.noalias() -= (ps_.mass[i] * m_j * pi_ij) * gw;
                        if (tally)
                            power_av -= (ps_.mass[i] * m_j * pi_ij) * gw.dot(vel_kin_[i]);
                    }
                    if (morris) {
                        // Morris et al. (1997), eq. (8), times m_i: m_i m_j / (rho_i rho_j) = V_i
                        // V_j, symmetric in i, j like (mu_i + mu_j) and x_ij . grad_i W_ij = dW/dr
                        // |x_ij|, so the pair force is antisymmetric (linear momentum kept) but
                        // along v_ij, not x_ij (angular momentum not kept exactly). dW/dr < 0: the
                        // force pulls v_i towards v_j. A wall neighbour enters with its volume, its
                        // extrapolated mu_ and its mirrored velocity (no slip: -v~, so the wall
                        // surface is at rest).
                        Real k =
                            ps_.volume[i] * ps_.volume[j] * (mu_[i] + mu_[j]) * dwr * r2 * inv_r2;
                        if (normalise) // symmetric in i, j for fluid pairs; a wall row's moment is
                                       // truncated by the wall's outer edge: i's alone is used
                            k *= wall ? 1.0 / moment_[i] : 2.0 / (moment_[i] + moment_[j]);
                        f.noalias() += k * (vel_kin_[i] - vel_kin_[j]);
                        if (tally)
                            power_visc += k * (vel_kin_[i] - vel_kin_[j]).dot(vel_kin_[i]);
                        rate += 2.0 * std::abs(k); // the diagonal and the neighbour's entry
                    }
                    if (shift) {
                        // W from the pair's distance, not kept from the MLS pass: 4 bytes a pair
                        // that would take the default scheme over its 1 KiB a particle. Rounded
                        // as the MLS pass kept it, so that the results keep their bits.
                        const Real w = Real(KernelPairReal(kernel_.value(std::sqrt(r2))));
                        const Real q = w * inv_w_dx, q2 = q * q;
                        csum += ps_.volume[j] * w;
                        gc.noalias() += (ps_.volume[j] * (1.0 + 0.2 * q2 * q2)) * gw;
                    }
                    const bool same = !multi_fluid_ || ps_.fluid[j] == fi;
                    if (delta > 0.0 && !wall && (same || s_.density_diffusion_interfaces)) {
                        // Molteni & Colagrossi (2009) / Antuono et al. (2010) diffusion,
                        // hydrostatic part removed (drho_H = rho0 g . r / c0^2), symmetric kernel
                        // gradient.
                        Real rho_j = ps_.density[j];
                        Real rho0_h = eos.rest_density();
                        if (!same) {
                            // Across an interface the density jumps but the pressure does not: j
                            // enters as the density fluid i would have at j's pressure, and the
                            // hydrostatic part takes the mean of the two rest densities. Without
                            // this a particle caught inside the other fluid cannot relax its
                            // pressure (measured: a 1000 kg/m3 particle squeezed to 244 kPa in a
                            // corner of 2000 kg/m3 fluid at 0 Pa, then shot out at 33 m/s).
                            const auto& eos_j = fluids_[ps_.fluid[j]].eos;
                            const Real p_j = std::max(ps_.pressure[j],
                                                      eos.background() - 0.5 * eos.bulk_modulus());
                            rho_j = eos.density(p_j);
                            rho0_h = 0.5 * (rho0_h + eos_j.rest_density());
                        }
                        const Real drh = rho0_h * g_.dot(-r) / c2; // rho_H,j - rho_H,i
                        const Real psi = 2.0 * ((rho_j - rho_i) - drh);
                        diff += psi * ps_.volume[j] * (-r).dot(gw) * inv_r2;
                    }
                }
                // Plain: sigma_i's share, |sum_j V_j grad N_i(x_j)| eta_i sum_k |grad N_k(x_i)|
                if constexpr (Plain)
                    rate += stiff_[i] / ps_.volume[i] * g_row.norm();
                acc_[i] = f / ps_.mass[i] + g_;
                dissipation_rate_[i] = static_cast<float>(rate / ps_.mass[i]);
                drho_[i] = -rho_i * div_[i] + delta * h * eos.sound_speed() * diff;
                if (shift) // a truncated support (free surface): no shift, it would push outwards
                    grad_c_[i] = csum < 0.9 ? VecD::Zero() : gc;
                if (tally) {
                    part[rate_artificial] += power_av;
                    part[rate_physical] += power_visc;
                    part[rate_diffusion] += ps_.mass[i] * ps_.pressure[i] / (rho_i * rho_i) *
                                            (delta * h * eos.sound_speed() * diff);
                    // Plain: sigma_i's own share, -v_i . sigma_i sum_j V_j grad N_i(x_j), is not
                    // split into its parts
                    if constexpr (Plain)
                        part[rate_pressure] -= vel_kin_[i].dot(stress_[i] * g_row);
                }
            }
            tally_fluid_[static_cast<std::size_t>(b)] = part;
        }
    }

    // Frontiere, Raskin & Owen (2017), "CRKSPH - A Conservative Reproducing Kernel Smoothed
    // Particle Hydrodynamics Scheme", J. Comput. Phys. 332, 160, Sec. 2.4: the velocities of i and
    // j extrapolated to their midpoint with their own gradients, v_i - phi L_i r / 2 and
    // v_j + phi L_j r / 2 (r = x_i - x_j), so that the viscosity sees only the part of v_ij . r a
    // linear field does not explain. Returns phi (L_i + L_j) r . r / 2, the part removed. phi is
    // van Leer's limiter of the ratio of the two gradients projected on r: 1 where they agree,
    // 0 where they disagree in sign (a shock or a kink: the full nodal jump acts). Symmetric in
    // i and j, so the pair force stays antisymmetric and central. (Their close-pair rule, which
    // restores the nodal jump for pairs closer than the spacing, is not needed here: the nodal
    // artificial viscosity acts on every pair.)
    static Real reconstructed_jump(const VecD& r, const MatD& Li, const MatD& Lj) {
        const Real gi = r.dot(Li * r), gj = r.dot(Lj * r);
        if (!(gi * gj > 0.0))
            return 0.0;
        const Real x = std::abs(gi) < std::abs(gj) ? gi / gj : gj / gi; // in (0, 1]
        const Real phi = 4.0 * x / ((1.0 + x) * (1.0 + x));
        return 0.5 * phi * (gi + gj);
    }

    // Particle shifting (see the header): grad C of the half-step evaluation, the velocity of the
    // new state; the fields are not corrected for the shift (docs/formulation.md, Sec. 7).
    // scale = A h dt, cap = the largest shift (step() calls it in its corrector loop).
    // Returns the shift.
    VecD shift_particle(Index i, Real scale, Real cap) {
        VecD dr = -(scale * ps_.velocity[i].norm()) * grad_c_[i];
        const Real len = dr.norm();
        if (len > cap)
            dr *= cap / len;
        ps_.position[i] = domain_.wrap(ps_.position[i] + dr);
        return dr;
    }

    // ---- the energy budget (docs/formulation.md, "Energy budget") ----
    // The midpoint evaluation fills the rate_ slots of the block sums (powers, W), which
    // add_rate_tally() adds up before the corrector reuses the fluid blocks for the step_ slots
    // (J).
    static constexpr int rate_bulk = 0, rate_clip = 1, rate_pressure = 2, rate_physical = 3,
                         rate_artificial = 4, rate_diffusion = 5;
    static constexpr int step_motion = 0, step_integration = 1, step_clip = 2, step_shift = 3,
                         step_push_out = 4;

    // Adds the block sums of a loop over `rows` rows to s, block by block in order (the same
    // bits on any thread count).
    static void add_blocks(Tally& s, const std::vector<Tally>& blocks, std::size_t rows) {
        const auto nb = static_cast<std::size_t>(tally_blocks(static_cast<Index>(rows)));
        for (std::size_t b = 0; b < nb; ++b)
            for (std::size_t k = 0; k < s.size(); ++k)
                s[k] += blocks[b][k];
    }

    void add_rate_tally(Real dt) {
        Tally s{};
        add_blocks(s, tally_active_, active_list_.size()); // pass 1: every active row
        add_blocks(s, tally_fluid_, fluid_list_.size());   // pass 2: the fluid rows
        auto& w = budget_.work;
        w[EnergyBudget::BulkViscosity] += dt * s[rate_bulk];
        w[EnergyBudget::TensionClip] += dt * s[rate_clip];
        w[EnergyBudget::Pressure] += dt * s[rate_pressure];
        w[EnergyBudget::PhysicalViscosity] += dt * s[rate_physical];
        w[EnergyBudget::ArtificialViscosity] += dt * s[rate_artificial];
        w[EnergyBudget::DensityDiffusion] += dt * s[rate_diffusion];
    }

    // The corrector's share of fluid particle i from the midpoint state: gravity's work with v
    // against the potential energy's change with x_dot, and the time-integration error, E's
    // change over the step less dt times the midpoint power (kinetic: m dt (v_bar - v_half) . a;
    // internal: the change of e over the step by Simpson's rule on p / rho^2, exact to
    // O(drho^5), less dt (p / rho^2) drho/dt at the midpoint), and the density floor's change of
    // the internal energy.
    void tally_step(Index i, Real dt, Tally& t) const {
        const Real m = ps_.mass[i];
        const VecD& vh = ps_.velocity[i];
        const VecD v1 = v0_[i] + dt * acc_[i];
        const auto& eos = fluids_[ps_.fluid[i]].eos;
        const Real r0 = rho0_[i], rh = ps_.density[i], r1 = r0 + dt * drho_[i];
        const Real rm = 0.5 * (r0 + r1);
        auto f = [&eos](Real r) { return eos.pressure(r) / (r * r); };
        const Real du = m * (r1 - r0) / 6.0 * (f(r0) + 4.0 * f(rm) + f(r1));
        t[step_motion] += dt * m * g_.dot(vh - xdot_[i]);
        t[step_integration] += m * dt * (0.5 * (v0_[i] + v1) - vh).dot(acc_[i]) + du -
                               dt * m * ps_.pressure[i] / (rh * rh) * drho_[i];
        const Real rb = bounded_density(i, r1);
        if (rb != r1)
            t[step_clip] += m * (eos.internal_energy(rb) - eos.internal_energy(r1));
    }

    void add_step_tally() {
        Tally s{};
        add_blocks(s, tally_fluid_, fluid_list_.size()); // the corrector's loop
        auto& w = budget_.work;
        w[EnergyBudget::Motion] += s[step_motion];
        w[EnergyBudget::TensionClip] += s[step_clip];
        w[EnergyBudget::Shifting] += s[step_shift];
        w[EnergyBudget::PushOut] += s[step_push_out];
        budget_.time_integration += s[step_integration];
    }

    // The state of the fluid particles at the start of the step, which the predictor, the
    // corrector and a rejected step start from (walls do not change within a step).
    //
    // The loops that update the fluid particles (this one, the predictor, the corrector) run
    // over the fluid list with a static split, as pass 2 of rates() does: each thread then
    // updates the particles whose rates it has just written, in its own core's cache. Split
    // over all particles instead, a wall-interleaved index range put many of them on the other
    // thread, and the predictor took longer on two threads than on one (docs/performance.md).
    void keep_start_of_step() {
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

    void restore_start_of_step() {
        const Index nf = static_cast<Index>(fluid_list_.size());
#pragma omp parallel for schedule(static)
        for (Index k = 0; k < nf; ++k) {
            const Index i = fluid_list_[static_cast<std::size_t>(k)];
            ps_.position[i] = x0_[i];
            ps_.velocity[i] = v0_[i];
            ps_.density[i] = rho0_[i];
        }
    }

    // Without tension (clip_tension) a liquid cannot expand below the density of zero gauge
    // pressure: an expanding splash would otherwise keep losing density, and when it rejoins
    // the bulk its inflated volume V = m / rho would kick its neighbours through (9).
    Real bounded_density(Index i, Real rho) const {
        if (!s_.clip_tension)
            return rho;
        return std::max(rho, rho_floor_[static_cast<std::size_t>(ps_.fluid[i])]);
    }

    // The predictor from the start of the step with the rates at its start (the last evaluation).
    // The wall push-out is done in the same loop (as in the corrector).
    void advance(Real dt) {
        const bool walls = !walls_.empty();
        const Real margin = s_.wall_margin_factor * s_.dx;
        std::int64_t moved = 0;
        const Index nf = static_cast<Index>(fluid_list_.size());
#pragma omp parallel for schedule(static) reduction(+ : moved)
        for (Index k = 0; k < nf; ++k) {
            const Index i = fluid_list_[static_cast<std::size_t>(k)];
            ps_.velocity[i] = v0_[i] + dt * acc_[i];
            ps_.density[i] = bounded_density(i, rho0_[i] + dt * drho_[i]);
            ps_.position[i] = domain_.wrap(x0_[i] + dt * xdot_[i]);
            if (walls && push_out_of_walls(i, margin))
                ++moved;
        }
        wall_corrections_ += moved;
    }

    // The no-penetration guarantee: a fluid particle closer than margin to a wall surface is
    // put back at distance margin and its velocity component into the wall removed.
    void enforce_walls() {
        if (walls_.empty())
            return;
        const Real margin = s_.wall_margin_factor * s_.dx;
        const Index n = ps_.size();
        std::int64_t moved = 0;
#pragma omp parallel for schedule(static) reduction(+ : moved)
        for (Index i = 0; i < n; ++i)
            if (ps_.kind[i] == ParticleKind::Fluid && push_out_of_walls(i, margin))
                ++moved;
        wall_corrections_ += moved;
    }

    // The push-out of one fluid particle (the predictor's and corrector's loops, and
    // enforce_walls() for the initial lattice); true if it was moved.
    // With energy, the energy it changes: -m g . dx of the move and -m (v . n)^2 / 2 of the
    // velocity into the wall.
    bool push_out_of_walls(Index i, Real margin, Real* energy = nullptr) {
        VecD& x = ps_.position[i];
        const VecD before = x;
        if (!walls_.push_out(x, margin))
            return false;
        const VecD nrm = walls_.outward_normal(x);
        const Real vn = ps_.velocity[i].dot(nrm);
        if (vn < 0.0)
            ps_.velocity[i] -= vn * nrm;
        if (energy)
            *energy = -ps_.mass[i] * (g_.dot(x - before) + (vn < 0.0 ? 0.5 * vn * vn : 0.0));
        return true;
    }

    void check_dt(Real dt) {
        if (steps_ == 0 && first_dt_ == 0.0)
            first_dt_ = dt;
        const Real floor = s_.min_dt > 0.0 ? s_.min_dt : 1e-6 * first_dt_;
        if (!(dt > floor) || !std::isfinite(dt)) {
            std::ostringstream os;
            os << "time step collapsed at t = " << time_ << " (step " << steps_ << "): dt = " << dt
               << " below the floor " << floor << "; " << describe_worst_acceleration()
               << describe_stiffest();
            throw SimulationError(os.str());
        }
    }

    // The fluid particle with the largest value(i) above `above` (the first of equals), or -1.
    template <class Value>
    Index fluid_argmax(Value&& value, Real above, Real& largest) const {
        Index worst = -1;
        largest = above;
        for (Index i = 0; i < ps_.size(); ++i)
            if (ps_.kind[i] == ParticleKind::Fluid && value(i) > largest) {
                largest = value(i);
                worst = i;
            }
        return worst;
    }

    std::string describe_worst_acceleration() const {
        Real amax = 0.0;
        const Index worst = fluid_argmax([&](Index i) { return acc_[i].norm(); }, -1.0, amax);
        if (worst < 0)
            return "no fluid particle";
        std::ostringstream os;
        os << "largest acceleration " << amax << " m/s2 at particle id " << ps_.id[worst] << " at ("
           << ps_.position[worst].transpose() << ")";
        return os.str();
    }

    // The particle whose dissipative terms limit the step most (stable_dt), if they limit it.
    std::string describe_stiffest() const {
        Real rmax = 0.0;
        const Index worst =
            fluid_argmax([&](Index i) { return Real(dissipation_rate_[i]); }, 0.0, rmax);
        if (worst < 0)
            return "";
        std::ostringstream os;
        os << "; the dissipative terms (bulk and shear viscosity) allow dt = "
           << dissipation_step_factor() * s_.viscous_cfl / rmax << ", set by particle id "
           << ps_.id[worst] << " at (" << ps_.position[worst].transpose() << ") with "
           << table_.row_size(worst) << " neighbours"
           << (mls_.fallback[worst] ? " (order-0 fallback)" : "");
        return os.str();
    }

    bool state_is_finite(Index i) const {
        return ps_.position[i].allFinite() && ps_.velocity[i].allFinite() &&
               std::isfinite(ps_.density[i]) && ps_.density[i] > 0.0;
    }

    void check_state() const {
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

    // sum_k W(|k| dx) over the integer offsets k within the support, once at construction.
    Real lattice_kernel_sum() const {
        const int m = static_cast<int>(std::ceil(kernel_.support_radius() / s_.dx));
        Real sum = 0.0;
        std::array<int, Dim> k;
        k.fill(-m);
        for (;;) {
            Real r2 = 0.0;
            for (int d = 0; d < Dim; ++d)
                r2 += Real(k[d]) * Real(k[d]);
            sum += kernel_.value(s_.dx * std::sqrt(r2));
            int d = 0;
            while (d < Dim && ++k[d] > m)
                k[d++] = -m;
            if (d == Dim)
                break;
        }
        return sum;
    }

    // Rates pass 2 reads grad N_i(x_j) of each pair of row i from row j: one cache line a pair,
    // in an order the hardware prefetcher does not follow. Once grad N outgrows the 512-KB L2
    // (1.3 MB at the headline case's 3418 particles, 3.7 MB at 1e4, 40 MB at 1e5) those loads
    // wait on L3 or memory, and the loop's other work is too long for the core to run ahead to
    // them; asking for a row's lines one row early hides most of the wait (docs/performance.md,
    // "Speed: branch perf4").
    void prefetch_transposed_grad_N(Index i) const {
        for (PairIndex p = table_.begin(i); p < table_.end(i); ++p) {
            const auto& line = mls_.dN[static_cast<std::size_t>(table_.transposed(p))];
#if defined(__x86_64__) || defined(__i386__)
            // GCC 12 deletes this loop when it holds nothing but __builtin_prefetch (measured:
            // not one prefetch instruction left in the library); an asm statement it keeps.
            asm volatile("prefetcht0 %0" : : "m"(line));
#else
            __builtin_prefetch(&line);
#endif
        }
    }

    // grad N of pair p in double (the shape functions may store float: ShapeReal).
    VecD grad_N(PairIndex p) const {
        return mls_.dN[static_cast<std::size_t>(p)].template cast<Real>();
    }

    ParticleSet<Dim> ps_;
    WallGeometry<Dim> walls_;
    Domain<Dim> domain_;
    std::vector<FluidMaterial> fluids_;
    SolverSettings s_;
    Kernel kernel_;
    NeighborSearch<Dim> search_;
    NeighborTable table_;
    ShapeFunctions mls_;
    VecD g_ = VecD::Zero();
    bool viscous_ = false, multi_fluid_ = false;
    Real c_max_ = 0.0;

    std::vector<VecD> acc_, xdot_, vel_kin_, wall_normal_;
    std::vector<std::uint8_t> active_;
    std::vector<Index> active_list_, fluid_list_; ///< rebuilt with active_, in index order
    Real wall_distance_after_step_ = std::numeric_limits<Real>::infinity();
    std::vector<Real> rho_floor_; ///< per fluid: the density of zero gauge pressure
    std::int64_t active_built_ = -1;
    std::vector<Real> drho_, div_, mu_;
    // In float: bounds for the step need no more digits, and the memory budget per particle is
    // tight (MemoryAccount.BytesPerParticleAndPairFromTheLayout).
    std::vector<float> stiff_;            ///< per row: V eta sum_k |grad N_k| of the nested terms
    std::vector<float> dissipation_rate_; ///< per fluid particle: bound of the dissipative rates
    std::vector<Real> moment_; ///< second moment of the kernel gradient (MorrisNormalised)
    std::vector<VecD> grad_c_; ///< gradient of the kernel sum for the shifting
    std::vector<MatD> stress_;
    std::vector<MatD> grad_v_; ///< MLS velocity gradient, kept for the reconstructed viscosity
    std::vector<VecD> x0_, v0_;
    std::vector<Real> rho0_;
    std::vector<std::uint8_t> reorder_done_; ///< the cell sort's in-place permutation marks

    Real time_ = 0.0, dt_ = 0.0, first_dt_ = 0.0;
    Real min_dt_seen_ = std::numeric_limits<Real>::infinity();
    std::int64_t steps_ = 0, evaluations_ = 0, wall_corrections_ = 0, fallback_total_ = 0;
    std::int64_t rebuilds_since_sort_ = 0, rejected_ = 0, density_reinits_ = 0;
    std::vector<Real> reinit_ratio_; // reinit_density's buffer, kept so the step does not allocate
    std::vector<Tally> tally_active_, tally_fluid_; ///< block sums of pass 1 / of the fluid rows

    bool tally_ = false;   ///< the evaluation fills the rate_ slots
    bool carried_ = false; ///< acc_, xdot_, drho_, dissipation_rate_ hold the last midpoint's
    EnergyBudget budget_;
    Real lattice_number_density_ = 0.0; // sum_k W(|k| dx): fixed by the kernel and dx
};

} // namespace mlsph
