#pragma once
// MLSPH time integration of Cueto-Felgueroso, Colominas, Mosqueira, Navarrina & Casteleiro,
// "Modelling free-surface flows by a Galerkin based SPH formulation" (2004):
//   mass (8)      drho_i/dt = -rho_i sum_j v_j . grad N_j(x_i)              (+ delta-SPH term)
//   momentum (9)  m_i dv_i/dt = -sum_j V_j sigma_j grad N_i(x_j) + m_i g   (sign: see docs)
//   motion (10)   dx_i/dt = sum_j v_j N_j(x_i)
//   stress (11)   sigma = -(p + q) I + 2 mu (D - tr(D)/3 I),  q = -alpha rho c0 h div v
// or, with viscous_operator = Morris, the viscous part of (11) replaced by the pairwise
// Laplacian of Morris, Fox & Zhu (1997) (terms/morris_viscosity.hpp);
//   EOS (12)      gauge Tait form (TaitEos)
// with the stabilisation terms of terms/ (bulk viscosity, pairwise viscosity, density
// diffusion, particle shifting), fixed wall particles that take part in the MLS fits
// (wall_model.hpp, Adami, Hu & Adams 2012) and Monaghan's predictor-corrector (integrator.hpp).
// Every loop gathers into the particle it updates, so results do not depend on the thread
// count. docs/formulation.md derives every term and sign.
// The house (docs/architecture.md): this class owns the state and runs an evaluation; the
// terms of the scheme are units under terms/, listed by the schemes (schemes.hpp) and run by the
// fused passes (rate_passes.hpp); the walls are a wall model (wall_model.hpp); the per-particle
// arrays are a registry (fields.hpp); the integrator is integrator.hpp and what the state says
// is diagnostics.hpp.
#include "mlsph/case/case_spec.hpp"
#include "mlsph/core/domain.hpp"
#include "mlsph/core/particle_set.hpp"
#include "mlsph/geometry/scene.hpp"
#include "mlsph/mls/mls_shape_functions.hpp"
#include "mlsph/neighbors/neighbor_search.hpp"
#include "mlsph/physics/tait_eos.hpp"
#include "mlsph/solver/energy_budget.hpp"
#include "mlsph/solver/fields.hpp"
#include "mlsph/solver/schemes.hpp"
#include "mlsph/solver/solver_settings.hpp"
#include "mlsph/solver/solver_state.hpp"
#include "mlsph/solver/wall_model.hpp"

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

template <int Dim, class Kernel, class Walls = FixedWallModel<Dim>>
class Simulation;

// The diagnostics (diagnostics.hpp), which the members of the same names forward to.
template <int Dim, class Kernel, class Walls>
GlobalQuantities<Dim> globals(const Simulation<Dim, Kernel, Walls>& sim);
template <int Dim, class Kernel, class Walls>
void velocity_gradient_invariants(const Simulation<Dim, Kernel, Walls>& sim,
                                  std::vector<Real>& divergence, std::vector<Real>& vorticity,
                                  std::vector<Real>& shear_rate);
template <int Dim, class Kernel, class Walls>
void number_density_ratio(Simulation<Dim, Kernel, Walls>& sim, std::vector<Real>& ratio);
template <int Dim, class Kernel, class Walls>
Real min_wall_distance(const Simulation<Dim, Kernel, Walls>& sim);
template <int Dim, class Kernel, class Walls>
std::string describe_worst_acceleration(const Simulation<Dim, Kernel, Walls>& sim);
template <int Dim, class Kernel, class Walls>
std::string describe_stiffest(const Simulation<Dim, Kernel, Walls>& sim);

template <int Dim, class Kernel, class Walls>
class Simulation : private SolverFields<Dim> {
    using Fields = SolverFields<Dim>;
    // The registry's arrays under the names the solver's code uses.
    using Fields::acc_, Fields::xdot_, Fields::vel_kin_, Fields::wall_normal_, Fields::active_;
    using Fields::drho_, Fields::div_, Fields::mu_, Fields::stiff_, Fields::dissipation_rate_;
    using Fields::moment_, Fields::grad_c_, Fields::stress_, Fields::grad_v_;
    using Fields::x0_, Fields::v0_, Fields::rho0_, Fields::reorder_done_, Fields::reinit_ratio_;
    using Fields::tally_active_, Fields::tally_fluid_;

public:
    using VecD = Vec<Dim>;
    using MatD = Mat<Dim>;
    using WallModel = Walls;

    Simulation(Scene<Dim> scene, std::vector<FluidMaterial> fluids, SolverSettings settings)
        : ps_(std::move(scene.particles)), walls_(std::move(scene.walls), settings),
          domain_(scene.domain), fluids_(std::move(fluids)), s_(settings), kernel_(settings.h),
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
    const WallGeometry<Dim>& walls() const { return walls_.geometry(); }
    const Walls& wall_model() const { return walls_; }
    VecD gravity() const { return g_; }
    /// The velocity the kinematic terms see: the fluid's, mirrored on walls (wall_model.hpp).
    const std::vector<VecD>& kinematic_velocity() const { return vel_kin_; }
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
    /// The last evaluation's per-particle rates and stress (the terms' outputs, for tests).
    const std::vector<Real>& density_rate() const { return drho_; }
    const std::vector<Real>& velocity_divergence() const { return div_; }
    const std::vector<MatD>& stress() const { return stress_; }
    const std::vector<VecD>& shifting_gradient() const { return grad_c_; }
    /// The load the fluid puts on wall particle w through the stress term of (9), at the last
    /// evaluation (the wall model's load: wall_model.hpp).
    VecD wall_load(Index w) const {
        return walls_.load(w, ps_, fields(), table_, mls_,
                           s_.mls.derivative == MlsDerivative::Kernel);
    }
    /// The step limit of the dissipative terms is dt <= dissipation_step_factor() viscous_cfl /
    /// rate (terms/dissipative_bound.hpp): the midpoint rule's factor, scaled by the integrator's
    /// interval on the negative real axis (half for PEC).
    Real dissipation_step_factor() const {
        return DissipativeBound<false>::step_factor *
               real_axis_stability_limit(s_.integrator) /
               real_axis_stability_limit(TimeIntegrator::Midpoint);
    }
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

    /// Evaluates the rates with the terms of SchemeT alone (a one-term scheme in the unit tests
    /// of the terms): what evaluate_rates() does with the scene's scheme.
    template <class SchemeT>
    void evaluate_rates_with() {
        prepare_evaluation();
        rate_passes<SchemeT>();
        ++evaluations_;
    }

    /// Bytes held by the solver's arrays (capacities), by owner: what a run's memory is made
    /// of (docs/performance.md, "Memory").
    struct MemoryItem {
        const char* name;
        std::size_t bytes;
    };
    std::vector<MemoryItem> memory_account() const {
        return {
            {"particles", ps_.memory_bytes()},
            {"solver per particle", fields().memory_bytes(FieldOwner::Solver)},
            {"integrator copies", fields().memory_bytes(FieldOwner::Integrator)},
            {"neighbour search", search_.memory_bytes()},
            {"neighbour table", table_.memory_bytes()},
            {"shape functions", mls_.memory_bytes()},
        };
    }

    /// min_wall_distance() at the end of the last step, computed in its corrector loop (the
    /// runner reads it after every step: no second pass over the particles).
    Real wall_distance_after_step() const { return wall_distance_after_step_; }

    // ---- diagnostics (diagnostics.hpp) ----
    Real min_wall_distance() const { return mlsph::min_wall_distance(*this); }
    std::vector<Real> number_density_ratio() {
        std::vector<Real> ratio;
        mlsph::number_density_ratio(*this, ratio);
        return ratio;
    }
    void number_density_ratio(std::vector<Real>& ratio) { mlsph::number_density_ratio(*this, ratio); }
    GlobalQuantities<Dim> globals() const { return mlsph::globals(*this); }
    void velocity_gradient_invariants(std::vector<Real>& divergence, std::vector<Real>& vorticity,
                                      std::vector<Real>& shear_rate) const {
        mlsph::velocity_gradient_invariants(*this, divergence, vorticity, shear_rate);
    }
    /// Rebuilds the neighbour table if the particles moved beyond the skin since its build.
    void refresh_table() {
        if (search_.needs_rebuild(ps_.position))
            search_.build(ps_.position, table_);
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
        mlsph::number_density_ratio(*this, ratio);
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
        prepare_evaluation();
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

    // ---- the integrator (integrator.hpp) ----
    /// One step of Monaghan's predictor-corrector: rates at t_n, half step, rates at
    /// t_{n+1/2}, then y_{n+1} = y_n + dt f(y_{n+1/2}) (the explicit midpoint rule). dt_cap
    /// bounds this step (to land on the end time); a step the half step's state finds too long
    /// is redone with the smaller dt (counted as rejections).
    void step(Real dt_cap = std::numeric_limits<Real>::infinity());

    std::int64_t rejected_steps() const {
        return rejected_;
    }
    /// True when the next step starts from carried rates (PEC after its first step).
    bool carries_rates() const {
        return s_.integrator == TimeIntegrator::Pec && carried_;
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
        if (!carries_rates()) {
            s.carried.reset();
        } else { // assigned into the kept arrays: the runner saves every step, allocation-free
            if (!s.carried)
                s.carried.emplace();
            s.carried->acceleration = acc_;
            s.carried->particle_velocity = xdot_;
            s.carried->density_rate = drho_;
            s.carried->dissipation_rate = dissipation_rate_;
        }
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
        // The carried fields (the wall normals) are rebuilt from the restored particles.
        restore_carried_fields();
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
    using Tally = typename Fields::Tally;
    static constexpr Index tally_block = 64;
    static Index tally_blocks(Index rows) {
        return (rows + tally_block - 1) / tally_block;
    }

    // Adds the block sums of a loop over `rows` rows to s, block by block in order (the same
    // bits on any thread count).
    static void add_blocks(Tally& s, const std::vector<Tally>& blocks, std::size_t rows) {
        const auto nb = static_cast<std::size_t>(tally_blocks(static_cast<Index>(rows)));
        for (std::size_t b = 0; b < nb; ++b)
            for (std::size_t k = 0; k < s.size(); ++k)
                s[k] += blocks[b][k];
    }


    const Fields& fields() const { return *this; }
    Fields& fields() { return *this; }

    // The registry's carried fields of the current particles (after a restore).
    void restore_carried_fields() { walls_.compute_normals(ps_, wall_normal_); }

    // The table, the active rows, the EOS, the wall values and the MLS pass: what the rate
    // passes read.
    void prepare_evaluation() {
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
        walls_.compute_normals(ps_, wall_normal_);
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
        // PEC's carried rates follow their particles (the lists of rows are rebuilt from the new
        // order after the rebuild below, mark_active)
        Fields::permute_carried(perm, carries_rates());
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

    // The fluid rows' kinematic velocity and viscosity, and the wall model's extrapolation onto
    // the active wall rows (idle walls were set at rest with no pressure by mark_active()).
    void extrapolate_walls() {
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
            walls_.extrapolate(i, ps_, fields(), table_, kernel_, domain_, fluids_, g_, viscous_);
        }
    }

    // The scheme of the scene (schemes.hpp): viscous or not, plain-kernel or MLS momentum.
    template <bool Viscous>
    void rates() {
        const bool plain = s_.mls.derivative == MlsDerivative::Kernel;
        if constexpr (Viscous) {
            if (plain)
                rate_passes<ViscousScheme<true>>();
            else
                rate_passes<ViscousScheme<false>>();
        } else {
            if (plain)
                rate_passes<InviscidScheme<true>>();
            else
                rate_passes<InviscidScheme<false>>();
        }
    }
    template <class SchemeT>
    void rate_passes(); // rate_passes.hpp

    // ---- the integrator's parts (integrator.hpp) ----
    void add_rate_tally(Real dt);
    void tally_step(Index i, Real dt, Tally& t) const;
    void add_step_tally();
    void keep_start_of_step();
    void restore_start_of_step();
    Real bounded_density(Index i, Real rho) const;
    void advance(Real dt);
    void enforce_walls();
    void check_dt(Real dt);
    bool state_is_finite(Index i) const;
    void check_state() const;
    VecD shift_particle(Index i, Real scale, Real cap);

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
    Walls walls_;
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

    std::vector<Index> active_list_, fluid_list_; ///< rebuilt with active_, in index order
    Real wall_distance_after_step_ = std::numeric_limits<Real>::infinity();
    std::vector<Real> rho_floor_; ///< per fluid: the density of zero gauge pressure
    std::int64_t active_built_ = -1;

    Real time_ = 0.0, dt_ = 0.0, first_dt_ = 0.0;
    Real min_dt_seen_ = std::numeric_limits<Real>::infinity();
    std::int64_t steps_ = 0, evaluations_ = 0, wall_corrections_ = 0, fallback_total_ = 0;
    std::int64_t rebuilds_since_sort_ = 0, rejected_ = 0, density_reinits_ = 0;

    bool tally_ = false;   ///< the evaluation fills the rate_ slots
    bool carried_ = false; ///< acc_, xdot_, drho_, dissipation_rate_ hold the last midpoint's
    EnergyBudget budget_;
    Real lattice_number_density_ = 0.0; // sum_k W(|k| dx): fixed by the kernel and dx
};

} // namespace mlsph

#include "mlsph/solver/diagnostics.hpp"
#include "mlsph/solver/integrator.hpp"
#include "mlsph/solver/rate_passes.hpp"
