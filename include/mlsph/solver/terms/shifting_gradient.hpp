#pragma once
// The gradient of the particle shifting (stabilisation.shifting = A; Lind, Xu, Stansby & Rogers
// 2012, "Incompressible smoothed particle hydrodynamics for free-surface flows: A generalised
// diffusion-based algorithm for stability and validations for impulsive flows and propagating
// waves", J. Comput. Phys. 231, 1499; coefficient form of Skillen et al. 2013):
//   grad C_i = sum_j V_j (1 + 0.2 (W_ij / W(dx))^4) grad_i W_ij,
// zero where the kernel sum C_i < 0.9 (a truncated support, a free surface: a shift would push
// outwards). The integrator moves the particle by -A h |v_i| dt grad C_i after the step.
#include "mlsph/solver/terms/term.hpp"

#include <cmath>

namespace mlsph {

struct ShiftingGradient {
    static constexpr TermInput inputs[] = {TermInput::Position, TermInput::Volume,
                                           TermInput::KernelGradient};
    bool on;
    Real dx, inv_w_dx = 1.0; // no division a pair
    explicit ShiftingGradient(const SolverSettings& s) : on(s.shifting > 0.0), dx(s.dx) {}
    bool pairwise() const { return on; }

    template <class View>
    void prepare(const View& v) {
        inv_w_dx = on ? 1.0 / v.kernel.value(dx) : 1.0;
    }

    template <class View, class Row>
    void row_begin(const View& v, Row& row) const {
        row.csum = on ? v.ps.volume[row.i] * v.kernel.value(0.0) : 0.0;
    }

    template <class View, class Row, class Pair>
    void pair(const View& v, Row& row, const Pair& pg) const {
        if (!on)
            return;
        // W from the pair's distance, not kept from the MLS pass: 4 bytes a pair that would
        // take the default scheme over its 1 KiB a particle. Rounded as the MLS pass kept it, so
        // that the results keep their bits.
        const Real w = Real(KernelPairReal(v.kernel.value(std::sqrt(pg.r2))));
        const Real q = w * inv_w_dx, q2 = q * q;
        row.csum += v.ps.volume[pg.j] * w;
        row.gc.noalias() += (v.ps.volume[pg.j] * (1.0 + 0.2 * q2 * q2)) * pg.gw;
    }

    template <class View, class Row, class Tally>
    void row_end(View& v, Row& row, Tally&) const {
        if (on) // a truncated support (free surface): no shift, it would push outwards
            v.f.grad_c_[row.i] = row.csum < 0.9 ? Vec<View::dim>(Vec<View::dim>::Zero()) : row.gc;
    }
};

} // namespace mlsph
