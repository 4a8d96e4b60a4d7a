#pragma once
// What the terms of a scheme share: the view of the solver a pass hands them, the rows they
// accumulate into, the pair geometry the pairwise terms share, and the scheme (a list of terms)
// whose hooks a pass calls in list order (docs/architecture.md, "Terms and schemes").
//
// A term is a small struct: its settings (made from SolverSettings by its constructor), `on`
// (whether the scene uses it, decided once a pass), the fields it reads (`inputs`, for the
// reader: the registry holds them) and any of these hooks, each called for every row or pair of
// the pass in the order the scheme lists the terms:
//   pass 1, the stress of every active row (fluid and wall):
//     gradient_pair(v, row, p, j)  a pair of the row (after the velocity gradient's sums)
//     pressure(v, row)             the row's isotropic stress part, row.pq
//     deviator(v, row)             what it adds to row.sigma = -pq I
//     stress_end(v, row, tally)    what it keeps of the row, its energy-budget power
//   pass 2, the rates of every fluid row:
//     row_begin(v, row)
//     nodal_pair(v, row, j, gn)    every pair in the support, gn = grad N_i(x_j)
//     pair(v, row, pg)             pairs j != i at a distance, if any term's `pairwise` is on
//     row_end(v, row, tally)
// A hook a term does not have costs nothing; neither does a term a scheme does not list.
// The rows hold the sums the terms share (the force, the step bound's rate); a sum of a term's
// own can be a member of the term, reset in its row_begin: each block of rows works on its own
// copy of the terms, so a new term needs no change here. `inputs` is what the term says it
// reads (the registry and the ParticleSet hold them); nothing checks it.
#include "mlsph/core/domain.hpp"
#include "mlsph/core/particle_set.hpp"
#include "mlsph/neighbors/neighbor_search.hpp"
#include "mlsph/solver/fields.hpp"
#include "mlsph/solver/solver_settings.hpp"

#include <cstdint>
#include <tuple>
#include <vector>

namespace mlsph {

/// The fields a term reads (its declared inputs), beyond the row's own accumulators.
enum class TermInput : std::uint8_t {
    Position,
    Mass,
    Volume,
    Density,
    Pressure,
    KinematicVelocity, ///< vel_kin: fluid velocity, mirrored on walls
    Viscosity,         ///< mu, extrapolated on walls
    Stress,
    RowStiffness,
    VelocityGradient,
    ViscousMoment,
    GradN,
    KernelGradient,
    Fallback,
};

/// The solver as the terms see it during a pass (references, made once a pass).
template <int Dim, class Kernel, class ShapeFunctions, class Walls>
struct PassView {
    static constexpr int dim = Dim;
    const ParticleSet<Dim>& ps;
    SolverFields<Dim>& f;
    const std::vector<FluidMaterial>& fluids;
    const ShapeFunctions& mls;
    const Kernel& kernel;
    const Domain<Dim>& domain;
    const Walls& walls;
    const SolverSettings& s;
    Vec<Dim> g;
    Real c_max;
    bool multi_fluid;
    bool tally; ///< the evaluation fills the energy budget's rate slots
};

/// Pass 1's row: the velocity gradient's sums and the stress being assembled.
template <int Dim>
struct StressRow {
    using VecD = Vec<Dim>;
    using MatD = Mat<Dim>;
    Index i = 0;
    bool fluid = false;
    Real div = 0.0, gsum = 0.0; ///< div v and sum_k |grad N_k(x_i)|
    MatD L = MatD::Zero();      ///< L_ab = dv_a / dx_b (only if some term needs it)
    // The energy budget's fluid-only gradient, sum over fluid k of v_k grad N_k(x_i)^T (its
    // trace div_f): sum_i v_i . (force of sigma_j on i) = -V_j sigma_j : L_f,j.
    Real div_f = 0.0;
    MatD L_f = MatD::Zero();
    Real moment = 0.0;            ///< MorrisNormalised's second-moment sum
    Real pq = 0.0, p_clipped = 0.0; ///< isotropic stress p + q; p after the tension clip
    Real eta_q = 0.0;               ///< the bulk viscosity's coefficient of this row
    Real eta = 0.0;                 ///< nested dissipative coefficient: sum of the terms' eta
    MatD sigma = MatD::Zero();
};

/// Pass 2's row: the accumulators of the rates of fluid particle i.
template <int Dim>
struct RateRow {
    using VecD = Vec<Dim>;
    Index i = 0;
    std::int32_t fi = 0;
    const TaitEos* eos = nullptr;
    Real rho_i = 0.0, c2 = 0.0;
    VecD f = VecD::Zero();  ///< force on i, times nothing: m_i dv_i/dt less gravity
    VecD gc = VecD::Zero(); ///< the shifting gradient
    Real diff = 0.0;        ///< the density diffusion's sum
    Real csum = 0.0;        ///< the kernel sum C_i (shifting)
    Real rate = 0.0; ///< Gershgorin bound of the dissipative terms' spectral radius, times m_i
    Real power_av = 0.0, power_visc = 0.0; ///< the energy budget's, if tally
    VecD g_row = VecD::Zero();             ///< Plain: sum_j V_j grad N_i(x_j)
};

/// What the pairwise terms of pair (i, j) share: one displacement, the kernel gradient of the
/// MLS pass, and one division for 1 / (r2 + eta2), which they share, and the viscosity's
/// 1 / (rho_i + rho_j) (the loop waited on the divide unit).
template <int Dim>
struct PairGeometry {
    Index j = 0;
    PairIndex p = 0;
    bool wall = false; ///< j is a wall particle (the wall model says what it shows)
    Vec<Dim> r;        ///< x_i - x_j
    Real r2 = 0.0, dwr = 0.0;
    Vec<Dim> gw;       ///< grad_i W_ij
    Real inv_r2_rho = 0.0, inv_r2 = 0.0;
};

/// The energy budget's slots of the block sums (docs/formulation.md, "Energy budget"): the
/// midpoint evaluation fills the rate_ slots (powers, W), which add_rate_tally() adds up before
/// the corrector reuses the fluid blocks for the step_ slots (J).
struct TallySlot {
    static constexpr int rate_bulk = 0, rate_clip = 1, rate_pressure = 2, rate_physical = 3,
                         rate_artificial = 4, rate_diffusion = 5;
    static constexpr int step_motion = 0, step_integration = 1, step_clip = 2, step_shift = 3,
                         step_push_out = 4;
};

/// A scheme: the terms a pass runs, in order. Its hooks are called term by term in list order
/// (a fold over the tuple), so each particle sees the same operations in the same order.
template <class... Terms>
struct Scheme {
    using Tuple = std::tuple<Terms...>;
    static Tuple make(const SolverSettings& s) { return Tuple{Terms(s)...}; }
};

namespace term_hooks {
// Calls `call(term)` for every term of the tuple, in order.
template <class Tuple, class F>
inline void each(Tuple& terms, F&& call) {
    std::apply([&](auto&... t) { (call(t), ...); }, terms);
}
} // namespace term_hooks

} // namespace mlsph
