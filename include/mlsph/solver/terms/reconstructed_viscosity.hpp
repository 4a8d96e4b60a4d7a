#pragma once
// The reconstructed viscosity's jump: Frontiere, Raskin & Owen (2017), "CRKSPH - A Conservative
// Reproducing Kernel Smoothed Particle Hydrodynamics Scheme", J. Comput. Phys. 332, 160,
// Sec. 2.4: the velocities of i and j extrapolated to their midpoint with their own gradients,
// v_i - phi L_i r / 2 and v_j + phi L_j r / 2 (r = x_i - x_j), so that the viscosity sees only
// the part of v_ij . r a linear field does not explain. Returns phi (L_i + L_j) r . r / 2, the
// part removed. phi is van Leer's limiter of the ratio of the two gradients projected on r: 1
// where they agree, 0 where they disagree in sign (a shock or a kink: the full nodal jump
// acts). Symmetric in i and j, so the pair force stays antisymmetric and central. (Their
// close-pair rule, which restores the nodal jump for pairs closer than the spacing, is not
// needed here: the nodal artificial viscosity acts on every pair.)
#include "mlsph/core/types.hpp"

#include <cmath>

namespace mlsph {

template <class VecD, class MatD>
Real reconstructed_jump(const VecD& r, const MatD& Li, const MatD& Lj) {
    const Real gi = r.dot(Li * r), gj = r.dot(Lj * r);
    if (!(gi * gj > 0.0))
        return 0.0;
    const Real x = std::abs(gi) < std::abs(gj) ? gi / gj : gj / gi; // in (0, 1]
    const Real phi = 4.0 * x / ((1.0 + x) * (1.0 + x));
    return 0.5 * phi * (gi + gj);
}

} // namespace mlsph
