// The wall particles of a scene: the tank's wall layers on the lattice continued through the
// walls, and the obstacles' lattice points. See docs/geometry.md.
#include "geometry/scene_setup.hpp"

namespace mlsph::scene_detail {

template <int Dim>
void list_tank_walls(Setup<Dim>& s) {
    const Real dx = s.dx;
    const Real Ldx = s.layers * dx;
    if (s.tank.present && s.tank.any_wall()) {
        for (int k = 0; k < Dim; ++k) {
            const auto ku = static_cast<std::size_t>(k);
            auto& c = s.wall_coords[ku];
            const Real tlo = s.tank.box.lo[k], thi = s.tank.box.hi[k];
            if (s.tank.wall_lo[ku])
                for (int l = s.layers - 1; l >= 0; --l)
                    c.push_back({tlo - (l + 0.5) * dx, true});
            const bool periodic = s.domain.periodic[ku];
            const Real a = periodic ? s.domain.box.lo[k] : tlo;
            const Real b = periodic ? s.domain.box.hi[k] : thi;
            const auto& lat = s.lattice[ku];
            for (std::int64_t i = lat.first(a); i <= lat.last(b); ++i) {
                const Real x = lat.at(i);
                const Real xp = x + s.delta[k];
                if (xp >= a && (periodic ? xp < b : xp <= b))
                    c.push_back({x, false});
            }
            if (s.tank.wall_hi[ku])
                for (int l = 0; l < s.layers; ++l)
                    c.push_back({thi + (l + 0.5) * dx, true});
        }
        // Slabs: thickness layers*dx normal to the side, spanning the walled extent (including
        // the corners) tangentially; unbounded in effect along a periodic direction.
        Box<Dim> span;
        for (int j = 0; j < Dim; ++j) {
            const auto ju = static_cast<std::size_t>(j);
            if (s.domain.periodic[ju]) {
                const Real L = s.domain.box.hi[j] - s.domain.box.lo[j];
                span.lo[j] = s.domain.box.lo[j] - L;
                span.hi[j] = s.domain.box.hi[j] + L;
            } else {
                span.lo[j] = s.tank.box.lo[j] - (s.tank.wall_lo[ju] ? Ldx : 0.0);
                span.hi[j] = s.tank.box.hi[j] + (s.tank.wall_hi[ju] ? Ldx : 0.0);
            }
        }
        for (int k = 0; k < Dim; ++k) {
            const auto ku = static_cast<std::size_t>(k);
            if (s.tank.wall_lo[ku]) {
                Box<Dim> b = span;
                b.lo[k] = s.tank.box.lo[k] - Ldx;
                b.hi[k] = s.tank.box.lo[k];
                s.slabs.push_back(b);
            }
            if (s.tank.wall_hi[ku]) {
                Box<Dim> b = span;
                b.lo[k] = s.tank.box.hi[k];
                b.hi[k] = s.tank.box.hi[k] + Ldx;
                s.slabs.push_back(b);
            }
        }
    }
}

template <int Dim>
void add_wall_particles(const CaseSpec& spec, const Setup<Dim>& s, Scene<Dim>& scene) {
    const Real dx = s.dx;
    const Real V = s.cell_volume;
    auto& ps = scene.particles;
    const Real rho_w = spec.fluids.front().density;
    auto add_wall = [&](const Vec<Dim>& x) {
        const Index i = ps.add(x, Vec<Dim>::Zero(), rho_w * V, V, -1, ParticleKind::Wall);
        ps.density[static_cast<std::size_t>(i)] = rho_w;
    };
    if (s.tank.present && s.tank.any_wall()) {
        const auto& c = s.wall_coords;
        const std::size_t nz = Dim == 3 ? c[Dim - 1].size() : 1;
        for (std::size_t iz = 0; iz < nz; ++iz)
            for (std::size_t iy = 0; iy < c[1].size(); ++iy)
                for (std::size_t ix = 0; ix < c[0].size(); ++ix) {
                    bool wall = c[0][ix].wall || c[1][iy].wall;
                    Vec<Dim> x;
                    x[0] = c[0][ix].x;
                    x[1] = c[1][iy].x;
                    if constexpr (Dim == 3) {
                        wall = wall || c[2][iz].wall;
                        x[2] = c[2][iz].x;
                    }
                    if (wall)
                        add_wall(x);
                }
    }
    for (std::size_t o = 0; o < s.obstacles.size(); ++o) {
        const Region<Dim>& reg = s.obstacles[o];
        const Index in_region = for_each_point_inside<Dim>(
            s.lattice, reg, s.delta, [&](const Vec<Dim>& x, const Vec<Dim>& xp) {
                for (int k = 0; k < Dim; ++k)
                    if (s.domain.periodic[static_cast<std::size_t>(k)] &&
                        (xp[k] < s.domain.box.lo[k] || xp[k] >= s.domain.box.hi[k]))
                        fail(reg.spec->where, "",
                             fmt::format(
                                 "the obstacle reaches outside the periodic domain box in {} "
                                 "at {}",
                                 axis_name(k), point_str<Dim>(x)));
                for (std::size_t o2 = 0; o2 < o; ++o2)
                    if (s.obstacles[o2].contains(xp))
                        return; // already placed
                for (const auto& b : s.slabs)
                    if (b.contains(xp))
                        return; // already a tank wall particle
                add_wall(x);
            });
        if (in_region == 0)
            fail(reg.spec->where, "",
                 fmt::format("the obstacle holds no lattice point: it is thinner than "
                             "particles.spacing = {}",
                             num(dx)));
    }
}

template void list_tank_walls<2>(Setup<2>&);
template void list_tank_walls<3>(Setup<3>&);
template void add_wall_particles<2>(const CaseSpec&, const Setup<2>&, Scene<2>&);
template void add_wall_particles<3>(const CaseSpec&, const Setup<3>&, Scene<3>&);

} // namespace mlsph::scene_detail
