#pragma once
// Pressure on a sensor face of a wall from the load the fluid puts on the wall particles behind
// it (Simulation::wall_load): the [[probe.segment]] method "wall_force" (docs/case-files.md).
// Unlike the Shepard average of the fluid pressure next to the face, it is the force of the
// fluid's momentum balance: in a steady jet against a wall it carries 84 % of the momentum flux
// where the Shepard average reads 62 % (the rest is the pairwise viscosity and the push-out),
// and in a tank at rest it is the hydrostatic pressure (docs/formulation.md, Sec. 6).
#include "mlsph/core/particle_set.hpp"
#include "mlsph/core/types.hpp"

#include <algorithm>
#include <cmath>

namespace mlsph {

/// Normal load per unit length on the face a-b (2D) of a wall, from the last evaluation: each wall
/// particle within two supports behind the face carries its cell of width dx along the face and
/// counts with the overlap of that cell with the face.
template <class Sim>
Real wall_face_pressure(const Sim& sim, const Vec<2>& a, const Vec<2>& b) {
    const auto& ps = sim.particles();
    const Real L = (b - a).norm(), dx = sim.settings().dx;
    const Vec<2> e = (b - a) / L;
    const Vec<2> into = -sim.walls().outward_normal(0.5 * (a + b)); // fluid -> wall
    const Real depth = 2.0 * sim.kernel().support_radius() + dx;
    Real load = 0.0;
    for (Index i = 0; i < ps.size(); ++i) {
        if (ps.kind[i] == ParticleKind::Fluid)
            continue;
        const Vec<2> d = ps.position[i] - a;
        const Real s = d.dot(e), n = d.dot(into);
        if (n <= 0.0 || n > depth)
            continue;
        const Real overlap = std::min(s + 0.5 * dx, L) - std::max(s - 0.5 * dx, Real(0));
        if (overlap > 0.0)
            load += (overlap / dx) * sim.wall_load(i).dot(into);
    }
    return load / L;
}

/// Whether the face a-b lies along a wall surface: its midpoint within dx/2 of the nearest wall
/// and the face parallel to it (what wall_face_pressure needs to know which way the wall is).
template <class Sim>
bool wall_face_along_wall(const Sim& sim, const Vec<2>& a, const Vec<2>& b) {
    if (sim.walls().empty())
        return false;
    const Vec<2> mid = 0.5 * (a + b), e = (b - a).normalized();
    return std::abs(sim.walls().signed_distance(mid)) <= 0.5 * sim.settings().dx &&
           std::abs(e.dot(sim.walls().outward_normal(mid))) < 1e-6;
}

} // namespace mlsph
