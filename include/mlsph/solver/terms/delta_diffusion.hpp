#pragma once
// The density diffusion of delta-SPH (Molteni & Colagrossi 2009, "A simple procedure to
// improve the pressure evaluation in hydrodynamic context using the SPH", Comput. Phys. Commun.
// 180, 861; Antuono et al. 2010, Comput. Phys. Commun. 181, 532, eq. (9)) with the hydrostatic
// part removed (drho_H = rho0 g . r / c0^2) and the symmetric kernel gradient: it sums
// psi_ij V_j r_ji . grad_i W_ij / (r2 + eta2) into the row; the mass equation scales it by
// delta h c0. Not into walls (the wall model says so); across fluids only with
// density_diffusion_interfaces, on the pressure.
#include "mlsph/solver/terms/term.hpp"

#include <algorithm>

namespace mlsph {

struct DeltaDiffusion {
    static constexpr TermInput inputs[] = {TermInput::Position, TermInput::Density,
                                           TermInput::Pressure, TermInput::Volume,
                                           TermInput::KernelGradient};
    bool on, interfaces;
    explicit DeltaDiffusion(const SolverSettings& s)
        : on(s.density_diffusion > 0.0), interfaces(s.density_diffusion_interfaces) {}
    bool pairwise() const { return on; }

    template <class View, class Row, class Pair>
    void pair(const View& v, Row& row, const Pair& pg) const {
        const auto& ps_ = v.ps;
        const Index j = pg.j;
        const bool same = !v.multi_fluid || ps_.fluid[j] == row.fi;
        if (!(on && v.walls.diffuses_density(pg.wall) && (same || interfaces)))
            return;
        const auto& eos = *row.eos;
        Real rho_j = ps_.density[j];
        Real rho0_h = eos.rest_density();
        if (!same) {
            // Across an interface the density jumps but the pressure does not: j enters as the
            // density fluid i would have at j's pressure, and the hydrostatic part takes the
            // mean of the two rest densities. Without this a particle caught inside the other
            // fluid cannot relax its pressure (measured: a 1000 kg/m3 particle squeezed to
            // 244 kPa in a corner of 2000 kg/m3 fluid at 0 Pa, then shot out at 33 m/s).
            const auto& eos_j = v.fluids[ps_.fluid[j]].eos;
            const Real p_j =
                std::max(ps_.pressure[j], eos.background() - 0.5 * eos.bulk_modulus());
            rho_j = eos.density(p_j);
            rho0_h = 0.5 * (rho0_h + eos_j.rest_density());
        }
        const Real drh = rho0_h * v.g.dot(-pg.r) / row.c2; // rho_H,j - rho_H,i
        const Real psi = 2.0 * ((rho_j - row.rho_i) - drh);
        row.diff += psi * ps_.volume[j] * (-pg.r).dot(pg.gw) * pg.inv_r2;
    }
};

} // namespace mlsph
