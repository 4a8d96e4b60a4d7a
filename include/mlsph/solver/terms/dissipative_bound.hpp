#pragma once
// The dissipative step bound (docs/formulation.md, Sec. 7): a Gershgorin bound of the spectral
// radius of the linearised dissipative terms (the bulk viscosity q, the viscous term), per fluid
// particle, which stable_dt() turns into dt <= step_factor viscous_cfl / rate. The discrete
// operators can be far stiffer than the continuum estimate: their spectral radius grows with
// |grad N|^2 where a fit is nearly degenerate.
//  - Pass 1: the nested (MLS of MLS) dissipative terms of a row, q and 2 mu D', move the force on
//    a neighbour by at most V_i eta_i |grad N_k(x_i)| |grad N_n(x_i)| per unit velocity of
//    neighbour k (eta_i = alpha rho c0 h for q, 4 mu / 3 for 2 mu D'): V_i eta_i sum_k
//    |grad N_k(x_i)| is the row's share, kept in float (row stiffness).
//  - Pass 2: the shares of the rows i's force reads, stiff_j |grad N_i(x_j)|, plus the pairwise
//    terms' entries (Morris adds its own) and, in the plain form, sigma_i's share.
#include "mlsph/solver/terms/term.hpp"

namespace mlsph {

template <bool Plain>
struct DissipativeBound {
    static constexpr TermInput inputs[] = {TermInput::RowStiffness, TermInput::Volume,
                                           TermInput::Mass, TermInput::GradN};
    /// With the default viscous_cfl 0.125, |lambda| dt <= rate dt <= 2, the midpoint rule's
    /// limit on the negative real axis.
    static constexpr Real step_factor = 16.0;
    bool on = true;
    explicit DissipativeBound(const SolverSettings&) {}

    template <class View, class Row, class Tally>
    void stress_end(View& v, Row& row, Tally&) const {
        Real eta = row.eta;
        eta += row.eta_q;
        v.f.stiff_[row.i] = static_cast<float>(v.ps.volume[row.i] * eta * row.gsum);
    }

    template <class View, class Row, class VecD>
    void nodal_pair(const View& v, Row& row, Index j, const VecD& gn_ij) const {
        row.rate += v.f.stiff_[j] * gn_ij.norm();
    }

    template <class View, class Row, class Tally>
    void row_end(View& v, Row& row, Tally&) const {
        const Index i = row.i;
        // Plain: sigma_i's share, |sum_j V_j grad N_i(x_j)| eta_i sum_k |grad N_k(x_i)|
        if constexpr (Plain)
            row.rate += v.f.stiff_[i] / v.ps.volume[i] * row.g_row.norm();
        v.f.dissipation_rate_[i] = static_cast<float>(row.rate / v.ps.mass[i]);
    }
};

} // namespace mlsph
