#pragma once
// The bulk viscosity q of the stress (11), q = -alpha rho c0 h div v, on fluid rows. Its rate
// eta_q sum_k |grad N_k|^2 / rho is capped at c_max / (cfl h), the acoustic step's rate: where a
// fit is nearly degenerate the nested gradients would otherwise make it the stiffest term.
#include "mlsph/solver/terms/term.hpp"

namespace mlsph {

struct BulkViscosity {
    static constexpr TermInput inputs[] = {TermInput::Density, TermInput::Volume};
    bool on;
    Real alpha, h, cfl;
    explicit BulkViscosity(const SolverSettings& s)
        : on(s.bulk_viscosity > 0.0), alpha(s.bulk_viscosity), h(s.h), cfl(s.cfl) {}

    template <class View, class Row>
    void pressure(const View& v, Row& row) const {
        if (!(row.fluid && alpha > 0.0))
            return;
        const Index i = row.i;
        const auto& eos = v.fluids[v.ps.fluid[i]].eos;
        Real eta_q = alpha * v.ps.density[i] * eos.sound_speed() * h;
        const Real rate_q = eta_q * row.gsum * row.gsum / v.ps.density[i];
        const Real cap = v.c_max / (cfl * h);
        if (rate_q > cap)
            eta_q *= cap / rate_q;
        row.pq += -eta_q * row.div;
        row.eta_q = eta_q;
    }

    template <class View, class Row, class Tally>
    void stress_end(View& v, Row& row, Tally& part) const {
        if (v.tally && row.fluid)
            part[TallySlot::rate_bulk] += v.ps.volume[row.i] * (-row.eta_q * row.div) * row.div_f;
    }
};

} // namespace mlsph
