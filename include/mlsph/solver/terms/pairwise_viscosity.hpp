#pragma once
// Monaghan's pairwise artificial viscosity (Monaghan 1992, "Smoothed particle hydrodynamics",
// Annu. Rev. Astron. Astrophys. 30, 543, eq. (4.1)) without the approaching-pairs switch: a
// pairwise, antisymmetric, central force, so linear and angular momentum are kept; acting on
// receding pairs too, it also damps the shear between particle layers that consistent MLS
// gradients do not see. With reconstructed_viscosity > 0 the same pair force also acts, with
// its own alpha, on the jump left after the linear reconstruction of the velocities to the
// pair's midpoint (reconstructed_viscosity.hpp, Frontiere et al. 2017); on an order-0 fallback
// row (spray) the gradient is not consistent and it acts on the whole nodal jump. The two share
// one pair force, alpha_av vr + alpha_rec vr_rec (so that the run without the reconstruction
// keeps its bits); pass 1 keeps the MLS velocity gradient it reads.
#include "mlsph/solver/terms/reconstructed_viscosity.hpp"
#include "mlsph/solver/terms/term.hpp"

namespace mlsph {

struct PairwiseViscosity {
    static constexpr TermInput inputs[] = {TermInput::Position, TermInput::KinematicVelocity,
                                           TermInput::Mass, TermInput::Density,
                                           TermInput::KernelGradient, TermInput::VelocityGradient,
                                           TermInput::Fallback};
    bool on, reconstruct;
    Real alpha_av, alpha_rec, h;
    explicit PairwiseViscosity(const SolverSettings& s)
        : on(s.artificial_viscosity > 0.0 || s.reconstructed_viscosity > 0.0),
          reconstruct(s.reconstructed_viscosity > 0.0), alpha_av(s.artificial_viscosity),
          alpha_rec(s.reconstructed_viscosity), h(s.h) {}
    bool pairwise() const { return on; }
    bool needs_velocity_gradient() const { return reconstruct; }

    // Pass 1 keeps the row's MLS velocity gradient for the reconstruction.
    template <class View, class Row, class Tally>
    void stress_end(View& v, Row& row, Tally&) const {
        if (reconstruct)
            v.f.grad_v_[row.i] = row.L;
    }

    template <class View, class Row, class Pair>
    void pair(const View& v, Row& row, const Pair& pg) const {
        if (!on)
            return;
        const auto& ps_ = v.ps;
        const auto& vel_kin_ = v.f.vel_kin_;
        const Index i = row.i, j = pg.j;
        const auto& eos = *row.eos;
        // a vr is alpha_av vr + alpha_rec vr_rec
        Real vr = (vel_kin_[i] - vel_kin_[j]).dot(pg.r), a = alpha_av;
        if (reconstruct) {
            Real vr_rec = vr;
            if (!v.mls.fallback[static_cast<std::size_t>(i)] &&
                !v.mls.fallback[static_cast<std::size_t>(j)])
                vr_rec -= reconstructed_jump(pg.r, v.f.grad_v_[i], v.f.grad_v_[j]);
            vr = alpha_av * vr + alpha_rec * vr_rec;
            a = 1.0;
        }
        const Real c_j = v.walls.sound_speed_seen(ps_, v.fluids, j, pg.wall, eos.sound_speed());
        // -a (c_i + c_j) / 2 h v_ij . r_ij / (r2 + eta2) / ((rho_i + rho_j) / 2)
        const Real pi_ij = -a * (eos.sound_speed() + c_j) * h * vr * pg.inv_r2_rho;
        const Real m_j = v.walls.mass_seen(ps_, j, pg.wall, row.rho_i);
        row.f.noalias() -= (ps_.mass[i] * m_j * pi_ij) * pg.gw;
        if (v.tally)
            row.power_av -= (ps_.mass[i] * m_j * pi_ij) * pg.gw.dot(vel_kin_[i]);
    }

    template <class View, class Row, class Tally>
    void row_end(View& v, Row& row, Tally& part) const {
        if (v.tally)
            part[TallySlot::rate_artificial] += row.power_av;
    }
};

} // namespace mlsph
