#pragma once
// The energy budget of a run (docs/formulation.md, "Energy budget"): the cumulative work each
// non-conservative part of the scheme has done on the fluid, so that
//   kinetic + potential + internal - E(0) = sum of the work + the residual.
// Work is the energy a term put into the fluid: a dissipative term's work is negative.
#include "mlsph/core/types.hpp"

#include <array>

namespace mlsph {

struct EnergyBudget {
    enum Term : int {
        BulkViscosity,       ///< q of the stress (11)
        ArtificialViscosity, ///< the pairwise viscosity, nodal and reconstructed
        PhysicalViscosity,   ///< 2 mu D' of (11), or the Morris term
        DensityDiffusion,    ///< its share of the internal energy, (p / rho^2) drho_diff
        Shifting,            ///< the potential energy of the shift, -m g . dr
        PushOut,             ///< the wall push-out: -m (v . n)^2 / 2 and -m g . dx
        TensionClip,         ///< max(p, 0) in the stress, and the density floor
        Motion,              ///< m g . (v - x_dot): gravity works with v, (10) moves with x_dot
        Pressure,            ///< pressure work of (9) plus the compression of (8): walls, fallbacks
        DensityReinit,       ///< the internal energy the number-density re-initialisation changes
        terms
    };
    /// The CSV column of term k is "work_" + names[k].
    static constexpr std::array<const char*, terms> names{
        "bulk_viscosity",     "artificial_viscosity",
        "physical_viscosity", "density_diffusion",
        "shifting",           "push_out",
        "tension_clip",       "motion",
        "pressure",           "density_reinit"};

    std::array<Real, terms> work{};
    /// The measured time-integration error of the midpoint rule: E(t_{n+1}) - E(t_n) minus dt
    /// times the power at the midpoint, summed over the steps (not part of the work: it is what
    /// the residual should come to).
    Real time_integration = 0.0;

    Real total_work() const {
        Real s = 0.0;
        for (const Real w : work)
            s += w;
        return s;
    }
    /// E - E0 - the work of every term: what the budget leaves unexplained (docs/output.md).
    Real residual(Real energy, Real energy_start) const {
        return energy - energy_start - total_work();
    }
};

} // namespace mlsph
