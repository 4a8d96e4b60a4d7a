#pragma once
// The stress divergence of the momentum equation (9), m_i dv_i/dt = -sum_j V_j sigma_j
// grad N_i(x_j) + m_i g (Cueto-Felgueroso et al. 2004), and, with the plain-kernel baseline
// (Plain: grad N_j(x_i) = V_j grad W_ij), its symmetric SPH form m_i dv_i/dt = sum_j V_i V_j
// (sigma_i + sigma_j) grad_i W_ij, whose pair forces are antisymmetric as the consistent MLS
// gradients make them in (9) (docs/formulation.md, "The plain-kernel baseline").
#include "mlsph/solver/terms/term.hpp"

namespace mlsph {

template <bool Plain>
struct StressDivergence {
    static constexpr TermInput inputs[] = {TermInput::Stress, TermInput::Volume, TermInput::Mass,
                                           TermInput::GradN};
    bool on = true;
    explicit StressDivergence(const SolverSettings&) {}

    // m_i dv_i/dt = -sum_j V_j sigma_j grad N_i(x_j): grad N_i(x_j) is in row j.
    template <class View, class Row, class VecD>
    void nodal_pair(const View& v, Row& row, Index j, const VecD& gn_ij) const {
        const auto& stress_ = v.f.stress_;
        if constexpr (Plain) {
            row.f.noalias() -= v.ps.volume[j] * ((stress_[j] + stress_[row.i]) * gn_ij);
            row.g_row += v.ps.volume[j] * gn_ij;
        } else {
            row.f.noalias() -= v.ps.volume[j] * (stress_[j] * gn_ij);
        }
    }

    template <class View, class Row, class Tally>
    void row_end(View& v, Row& row, Tally& part) const {
        const Index i = row.i;
        // Plain: sigma_i's own share, -v_i . sigma_i sum_j V_j grad N_i(x_j), is not split into
        // its parts
        if constexpr (Plain)
            if (v.tally)
                part[TallySlot::rate_pressure] -= v.f.vel_kin_[i].dot(v.f.stress_[i] * row.g_row);
    }
};

} // namespace mlsph
