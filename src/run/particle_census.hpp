#pragma once
// Counts and sums over the particles that the progress display and the summary report: fluid
// lost or escaped over a wall, and the potential-energy scale of the energy figures.
#include "mlsph/case/case_spec.hpp"
#include "mlsph/core/particle_set.hpp"
#include "mlsph/core/types.hpp"
#include "mlsph/geometry/wall_geometry.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <optional>

namespace mlsph::run_detail {

/// Potential energy of the fluid above its lowest particle: the scale against which energy
/// drift is measured (the total energy itself depends on the origin). 0 without gravity.
template <int Dim>
double potential_energy_scale(const ParticleSet<Dim>& ps, const std::array<double, 3>& gravity) {
    Vec<Dim> g;
    for (int k = 0; k < Dim; ++k)
        g[k] = gravity[static_cast<std::size_t>(k)];
    const Real gn = g.norm();
    if (gn == 0.0)
        return 0.0;
    Real lo = std::numeric_limits<Real>::infinity();
    for (Index i = 0; i < ps.size(); ++i)
        if (ps.kind[i] == ParticleKind::Fluid)
            lo = std::min(lo, -g.dot(ps.position[i]) / gn);
    double e = 0.0;
    for (Index i = 0; i < ps.size(); ++i)
        if (ps.kind[i] == ParticleKind::Fluid)
            e += ps.mass[i] * gn * (-g.dot(ps.position[i]) / gn - lo);
    return e;
}

/// Fluid particles lost: non-finite, or inside a wall (through it).
template <int Dim>
std::int64_t count_lost(const ParticleSet<Dim>& ps, const WallGeometry<Dim>& walls) {
    std::int64_t lost = 0;
    for (Index i = 0; i < ps.size(); ++i) {
        if (ps.kind[i] != ParticleKind::Fluid)
            continue;
        const auto& x = ps.position[i];
        if (!x.allFinite()) {
            ++lost;
            continue;
        }
        if (!walls.empty() && walls.signed_distance(x) < 0.0)
            ++lost;
    }
    return lost;
}

/// Fluid particles that left the tank over the top of a wall (not through it): outside the
/// tank's extent. Reported, not hidden. 0 without a tank.
template <int Dim>
std::int64_t count_escaped(const ParticleSet<Dim>& ps, const std::optional<RegionSpec>& tank) {
    if (!tank)
        return 0;
    const auto& t = *tank;
    std::int64_t n = 0;
    for (Index i = 0; i < ps.size(); ++i) {
        if (ps.kind[i] != ParticleKind::Fluid)
            continue;
        bool out = false;
        for (int k = 0; k < Dim; ++k)
            out = out || ps.position[i][k] < t.box_min[k] || ps.position[i][k] > t.box_max[k];
        n += out;
    }
    return n;
}

} // namespace mlsph::run_detail
