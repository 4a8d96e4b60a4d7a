#pragma once
// What a Simulation is made from besides its scene: the fluids' materials and the solver
// settings (kept apart from the solver so that tests and the case reader build them by hand),
// the error a run that cannot go on throws, and the run's global sums (diagnostics.hpp).
#include "mlsph/case/case_spec.hpp"
#include "mlsph/core/types.hpp"
#include "mlsph/mls/mls_shape_functions.hpp"
#include "mlsph/physics/tait_eos.hpp"

#include <stdexcept>
#include <string>
#include <vector>

namespace mlsph {

/// Per-fluid material.
struct FluidMaterial {
    std::string name;
    TaitEos eos;
    Real viscosity = 0.0; ///< dynamic, Pa s
};

/// A run that cannot go on: names the particle, where it is and what went wrong.
class SimulationError : public std::runtime_error {
public:
    explicit SimulationError(const std::string& what) : std::runtime_error(what) {}
};

/// Settings the solver reads from a CaseSpec (kept separate so tests can build them by hand).
struct SolverSettings {
    Real dx = 0.0;
    Real h = 0.0;
    MlsSettings mls;
    WallCondition wall_condition = WallCondition::FreeSlip;
    Real wall_pressure_floor = 0.0;
    ViscousOperator viscous_operator = ViscousOperator::Mls; ///< physics.viscous_operator
    Real bulk_viscosity = 0.05;                              ///< alpha
    Real artificial_viscosity = 0.05; ///< alpha of Monaghan's pairwise viscosity
    /// alpha of the same pairwise viscosity acting on the velocities reconstructed to the pair's
    /// midpoint with the limited MLS gradients (Frontiere, Raskin & Owen 2017): it damps what a
    /// linear field does not explain, chiefly the odd-even modes the MLS gradient does not see.
    Real reconstructed_viscosity = 0.0;
    bool clip_tension = true;     ///< fluid stress uses max(p, 0): no tension at free surfaces
    Real density_diffusion = 0.1; ///< delta
    Real shifting = 1.0;          ///< A of the particle shifting; 0 = off
    /// Every N steps the density is re-initialised from the particles' kernel number density
    /// (reinit_density); 0 = off. For domains without a free surface.
    int density_reinit_interval = 0;
    bool density_diffusion_interfaces = false; ///< across fluids, on the pressure
    Real cfl = 0.25, viscous_cfl = 0.125, force_cfl = 0.25;
    Real max_dt = 1.0;
    Real min_dt = 0.0;
    Real skin_factor = 0.1;         ///< neighbour skin as a fraction of the support radius
    Real wall_margin_factor = 0.25; ///< fluid particles are kept this many dx off wall surfaces
    int reorder_interval = 50;      ///< sort particles by cell every N neighbour rebuilds
    Vec<3> gravity = Vec<3>(0, -9.81, 0);
    bool hydrostatic_init = true;
    TimeIntegrator integrator = TimeIntegrator::Midpoint; ///< time.integrator
};

/// The largest |lambda dt| on the negative real axis for which a scheme's step of y' = lambda y
/// does not grow: 2 for the explicit midpoint rule (1 + z + z^2/2), 1 for the PEC scheme, whose
/// step has the characteristic polynomial mu^2 - (1 + 3z/2) mu + z/2 (docs/formulation.md,
/// "Time integration").
constexpr Real real_axis_stability_limit(TimeIntegrator scheme) {
    return scheme == TimeIntegrator::Pec ? 1.0 : 2.0;
}

template <int Dim>
struct GlobalQuantities {
    Real time = 0.0, dt = 0.0;
    Real kinetic = 0.0, potential = 0.0, internal = 0.0;
    Vec<Dim> momentum = Vec<Dim>::Zero();
    Real angular_momentum = 0.0; ///< z component (2D) or norm (3D)
    Real max_speed = 0.0;
    std::vector<Real> mass, volume;         ///< per fluid
    std::vector<Real> front_min, front_max; ///< per fluid, along x
    Real total_energy() const { return kinetic + potential + internal; }
};

} // namespace mlsph
