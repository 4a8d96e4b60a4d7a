#pragma once
// The tension clip (physics.clip_tension): a fluid row's stress takes max(p, 0), so a free
// surface carries no tension. Its work against the stress's full pressure is the budget's
// TensionClip (the density floor the integrator keeps with it is bounded_density()).
#include "mlsph/solver/terms/term.hpp"

#include <algorithm>

namespace mlsph {

struct TensionClip {
    static constexpr TermInput inputs[] = {TermInput::Pressure};
    bool on;
    explicit TensionClip(const SolverSettings& s) : on(s.clip_tension) {}

    template <class View, class Row>
    void pressure(const View&, Row& row) const {
        if (on && row.fluid)
            row.pq = std::max(row.pq, 0.0);
        row.p_clipped = row.pq;
    }

    template <class View, class Row, class Tally>
    void stress_end(View& v, Row& row, Tally& part) const {
        if (v.tally && row.fluid) {
            const Real V = v.ps.volume[row.i], p = v.ps.pressure[row.i];
            part[TallySlot::rate_clip] += V * (row.p_clipped - p) * row.div_f;
        }
    }
};

} // namespace mlsph
