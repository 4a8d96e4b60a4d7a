#pragma once
// The schemes: which terms the rate passes run, in which order (terms/term.hpp says what a term
// and a scheme are). Simulation picks one of the four once an evaluation, from whether a fluid
// is viscous and from the MLS derivative (plain kernel or MLS); inside a scheme each term's
// settings switch it on or off. Adding a term: a file under terms/ and a line in the lists
// below (the order is the order of the hooks: it fixes the rounding, keep it).
#include "mlsph/solver/terms/bulk_viscosity.hpp"
#include "mlsph/solver/terms/delta_diffusion.hpp"
#include "mlsph/solver/terms/dissipative_bound.hpp"
#include "mlsph/solver/terms/mass_equation.hpp"
#include "mlsph/solver/terms/morris_viscosity.hpp"
#include "mlsph/solver/terms/pairwise_viscosity.hpp"
#include "mlsph/solver/terms/shifting_gradient.hpp"
#include "mlsph/solver/terms/stress_divergence.hpp"
#include "mlsph/solver/terms/tension_clip.hpp"
#include "mlsph/solver/terms/term.hpp"
#include "mlsph/solver/terms/viscous_stress.hpp"

namespace mlsph {

/// Inviscid fluids: the stress -(p + q) I of (11) with the tension clip, its divergence (9),
/// the pairwise viscosity, the shifting gradient, the mass equation (8) with its diffusion and
/// the step bound. Plain: the plain-kernel baseline's symmetric momentum.
template <bool Plain>
using InviscidScheme = Scheme<TensionClip, BulkViscosity, PairwiseViscosity, StressDivergence<Plain>,
                              DissipativeBound<Plain>, ShiftingGradient, DeltaDiffusion,
                              MassEquation>;

/// Viscous fluids: the same with the viscous stress of (11) (viscous_operator = Mls) or Morris's
/// pairwise Laplacian (Morris, MorrisNormalised).
template <bool Plain>
using ViscousScheme =
    Scheme<TensionClip, BulkViscosity, MlsViscousStress, PairwiseViscosity, StressDivergence<Plain>,
           DissipativeBound<Plain>, MorrisViscosity, ShiftingGradient, DeltaDiffusion, MassEquation>;

} // namespace mlsph
