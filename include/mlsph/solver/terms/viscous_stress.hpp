#pragma once
// The viscous part of the stress (11), 2 mu (D - tr(D)/3 I) with D the symmetric part of the
// MLS velocity gradient (viscous_operator = Mls): the momentum equation (9) then takes its
// divergence with a second MLS gradient (nested). Its coefficient in the step bound is 4 mu / 3
// (the norm of v -> 2 mu D'(v g^T) n is at most 4/3 mu |v||g||n|).
#include "mlsph/solver/terms/term.hpp"

namespace mlsph {

struct MlsViscousStress {
    static constexpr TermInput inputs[] = {TermInput::Viscosity, TermInput::KinematicVelocity,
                                           TermInput::GradN};
    bool on;
    explicit MlsViscousStress(const SolverSettings& s)
        : on(s.viscous_operator == ViscousOperator::Mls) {}
    bool needs_velocity_gradient() const { return on; }
    /// The energy budget needs the fluid-only gradient L_f of every row.
    bool needs_fluid_gradient() const { return on; }

    template <class View, class Row>
    void deviator(const View& v, Row& row) const {
        if (!on)
            return;
        using MatD = decltype(row.sigma);
        const auto& L = row.L;
        const MatD D = 0.5 * (L + L.transpose());
        row.sigma += 2.0 * v.f.mu_[row.i] * (D - (D.trace() / 3.0) * MatD::Identity());
        row.eta = (4.0 / 3.0) * v.f.mu_[row.i];
    }

    template <class View, class Row, class Tally>
    void stress_end(View& v, Row& row, Tally& part) const {
        if (!v.tally)
            return;
        using MatD = decltype(row.sigma);
        Real phys = 0.0;
        if (on) {
            const auto& L = row.L;
            const Real V = v.ps.volume[row.i];
            const MatD D = 0.5 * (L + L.transpose());
            const MatD tau = 2.0 * v.f.mu_[row.i] * (D - (D.trace() / 3.0) * MatD::Identity());
            phys = -V * tau.cwiseProduct(row.L_f).sum();
        }
        part[TallySlot::rate_physical] += phys;
    }
};

} // namespace mlsph
