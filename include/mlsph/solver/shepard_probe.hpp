#pragma once
// The point probe of [[probe.point]] and of the [[probe.segment]] method "shepard"
// (docs/case-files.md): the kernel-weighted (Shepard) average of the fluid particles within one
// support of a point.
//
// The pressure is normalised by the kernel sum, but never by less than what a quarter-covered
// support would give: sum_j W_j dx^D is about 1 inside the fluid, about 1/2 on a wall face next
// to it, and the part of the support no fluid covers is air at zero gauge pressure. Without the
// floor a lone spray particle at the edge of a sensor point's support read its own pressure at
// full weight: 14 to 28 rho g H on the Buchner wall with no-slip walls, from one particle with
// two neighbours (docs/formulation.md, Sec. 6, "The Shepard sensor's coverage floor"). The
// velocity keeps the plain Shepard average: the air's velocity is not zero, it is unknown.
#include "mlsph/core/domain.hpp"
#include "mlsph/core/particle_set.hpp"
#include "mlsph/core/types.hpp"

#include <algorithm>
#include <cmath>

namespace mlsph {

template <int Dim>
struct ProbeSample {
    Real pressure = 0.0;
    Vec<Dim> velocity = Vec<Dim>::Zero();
    /// sum_j W(|x - x_j|) dx^D over the fluid particles: the share of the support the fluid
    /// covers, in the kernel's weight (about 1 in the bulk of a lattice of spacing dx).
    Real coverage = 0.0;
};

/// Below this coverage the missing fluid counts as air at zero gauge pressure.
inline constexpr Real kProbeCoverageFloor = 0.25;

/// Shepard average of the fluid particles around x (a probe on a wall sees only the fluid side;
/// a dry probe reads 0; across a periodic boundary it sees the nearest images). dx is the lattice
/// spacing of the case.
template <int Dim, class Kernel>
ProbeSample<Dim> shepard_probe(const ParticleSet<Dim>& ps, const Kernel& W,
                               const Domain<Dim>& domain, const Vec<Dim>& x, Real dx) {
    const Real R = W.support_radius();
    Real sw = 0, sp = 0;
    Vec<Dim> sv = Vec<Dim>::Zero();
    for (Index i = 0; i < ps.size(); ++i) {
        if (ps.kind[i] != ParticleKind::Fluid)
            continue;
        const Real r = domain.displacement(ps.position[i], x).norm();
        if (r >= R)
            continue;
        const Real w = W.value(r);
        sw += w;
        sp += w * ps.pressure[i];
        sv += w * ps.velocity[i];
    }
    ProbeSample<Dim> s;
    if (!(sw > 0))
        return s;
    const Real cell = std::pow(dx, Dim);
    s.coverage = sw * cell;
    s.pressure = sp / std::max(sw, kProbeCoverageFloor / cell);
    s.velocity = sv / sw;
    return s;
}

} // namespace mlsph
