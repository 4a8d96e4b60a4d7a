// The fluid particles of a scene: each fluid's regions on the lattice, with the initial
// velocity and pressure fields and the initial disorder, and the checks that refuse a fluid
// where it cannot be. See docs/geometry.md.
#include "geometry/scene_setup.hpp"

#include "mlsph/physics/tait_eos.hpp"

#include <optional>

namespace mlsph::scene_detail {

namespace {

/// SplitMix64 (Steele, Lea & Flood 2014): a tiny generator whose output is fixed by the
/// algorithm, unlike std::uniform_real_distribution's, so a jittered scene is the same on every
/// standard library.
struct SplitMix64 {
    std::uint64_t state;
    std::uint64_t next() {
        std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }
    double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; } // [0, 1)
};

/// A point uniform in the unit ball, drawn from particle i's own stream so that the offset of a
/// particle does not depend on how many others there are or on their order.
template <int Dim>
Vec<Dim> ball_offset(int seed, Index i) {
    SplitMix64 g{(static_cast<std::uint64_t>(seed) << 32) ^ static_cast<std::uint64_t>(i)};
    g.next();
    while (true) {
        Vec<Dim> v;
        for (int k = 0; k < Dim; ++k)
            v[k] = 2.0 * g.uniform() - 1.0;
        if (v.squaredNorm() <= 1.0)
            return v;
    }
}

} // namespace

template <int Dim>
void add_fluid_particles(const CaseSpec& spec, const Setup<Dim>& s, Scene<Dim>& scene) {
    const Real dx = s.dx;
    const Real V = s.cell_volume;
    auto& ps = scene.particles;
    const Real min_clearance = 0.5 * dx - 1e-6 * dx;
    scene.fluid_counts.assign(spec.fluids.size(), 0);
    for (std::size_t f = 0; f < spec.fluids.size(); ++f) {
        const FluidSpec& fl = spec.fluids[f];
        const Real rho0 = fl.density;
        Vec<Dim> v0;
        for (int k = 0; k < Dim; ++k)
            v0[k] = fl.initial_velocity[static_cast<std::size_t>(k)];
        const auto& regions = s.fluid_regions[f];
        for (std::size_t r = 0; r < regions.size(); ++r) {
            const Region<Dim>& reg = regions[r];
            const RegionSpec& rs = *reg.spec;
            // Analytic initial fields (checked by the reader, so they compile).
            std::vector<detail::Expression> vel_expr;
            for (const auto& e : rs.velocity)
                vel_expr.emplace_back(e, Dim);
            std::optional<detail::Expression> p_expr;
            if (!rs.pressure.empty())
                p_expr.emplace(rs.pressure, Dim);
            const TaitEos eos(rho0, fl.eos.bulk_modulus, fl.eos.gamma, fl.eos.background_pressure);
            const Index in_region = for_each_point_inside<
                Dim>(s.lattice, reg, s.delta, [&](const Vec<Dim>& x, const Vec<Dim>& xp) {
                // (b) claimed by an earlier region: the same fluid (a union) or another one.
                for (std::size_t f2 = 0; f2 <= f; ++f2) {
                    const auto& other = s.fluid_regions[f2];
                    const std::size_t rend = f2 == f ? r : other.size();
                    for (std::size_t r2 = 0; r2 < rend; ++r2) {
                        if (!other[r2].contains(xp))
                            continue;
                        if (f2 == f)
                            return; // already placed by this fluid
                        fail(reg.spec->where, "",
                             fmt::format("fluid \"{}\" ({}) and fluid \"{}\" ({}) both claim the "
                                         "lattice point {}; fluid regions must not overlap",
                                         fl.name, reg.key, spec.fluids[f2].name, other[r2].key,
                                         point_str<Dim>(x)));
                    }
                }
                // (d) outside the tank (in a walled direction) or the periodic box.
                for (int k = 0; k < Dim; ++k) {
                    const auto ku = static_cast<std::size_t>(k);
                    if (s.domain.periodic[ku] &&
                        (xp[k] < s.domain.box.lo[k] || xp[k] >= s.domain.box.hi[k]))
                        fail(reg.spec->where, "",
                             fmt::format("fluid outside every wall: the lattice point {} of "
                                         "fluid \"{}\" is outside the periodic domain box in {} "
                                         "[{}, {}]",
                                         point_str<Dim>(x), fl.name, axis_name(k),
                                         num(s.domain.box.lo[k]), num(s.domain.box.hi[k])));
                    if ((s.tank.wall_lo[ku] && xp[k] < s.tank.box.lo[k]) ||
                        (s.tank.wall_hi[ku] && xp[k] > s.tank.box.hi[k]))
                        fail(reg.spec->where, "",
                             fmt::format("fluid outside every wall: the lattice point {} of "
                                         "fluid \"{}\" is outside the tank ({}) in {} [{}, {}]",
                                         point_str<Dim>(x), fl.name, s.tank.key, axis_name(k),
                                         num(s.tank.box.lo[k]), num(s.tank.box.hi[k])));
                }
                // (c) inside (or closer than dx/2 to) a wall or an obstacle.
                if (!scene.walls.empty()) {
                    const Real d = scene.walls.signed_distance(x);
                    if (d < min_clearance)
                        fail(reg.spec->where, "",
                             fmt::format("fluid \"{}\" overlaps a wall or obstacle: its lattice "
                                         "point {} {} {}; a fluid must keep dx/2 = {} from "
                                         "every wall surface",
                                         fl.name, point_str<Dim>(x),
                                         d < 0.0 ? "lies inside a wall, at depth"
                                                 : "is only this far from a wall surface:",
                                         num(std::abs(d)), num(0.5 * dx)));
                }
                // Initial disorder (particles.jitter): off the lattice point by at most
                // jitter * dx, before the initial fields are evaluated, so that they hold at
                // the particle's actual position. Lattice points keep dx/2 from every wall and dx
                // from each other, so with jitter < 1/2 no particle enters a wall and no two
                // coincide.
                Vec<Dim> xi = x;
                if (spec.jitter > 0.0)
                    xi = s.domain.wrap(x + spec.jitter * dx *
                                               ball_offset<Dim>(spec.jitter_seed, ps.size()));
                const double z = Dim == 3 ? xi[Dim - 1] : 0.0;
                Vec<Dim> vi = v0;
                for (std::size_t k = 0; k < vel_expr.size(); ++k) {
                    vi[static_cast<int>(k)] = vel_expr[k](xi[0], xi[1], z);
                    if (!std::isfinite(vi[static_cast<int>(k)]))
                        fail(rs.velocity_where, rs.velocity[k],
                             fmt::format("the initial velocity component {} is {} at {}",
                                         axis_name(static_cast<int>(k)),
                                         num(vi[static_cast<int>(k)]), point_str<Dim>(xi)));
                }
                Real rho = rho0;
                if (p_expr) {
                    const Real p = (*p_expr)(xi[0], xi[1], z);
                    rho = eos.density(eos.background() + p);
                    if (!std::isfinite(p) || !std::isfinite(rho) || !(rho > 0.0))
                        fail(rs.pressure_where, rs.pressure,
                             fmt::format("the initial pressure is {} at {}, which the equation of "
                                         "state of fluid \"{}\" cannot take (it needs p > -{})",
                                         num(p), point_str<Dim>(xi), fl.name,
                                         num(fl.eos.bulk_modulus)));
                }
                // The mass follows the density, so that V = m / rho stays the lattice volume
                // (as for the solver's hydrostatic start).
                const Index i =
                    ps.add(xi, vi, rho * V, V, static_cast<std::int32_t>(f), ParticleKind::Fluid);
                ps.density[static_cast<std::size_t>(i)] = rho;
                ++scene.fluid_counts[f];
            });
            // (e) a region without particles.
            if (in_region == 0)
                fail(reg.spec->where, "",
                     fmt::format("the region of fluid \"{}\" holds no lattice point: it is "
                                 "thinner than particles.spacing = {} (points lie at the lattice "
                                 "origin {} + (i + 1/2) dx)",
                                 fl.name, num(dx), point_str<Dim>(s.origin)));
        }
        if (scene.fluid_counts[f] == 0)
            fail(fl.where, "", fmt::format("fluid \"{}\" has no particles", fl.name));
    }
}

template void add_fluid_particles<2>(const CaseSpec&, const Setup<2>&, Scene<2>&);
template void add_fluid_particles<3>(const CaseSpec&, const Setup<3>&, Scene<3>&);

} // namespace mlsph::scene_detail
