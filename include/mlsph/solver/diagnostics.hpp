#pragma once
// What a Simulation's state says, as free functions of it (the runner's output, the tests, the
// error messages): the global sums, the velocity gradient's invariants, the number density, the
// closest approach to the walls, and the words naming the particle that limits or breaks a run.
// None changes the state (number_density_ratio may refresh a stale neighbour table).
#include "mlsph/solver/simulation.hpp"

namespace mlsph {

template <int Dim, class Kernel, class Walls>
GlobalQuantities<Dim> globals(const Simulation<Dim, Kernel, Walls>& sim) {
    using VecD = Vec<Dim>;
    const auto& ps_ = sim.particles();
    const auto& fluids_ = sim.fluids();
    const VecD g_ = sim.gravity();
    GlobalQuantities<Dim> q;
    q.time = sim.time();
    q.dt = sim.dt();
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
/// divergence, vorticity (z component in 2D, magnitude in 3D) and shear rate sqrt(2 D':D').
/// Computed on demand (for output), not in the time loop.
template <int Dim, class Kernel, class Walls>
void velocity_gradient_invariants(const Simulation<Dim, Kernel, Walls>& sim,
                                  std::vector<Real>& divergence, std::vector<Real>& vorticity,
                                  std::vector<Real>& shear_rate) {
    using MatD = Mat<Dim>;
    const auto& table_ = sim.table();
    const auto& mls_ = sim.shape_functions();
    const auto& vel_kin_ = sim.kinematic_velocity();
    const Index n = sim.particles().size();
    divergence.assign(static_cast<std::size_t>(n), 0.0);
    vorticity.assign(static_cast<std::size_t>(n), 0.0);
    shear_rate.assign(static_cast<std::size_t>(n), 0.0);
    if (table_.num_particles() != n || mls_.dN.size() != table_.neighbors.size())
        return;
#pragma omp parallel for schedule(static)
    for (Index i = 0; i < n; ++i) {
        MatD L = MatD::Zero();
        for (PairIndex p = table_.begin(i); p < table_.end(i); ++p)
            L.noalias() += (vel_kin_[table_.neighbors[p]] - vel_kin_[i]) *
                           mls_.dN[static_cast<std::size_t>(p)].template cast<Real>().transpose();
        const MatD D = 0.5 * (L + L.transpose());
        const MatD Dd = D - (D.trace() / 3.0) * MatD::Identity();
        divergence[i] = L.trace();
        if constexpr (Dim == 2)
            vorticity[i] = L(1, 0) - L(0, 1);
        else
            vorticity[i] = Vec<3>(L(2, 1) - L(1, 2), L(0, 2) - L(2, 0), L(1, 0) - L(0, 1)).norm();
        shear_rate[i] = std::sqrt(2.0 * Dd.cwiseProduct(Dd).sum());
    }
}

/// The kernel number density sum_j W_ij of fluid particle i (walls included: they continue the
/// lattice) over that of the regular lattice, sum_k W(|k| dx), into a kept buffer (no
/// allocation once it has the size). 1 on the initial lattice away from a free surface; below 1
/// where the support is truncated or the particles sparse. Needs a table that holds every pair
/// within the support (refreshed here if stale).
template <int Dim, class Kernel, class Walls>
void number_density_ratio(Simulation<Dim, Kernel, Walls>& sim, std::vector<Real>& ratio) {
    sim.refresh_table();
    const auto& ps_ = sim.particles();
    const auto& table_ = sim.table();
    const auto& kernel_ = sim.kernel();
    const auto& domain_ = sim.domain();
    const Real inv_lattice = 1.0 / sim.lattice_number_density();
    const Index n = ps_.size();
    ratio.assign(static_cast<std::size_t>(n), 0.0);
#pragma omp parallel for schedule(static)
    for (Index i = 0; i < n; ++i) {
        if (ps_.kind[i] != ParticleKind::Fluid)
            continue;
        Real sigma = 0.0;
        for (PairIndex p = table_.begin(i); p < table_.end(i); ++p) {
            const Index j = table_.neighbors[p];
            sigma += kernel_.value(domain_.displacement(ps_.position[i], ps_.position[j]).norm());
        }
        ratio[static_cast<std::size_t>(i)] = sigma * inv_lattice;
    }
}

/// Smallest signed distance of a fluid particle to a wall surface (inf without walls).
template <int Dim, class Kernel, class Walls>
Real min_wall_distance(const Simulation<Dim, Kernel, Walls>& sim) {
    const auto& ps_ = sim.particles();
    const auto& walls_ = sim.walls();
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

// The fluid particle with the largest value(i) above `above` (the first of equals), or -1.
template <class Particles, class Value>
Index fluid_argmax(const Particles& ps_, Value&& value, Real above, Real& largest) {
    Index worst = -1;
    largest = above;
    for (Index i = 0; i < ps_.size(); ++i)
        if (ps_.kind[i] == ParticleKind::Fluid && value(i) > largest) {
            largest = value(i);
            worst = i;
        }
    return worst;
}

/// The fluid particle with the largest acceleration at the last evaluation, in words.
template <int Dim, class Kernel, class Walls>
std::string describe_worst_acceleration(const Simulation<Dim, Kernel, Walls>& sim) {
    const auto& ps_ = sim.particles();
    const auto& acc_ = sim.acceleration();
    Real amax = 0.0;
    const Index worst = fluid_argmax(ps_, [&](Index i) { return acc_[i].norm(); }, -1.0, amax);
    if (worst < 0)
        return "no fluid particle";
    std::ostringstream os;
    os << "largest acceleration " << amax << " m/s2 at particle id " << ps_.id[worst] << " at ("
       << ps_.position[worst].transpose() << ")";
    return os.str();
}

/// The particle whose dissipative terms limit the step most (stable_dt), if they limit it.
template <int Dim, class Kernel, class Walls>
std::string describe_stiffest(const Simulation<Dim, Kernel, Walls>& sim) {
    const auto& ps_ = sim.particles();
    const auto& dissipation_rate_ = sim.dissipation_rate();
    Real rmax = 0.0;
    const Index worst =
        fluid_argmax(ps_, [&](Index i) { return Real(dissipation_rate_[i]); }, 0.0, rmax);
    if (worst < 0)
        return "";
    std::ostringstream os;
    os << "; the dissipative terms (bulk and shear viscosity) allow dt = "
       << sim.dissipation_step_factor() * sim.settings().viscous_cfl / rmax
       << ", set by particle id " << ps_.id[worst] << " at (" << ps_.position[worst].transpose()
       << ") with " << sim.table().row_size(worst) << " neighbours"
       << (sim.shape_functions().fallback[worst] ? " (order-0 fallback)" : "");
    return os.str();
}

} // namespace mlsph
