#pragma once
// The viscous term of Morris, Fox & Zhu, "Modeling low Reynolds number incompressible flows using
// SPH", J. Comput. Phys. 136 (1997) 214-226, eq. (8), times m_i (viscous_operator = Morris):
//   m_i (1/rho div(mu grad v))_i = sum_j V_i V_j (mu_i + mu_j) x_ij . grad_i W_ij v_ij
//                                         / (|x_ij|^2 + 0.01 h^2),
// x_ij = x_i - x_j, v_ij = v_i - v_j; no dimension factor (Brookshaw's factor 2 is the same in
// 2D and 3D; docs/formulation.md, Sec. 4, derives the sign and the consistency). MorrisNormalised
// divides each pair by the mean of the two particles' discrete second moments
// M_i = -(1/d) sum_j V_j x_ij . grad_i W_ij |x_ij|^2 / (|x_ij|^2 + 0.01 h^2) (1 in the
// continuum), summed in pass 1, which removes the lattice-quadrature and 0.01 h^2 bias of (8)
// (-3.7 % at h = 1.3 dx).
#include "mlsph/solver/terms/term.hpp"

#include <algorithm>
#include <cmath>

namespace mlsph {

struct MorrisViscosity {
    static constexpr TermInput inputs[] = {TermInput::Position, TermInput::Volume,
                                           TermInput::Viscosity, TermInput::KinematicVelocity,
                                           TermInput::KernelGradient, TermInput::ViscousMoment};
    bool on, normalise;
    Real eta2;
    explicit MorrisViscosity(const SolverSettings& s)
        : on(s.viscous_operator != ViscousOperator::Mls),
          normalise(s.viscous_operator == ViscousOperator::MorrisNormalised),
          eta2(0.01 * s.h * s.h) {}
    bool pairwise() const { return on; }

    // Pass 1: the second moment M_i of the row (normalised form only).
    template <class View, class Row>
    void gradient_pair(const View& v, Row& row, PairIndex p, Index j) const {
        const Index i = row.i;
        if (normalise && j != i) {
            const Real r2 = v.domain.displacement(v.ps.position[i], v.ps.position[j]).squaredNorm();
            row.moment -= v.ps.volume[j] * v.mls.kernel_gradient(p) * r2 * r2 / (r2 + eta2);
        }
    }
    template <class View, class Row, class Tally>
    void stress_end(View& v, Row& row, Tally&) const {
        if (normalise) // at most a factor 2: the half-space value of a flat free surface
            v.f.moment_[row.i] = std::max(row.moment / v.ps.dim, 0.5);
    }

    // Pass 2: V_i V_j is symmetric in i, j like (mu_i + mu_j), and x_ij . grad_i W_ij = dW/dr
    // |x_ij|, so the pair force is antisymmetric (linear momentum kept) but along v_ij, not
    // x_ij (angular momentum not kept exactly). dW/dr < 0: the force pulls v_i towards v_j. A
    // wall neighbour enters with its volume, its extrapolated mu and its mirrored velocity (no
    // slip: -v~, so the wall surface is at rest).
    template <class View, class Row, class Pair>
    void pair(const View& v, Row& row, const Pair& pg) const {
        if (!on)
            return;
        const auto& ps_ = v.ps;
        const auto& vel_kin_ = v.f.vel_kin_;
        const auto& mu_ = v.f.mu_;
        const Index i = row.i, j = pg.j;
        Real k = ps_.volume[i] * ps_.volume[j] * (mu_[i] + mu_[j]) * pg.dwr * pg.r2 * pg.inv_r2;
        if (normalise)
            k *= v.walls.moment_factor(v.f.moment_, i, j, pg.wall);
        row.f.noalias() += k * (vel_kin_[i] - vel_kin_[j]);
        if (v.tally)
            row.power_visc += k * (vel_kin_[i] - vel_kin_[j]).dot(vel_kin_[i]);
        row.rate += 2.0 * std::abs(k); // the diagonal and the neighbour's entry
    }

    template <class View, class Row, class Tally>
    void row_end(View& v, Row& row, Tally& part) const {
        if (v.tally)
            part[TallySlot::rate_physical] += row.power_visc;
    }
};

} // namespace mlsph
