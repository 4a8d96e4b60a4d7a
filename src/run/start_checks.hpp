#pragma once
// Checks of a case that need its built scene or solver, made before the run starts: warnings
// for the tank's open sides, and the start condition of the density re-initialisation.
#include "mlsph/case/case_error.hpp"
#include "mlsph/case/case_spec.hpp"
#include "mlsph/geometry/scene.hpp"
#include "mlsph/solver/case_settings.hpp"
#include "mlsph/solver/simulation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace mlsph::run_detail {

// A full support gives 1 up to round-off. A free surface's top row sees 0.79 of it and
// the row below 0.995 (Wendland C2, h = 1.3 dx: the figures test_density_reinit prints, its
// corners less), the jittered Taylor-Green start 0.92 (its refusal message).
inline constexpr Real min_reinit_number_density = 0.99;

// The number-density re-initialisation lowers the density wherever the support is truncated:
// at the start every fluid particle must see a full lattice (fluid or wall) around it.
template <int Dim, class Kernel>
void check_density_reinit(Simulation<Dim, Kernel>& sim, const CaseSpec& spec) {
    if (solver_settings(spec).density_reinit_interval <= 0)
        return;
    const std::vector<Real> ratio = sim.number_density_ratio();
    const auto& ps = sim.particles();
    Index worst = -1;
    for (Index i = 0; i < ps.size(); ++i)
        if (ps.kind[i] == ParticleKind::Fluid &&
            (worst < 0 ||
             ratio[static_cast<std::size_t>(i)] < ratio[static_cast<std::size_t>(worst)]))
            worst = i;
    const Real r = worst < 0 ? 1.0 : ratio[static_cast<std::size_t>(worst)];
    if (r >= min_reinit_number_density)
        return;
    std::ostringstream at;
    at << ps.position[worst].transpose();
    throw CaseError(Diagnostic{
        spec.source_file, 0, "stabilisation.density_reinit_interval",
        fmt::format("{}", spec.stabilisation.density_reinit_interval),
        fmt::format("the number-density re-initialisation needs fluid that fills its "
                    "domain on the lattice (walls or periodic sides all round, no free "
                    "surface, no jitter), but the fluid particle at ({}) sees {:.3f} of the "
                    "lattice's kernel number density at the start; set it to 0",
                    at.str(), r)});
}

// The tank's open sides (no wall and not periodic) that a fluid touches (its particles
// within one spacing of the side) or that gravity points out through: one warning each.
template <int Dim>
std::vector<std::string> open_side_warnings(const Scene<Dim>& scene, const CaseSpec& spec) {
    std::vector<std::string> w;
    if (!spec.walls.tank)
        return w;
    const RegionSpec& tank = *spec.walls.tank;
    const Real dx = spec.spacing;
    const auto& ps = scene.particles;
    const std::size_t nf = spec.fluids.size();
    // Per fluid, the extent of its particles.
    std::vector<Vec<Dim>> lo(nf, Vec<Dim>::Constant(std::numeric_limits<Real>::infinity()));
    std::vector<Vec<Dim>> hi(nf, Vec<Dim>::Constant(-std::numeric_limits<Real>::infinity()));
    for (Index i = 0; i < ps.size(); ++i) {
        if (ps.kind[i] != ParticleKind::Fluid || ps.fluid[i] < 0 ||
            static_cast<std::size_t>(ps.fluid[i]) >= nf)
            continue;
        const auto f = static_cast<std::size_t>(ps.fluid[i]);
        lo[f] = lo[f].cwiseMin(ps.position[i]);
        hi[f] = hi[f].cwiseMax(ps.position[i]);
    }
    double g_norm = 0.0;
    for (int k = 0; k < Dim; ++k)
        g_norm = std::max(g_norm, std::abs(spec.gravity[static_cast<std::size_t>(k)]));
    const auto& sides = spec.walls.tank_sides;
    for (int k = 0; k < Dim; ++k) {
        const auto ku = static_cast<std::size_t>(k);
        if (spec.domain.periodic[ku])
            continue;
        for (int up = 0; up < 2; ++up) {
            const auto e = static_cast<std::size_t>(2 * k + up);
            const std::string_view word = tank_side_words[e];
            if (std::find(sides.begin(), sides.end(), word) != sides.end())
                continue;
            const std::string side = fmt::format("{} ({})", word, tank_side_axes[e]);
            for (std::size_t f = 0; f < nf; ++f) {
                if (!(lo[f][k] <= hi[f][k]))
                    continue; // no particles
                const bool touches =
                    up ? hi[f][k] >= tank.box_max[ku] - dx : lo[f][k] <= tank.box_min[ku] + dx;
                if (touches)
                    w.push_back(fmt::format(
                        "fluid '{}' touches the open side {} of the tank (its particles are "
                        "within one spacing of it; that side has no wall and is not "
                        "periodic): fluid can leave there",
                        spec.fluids[f].name, side));
            }
            const double g = spec.gravity[ku];
            if (g_norm > 0.0 && (up ? g : -g) > 1e-12 * g_norm)
                w.push_back(fmt::format(
                    "gravity points out of the tank through the open side {} (g{} = {:g} "
                    "m/s2; that side has no wall and is not periodic): fluid falls out there",
                    side, "xyz"[k], g));
        }
    }
    return w;
}

} // namespace mlsph::run_detail
