#pragma once
// The mass equation (8), drho_i/dt = -rho_i sum_j v_j . grad N_j(x_i) (the velocity divergence
// of pass 1), plus delta h c0 times the density diffusion's sum (delta_diffusion.hpp), in one
// expression so that the diffusion's share rounds as one term.
#include "mlsph/solver/terms/term.hpp"

namespace mlsph {

struct MassEquation {
    static constexpr TermInput inputs[] = {TermInput::Density, TermInput::Pressure,
                                           TermInput::Mass};
    bool on = true;
    Real delta, h;
    explicit MassEquation(const SolverSettings& s) : delta(s.density_diffusion), h(s.h) {}

    template <class View, class Row, class Tally>
    void row_end(View& v, Row& row, Tally& part) const {
        const Index i = row.i;
        const Real rho_i = row.rho_i;
        const auto& eos = *row.eos;
        const Real diff = row.diff;
        v.f.drho_[i] = -rho_i * v.f.div_[i] + delta * h * eos.sound_speed() * diff;
        if (v.tally)
            part[TallySlot::rate_diffusion] += v.ps.mass[i] * v.ps.pressure[i] / (rho_i * rho_i) *
                                              (delta * h * eos.sound_speed() * diff);
    }
};

} // namespace mlsph
