// CaseSpec -> Scene: fluid and wall particles on one lattice, the wall geometry, and the checks
// that refuse a case before (or while) allocating it: the Setup shared by the estimate and the
// build, then the build from its parts (geometry/scene_setup.hpp). See docs/geometry.md.
#include "mlsph/geometry/scene.hpp"

#include "geometry/scene_setup.hpp"
#include "mlsph/kernels/kernels.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace mlsph {

namespace {

using namespace scene_detail;

template <int Dim>
Setup<Dim> prepare(const CaseSpec& spec) {
    Setup<Dim> s;
    if (spec.dimension != Dim)
        fail_key(spec, "dimension", std::to_string(spec.dimension),
                 fmt::format("the scene is being built in {}D", Dim));
    const Real dx = spec.spacing;
    if (!(dx > 0.0) || !std::isfinite(dx))
        fail_key(spec, "particles.spacing", num(dx), "the particle spacing must be positive");
    if (!(spec.h_over_dx > 0.0))
        fail_key(spec, "particles.h_over_dx", num(spec.h_over_dx), "h / dx must be positive");
    s.dx = dx;
    s.cell_volume = std::pow(dx, Dim);
    s.support_radius = kernel_support_factor(spec.kernel) * spec.h_over_dx * dx;
    s.delta = tie_break_offset<Dim>(dx);

    if (spec.walls.layers < 0)
        fail_key(spec, "walls.layers", std::to_string(spec.walls.layers),
                 "the number of wall layers must be >= 0 (0 = fill the kernel support)");
    s.layers = spec.walls.layers > 0 ? spec.walls.layers
                                     : static_cast<int>(std::ceil(s.support_radius / dx - 1e-9));
    s.layers = std::max(s.layers, 1);

    if (spec.fluids.empty())
        fail_key(spec, "fluid", "", "the case has no [[fluid]]");

    // Periodic domain.
    bool any_periodic = false;
    for (int k = 0; k < Dim; ++k)
        any_periodic = any_periodic || spec.domain.periodic[static_cast<std::size_t>(k)];
    if (spec.domain.box) {
        const RegionSpec& b = *spec.domain.box;
        if (b.shape != RegionSpec::Shape::Box)
            fail(b.where, "", "the domain must be a box");
        const Region<Dim> r = make_region<Dim>(b, "domain.box");
        s.domain.box = r.bbox;
        for (int k = 0; k < Dim; ++k) {
            const bool p = spec.domain.periodic[static_cast<std::size_t>(k)];
            s.domain.periodic[static_cast<std::size_t>(k)] = p;
            if (!p)
                continue;
            const Real L = r.bbox.hi[k] - r.bbox.lo[k];
            if (L < 2.0 * s.support_radius)
                fail(b.where, "",
                     fmt::format("the periodic length in {} ({}) must be at least twice the "
                                 "kernel support radius ({})",
                                 axis_name(k), num(L), num(s.support_radius)));
            const Real cells = L / dx;
            if (std::abs(cells - std::round(cells)) > 1e-6 * std::max(1.0, cells))
                fail(b.where, "",
                     fmt::format("the periodic length in {} ({}) must be a whole number of "
                                 "particle spacings (dx = {}; {} spacings)",
                                 axis_name(k), num(L), num(dx), num(cells)));
        }
    } else if (any_periodic) {
        fail_key(spec, "domain.periodic", "", "a periodic direction needs a domain box");
    }

    // Tank and its walled sides (none in a periodic direction).
    if (spec.walls.tank) {
        const RegionSpec& t = *spec.walls.tank;
        if (t.shape != RegionSpec::Shape::Box)
            fail(t.where, "", "the tank must be a box");
        const Region<Dim> r = make_region<Dim>(t, "walls.tank");
        s.tank.present = true;
        s.tank.box = r.bbox;
        s.tank.key = r.key;
        for (int k = 0; k < Dim; ++k)
            if (!(r.bbox.hi[k] > r.bbox.lo[k]))
                fail(t.where, "", fmt::format("the tank has zero extent in {}", axis_name(k)));
        for (const std::string& side : spec.walls.tank_sides) {
            const auto e =
                static_cast<int>(std::find(tank_side_words.begin(), tank_side_words.end(), side) -
                                 tank_side_words.begin());
            const int k = e < 2 * Dim ? e / 2 : -1;
            const bool hi = e % 2 == 1;
            if (k < 0)
                fail_key(spec, "walls.sides", "\"" + side + "\"",
                         Dim == 2 ? "a tank side is one of left, right, bottom, top"
                                  : "a tank side is one of left, right, bottom, top, back, front");
            if (s.domain.periodic[static_cast<std::size_t>(k)])
                continue; // a periodic direction has no walls
            (hi ? s.tank.wall_hi : s.tank.wall_lo)[static_cast<std::size_t>(k)] = true;
        }
    }

    // The lattice: anchored at the tank's min corner, else the domain's, else the origin.
    if (s.tank.present)
        s.origin = s.tank.box.lo;
    else if (spec.domain.box)
        s.origin = s.domain.box.lo;
    for (int k = 0; k < Dim; ++k)
        s.lattice[static_cast<std::size_t>(k)] = Lattice1D{s.origin[k], dx};

    const Real ratio = s.support_radius / dx;
    s.estimate.neighbours = Dim == 2 ? std::numbers::pi * ratio * ratio
                                     : 4.0 / 3.0 * std::numbers::pi * ratio * ratio * ratio;
    s.estimate.bytes_per_particle = 400.0 + 40.0 * s.estimate.neighbours;
    const double limit = spec.max_memory_gib * 1024.0 * 1024.0 * 1024.0;
    auto refuse_size = [&](double count, double lattice_points) {
        if (count * s.estimate.bytes_per_particle > limit)
            fail_key(
                spec, "particles.spacing", num(dx),
                fmt::format("the case needs an estimated {:.3g} GiB ({:.4g} particles at {:.0f} "
                            "bytes each), more than max_memory_gib = {}; increase the spacing "
                            "or max_memory_gib",
                            count * s.estimate.bytes_per_particle / (1024.0 * 1024.0 * 1024.0),
                            count, s.estimate.bytes_per_particle, num(spec.max_memory_gib)));
        if (!(count <= 2.0e9 && lattice_points <= 4.0e9))
            fail_key(spec, "particles.spacing", num(dx),
                     fmt::format("the case needs about {:.4g} particles (a region's bounding box "
                                 "holds {:.4g} lattice points), more than the 2^31 supported",
                                 count, lattice_points));
    };

    // The tank's wall particles are counted before their coordinates are listed: a tank of
    // 1e7 spacings (or 1e30 m) must be refused, not allocated (or overflow the indices).
    if (s.tank.present && s.tank.any_wall()) {
        double all = 1.0, inner = 1.0, longest = 0.0;
        for (int k = 0; k < Dim; ++k) {
            const auto ku = static_cast<std::size_t>(k);
            const bool periodic = s.domain.periodic[ku];
            const Real a = periodic ? s.domain.box.lo[k] : s.tank.box.lo[k];
            const Real b = periodic ? s.domain.box.hi[k] : s.tank.box.hi[k];
            const double n = (b - a) / dx + 1.0;
            const double walls = (s.tank.wall_lo[ku] ? 1.0 : 0.0) * s.layers +
                                 (s.tank.wall_hi[ku] ? 1.0 : 0.0) * s.layers;
            all *= n + walls;
            inner *= n;
            longest = std::max(longest, n + walls);
        }
        refuse_size(all - inner, std::max(longest, lattice_box_count<Dim>(s.lattice, s.tank.box)));
    }

    // Tank wall coordinates per direction and the wall slabs.
    list_tank_walls(s);

    // Regions.
    for (std::size_t i = 0; i < spec.walls.obstacles.size(); ++i)
        s.obstacles.push_back(
            make_region<Dim>(spec.walls.obstacles[i], fmt::format("walls.obstacle[{}]", i)));
    s.fluid_regions.resize(spec.fluids.size());
    for (std::size_t f = 0; f < spec.fluids.size(); ++f) {
        const FluidSpec& fl = spec.fluids[f];
        if (fl.regions.empty())
            fail(fl.where, fl.name.empty() ? "" : "\"" + fl.name + "\"",
                 "the fluid has no region and so no particles");
        if (!(fl.density > 0.0))
            fail(fl.where, num(fl.density), "the fluid density must be positive");
        for (std::size_t r = 0; r < fl.regions.size(); ++r)
            s.fluid_regions[f].push_back(
                make_region<Dim>(fl.regions[r], fmt::format("fluid[{}].region[{}]", f, r)));
    }

    // (a) The memory estimate, before anything is allocated.
    double count = 0.0;
    double lattice_guard = 0.0;
    for (const auto& regions : s.fluid_regions)
        for (const auto& r : regions) {
            count += r.volume / s.cell_volume;
            lattice_guard = std::max(lattice_guard, lattice_box_count<Dim>(s.lattice, r.bbox));
        }
    for (const auto& r : s.obstacles) {
        count += r.volume / s.cell_volume;
        lattice_guard = std::max(lattice_guard, lattice_box_count<Dim>(s.lattice, r.bbox));
    }
    if (s.tank.present && s.tank.any_wall()) {
        double all = 1.0, inner = 1.0;
        for (int k = 0; k < Dim; ++k) {
            const auto& c = s.wall_coords[static_cast<std::size_t>(k)];
            all *= static_cast<double>(c.size());
            inner *= static_cast<double>(
                std::count_if(c.begin(), c.end(), [](const WallCoord& w) { return !w.wall; }));
        }
        count += all - inner;
    }
    s.estimate.particles = count;
    s.estimate.bytes = count * s.estimate.bytes_per_particle;
    refuse_size(count, lattice_guard);
    check_probes(spec, s);
    return s;
}

} // namespace

template <int Dim>
SceneEstimate estimate_scene(const CaseSpec& spec) {
    return prepare<Dim>(spec).estimate;
}

template <int Dim>
Scene<Dim> build_scene(const CaseSpec& spec) {
    Setup<Dim> s = prepare<Dim>(spec);
    const Real dx = s.dx;

    Scene<Dim> scene;
    scene.spacing = dx;
    scene.wall_layers = (s.tank.present && s.tank.any_wall()) ? s.layers : 0;
    scene.lattice_origin = s.origin;
    scene.domain = s.domain;
    for (const auto& b : s.slabs)
        scene.walls.add_box(b);
    for (const auto& r : s.obstacles) {
        if (r.polygon) {
            if constexpr (Dim == 2)
                scene.walls.add_polygon(r.vertices);
        } else {
            scene.walls.add_box(r.bbox);
        }
    }

    auto& ps = scene.particles;
    ps.reserve(static_cast<Index>(std::min(s.estimate.particles * 1.05 + 64.0, 2.0e9)));

    // ---- fluid particles ----
    add_fluid_particles(spec, s, scene);

    // ---- wall particles ----
    const Index first_wall = ps.size();
    add_wall_particles(spec, s, scene);
    scene.wall_count = ps.size() - first_wall;

    // ---- summary ----
    scene.bounds.lo.setConstant(std::numeric_limits<Real>::infinity());
    scene.bounds.hi.setConstant(-std::numeric_limits<Real>::infinity());
    for (const auto& x : ps.position) {
        scene.bounds.lo = scene.bounds.lo.cwiseMin(x);
        scene.bounds.hi = scene.bounds.hi.cwiseMax(x);
    }
    scene.estimated_bytes = static_cast<double>(ps.size()) * s.estimate.bytes_per_particle;
    return scene;
}

template SceneEstimate estimate_scene<2>(const CaseSpec&);
template SceneEstimate estimate_scene<3>(const CaseSpec&);
template Scene<2> build_scene<2>(const CaseSpec&);
template Scene<3> build_scene<3>(const CaseSpec&);

} // namespace mlsph
