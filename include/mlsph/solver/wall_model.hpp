#pragma once
// The wall model: how fixed wall particles take part in the scheme. It owns what the fluid terms
// must not decide themselves:
//  - the extrapolation of the fluid's state onto the wall particles (Adami, Hu & Adams 2012,
//    "A generalized wall boundary condition for smoothed particle hydrodynamics", J. Comput.
//    Phys. 231, 7057, eqs. (22)-(27));
//  - the state a wall neighbour shows the pairwise terms (density, sound speed, mass, whether
//    the density diffuses into it, how its viscous moment enters);
//  - the push-out that keeps fluid particles off the wall surfaces;
//  - the load the fluid puts on each wall particle (wall_load.hpp's sensor faces read it).
// Walls that move (issue 22) are a second model with the same members, not a branch here.
#include "mlsph/core/domain.hpp"
#include "mlsph/core/particle_set.hpp"
#include "mlsph/geometry/scene.hpp"
#include "mlsph/neighbors/neighbor_search.hpp"
#include "mlsph/solver/fields.hpp"
#include "mlsph/solver/solver_settings.hpp"

#include <algorithm>
#include <vector>

namespace mlsph {

template <int Dim>
class FixedWallModel {
public:
    using VecD = Vec<Dim>;
    using MatD = Mat<Dim>;

    FixedWallModel(WallGeometry<Dim> geometry, const SolverSettings& s)
        : geometry_(std::move(geometry)), condition_(s.wall_condition),
          pressure_floor_(s.wall_pressure_floor), margin_(s.wall_margin_factor * s.dx) {}

    const WallGeometry<Dim>& geometry() const { return geometry_; }
    bool empty() const { return geometry_.empty(); }
    Real margin() const { return margin_; }

    // ---- set-up and restore: the outward normals (pointing into the fluid) of the wall
    // particles, for the mirrored wall kinematics; zero for fluid particles and without walls ----
    void compute_normals(const ParticleSet<Dim>& ps, std::vector<VecD>& normal) const {
        const Index n = ps.size();
        normal.assign(static_cast<std::size_t>(n), VecD::Zero());
        if (!geometry_.empty())
            for (Index i = 0; i < n; ++i)
                if (ps.kind[i] == ParticleKind::Wall)
                    normal[i] = geometry_.outward_normal(ps.position[i]);
    }

    // ---- the extrapolation ----
    // Wall pressure (Adami et al. 2012, eq. (27)) including gravity (static walls: no wall
    // acceleration), clipped below at the floor; wall velocity for the kinematic terms is the
    // fluid velocity extrapolated to the wall and mirrored: normal part reversed (free slip) or
    // the whole vector reversed (no slip), so that a wall neither drags the first fluid layer
    // nor lets it through (docs/formulation.md, "Walls"). Active wall row i only: idle walls
    // (out of reach of every fluid particle) were set at rest with no pressure by mark_active().
    template <class Kernel>
    void extrapolate(Index i, ParticleSet<Dim>& ps_, SolverFields<Dim>& f,
                     const NeighborTable& table_, const Kernel& kernel_,
                     const Domain<Dim>& domain_, const std::vector<FluidMaterial>& fluids_,
                     const VecD& g_, bool viscous_) const {
        auto& vel_kin_ = f.vel_kin_;
        auto& mu_ = f.mu_;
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
            return;
        }
        ps_.pressure[i] = std::max(pressure_floor_, (sp + g_.dot(srho)) / sw);
        const VecD v = sv / sw;
        const VecD& nrm = f.wall_normal_[i];
        if (condition_ == WallCondition::NoSlip)
            vel_kin_[i] = -v;
        else
            vel_kin_[i] = v - 2.0 * v.dot(nrm) * nrm;
        if (viscous_)
            mu_[i] = smu / sw;
    }

    // ---- the state a neighbour j shows fluid particle i's pairwise terms ----
    /// Whether j is a wall particle (the terms ask the model, not the particle kind).
    static bool is_wall(const ParticleSet<Dim>& ps, Index j) {
        return ps.kind[j] != ParticleKind::Fluid;
    }
    /// The density j shows (a wall neighbour has i's density).
    static Real density_seen(const ParticleSet<Dim>& ps, Index j, bool wall, Real rho_i) {
        return wall ? rho_i : ps.density[j];
    }
    /// The sound speed j shows (a wall neighbour has i's).
    static Real sound_speed_seen(const ParticleSet<Dim>& ps,
                                 const std::vector<FluidMaterial>& fluids, Index j, bool wall,
                                 Real c_i) {
        return wall ? c_i : fluids[ps.fluid[j]].eos.sound_speed();
    }
    /// The mass j shows: a wall particle's volume filled at i's density.
    static Real mass_seen(const ParticleSet<Dim>& ps, Index j, bool wall, Real rho_i) {
        return wall ? rho_i * ps.volume[j] : ps.mass[j];
    }
    /// Whether the density diffuses between i and j (not into a wall: it has no density rate).
    static bool diffuses_density(bool wall) { return !wall; }
    /// The normalisation of a Morris pair by the discrete second moments: symmetric in i, j for
    /// fluid pairs; a wall row's moment is truncated by the wall's outer edge: i's alone is used.
    static Real moment_factor(const std::vector<Real>& moment, Index i, Index j, bool wall) {
        return wall ? 1.0 / moment[i] : 2.0 / (moment[i] + moment[j]);
    }

    // ---- the push-out ----
    // The no-penetration guarantee: a fluid particle closer than the margin to a wall surface is
    // put back at distance margin and its velocity component into the wall removed; true if it
    // was moved. With energy, the energy it changes: -m g . dx of the move and -m (v . n)^2 / 2
    // of the velocity into the wall.
    bool push_out(ParticleSet<Dim>& ps_, Index i, const VecD& g_, Real* energy = nullptr) const {
        VecD& x = ps_.position[i];
        const VecD before = x;
        if (!geometry_.push_out(x, margin_))
            return false;
        const VecD nrm = geometry_.outward_normal(x);
        const Real vn = ps_.velocity[i].dot(nrm);
        if (vn < 0.0)
            ps_.velocity[i] -= vn * nrm;
        if (energy)
            *energy = -ps_.mass[i] * (g_.dot(x - before) + (vn < 0.0 ? 0.5 * vn * vn : 0.0));
        return true;
    }

    // ---- the wall load ----
    /// The load the fluid puts on wall particle w through the stress term of (9), at the last
    /// evaluation: the fluid stresses' push on w, -sum_f V_f sigma_f grad N_w(x_f), plus the
    /// reaction to w's own stress pushing the fluid, V_w sigma_w sum_f grad N_f(x_w). The
    /// grad N of a row sum to zero, so these loads over all walls add up to minus the term's
    /// total force on the fluid (what a pressure transducer measures), and the stress of one
    /// wall particle pushing another, internal to the wall, is left out. The pairwise
    /// viscosities and the wall push-out are not in it.
    template <class ShapeFunctions>
    static VecD load(Index w, const ParticleSet<Dim>& ps_, const SolverFields<Dim>& f,
                     const NeighborTable& table_, const ShapeFunctions& mls_, bool plain) {
        VecD load = VecD::Zero();
        if (ps_.kind[w] == ParticleKind::Fluid || !f.active_[static_cast<std::size_t>(w)])
            return load; // an idle wall has no fluid within its support
        const auto& stress_ = f.stress_;
        const auto grad_N = [&mls_](PairIndex p) -> VecD {
            return mls_.dN[static_cast<std::size_t>(p)].template cast<Real>();
        };
        VecD own = VecD::Zero();
        for (PairIndex p = table_.begin(w); p < table_.end(w); ++p) {
            const Index j = table_.neighbors[p];
            if (ps_.kind[j] != ParticleKind::Fluid || mls_.dWr[p] == 0)
                continue;
            if (plain) // the symmetric form of rates pass 2: the pair's force on j, reversed
                load.noalias() += ps_.volume[w] * (stress_[j] * grad_N(p));
            else
                load.noalias() -= ps_.volume[j] * (stress_[j] * grad_N(table_.transposed(p, j)));
            own += grad_N(p);
        }
        load.noalias() += ps_.volume[w] * (stress_[w] * own);
        return load;
    }

private:
    WallGeometry<Dim> geometry_;
    WallCondition condition_;
    Real pressure_floor_;
    Real margin_; ///< fluid particles are kept this far off the wall surfaces
};

} // namespace mlsph
