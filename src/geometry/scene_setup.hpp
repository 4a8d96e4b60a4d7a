#pragma once
// What a scene build works with (src/geometry/scene_builder.cpp): the lattice, the regions and
// how their lattice points are visited, the tank, and the Setup that the estimate and the build
// share; and the build's parts: the tank walls and obstacles (scene_walls.cpp), the fluid
// particles (scene_fluids.cpp) and the probe checks (scene_checks.cpp).
#include "geometry/scene_diagnostics.hpp"
#include "mlsph/case/case_spec.hpp"
#include "mlsph/core/domain.hpp"
#include "mlsph/geometry/scene.hpp"

#include "case/expression.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace mlsph::scene_detail {

using CgalKernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalPoint = CgalKernel::Point_2;
using CgalPolygon = CGAL::Polygon_2<CgalKernel>;

// ---- lattice ----

/// Tie-break for lattice points lying exactly on a region boundary: containment is evaluated at
/// x + delta, a tiny offset in a generic direction, so that two regions sharing a boundary never
/// both claim a point on it, and round-off cannot flip the answer.
template <int Dim>
Vec<Dim> tie_break_offset(Real dx) {
    Vec<Dim> d;
    const Real c[3] = {1.0, 0.6180339887498949, 0.4142135623730950};
    for (int k = 0; k < Dim; ++k)
        d[k] = 1e-7 * dx * c[k];
    return d;
}

struct Lattice1D {
    Real origin = 0.0;
    Real dx = 1.0;
    Real at(std::int64_t i) const { return origin + (static_cast<Real>(i) + 0.5) * dx; }
    /// A (slightly generous) index range covering [a, b]; points are tested exactly afterwards.
    std::int64_t first(Real a) const {
        return static_cast<std::int64_t>(std::floor((a - origin) / dx - 0.5));
    }
    std::int64_t last(Real b) const {
        return static_cast<std::int64_t>(std::ceil((b - origin) / dx - 0.5));
    }
};

// ---- regions ----

template <int Dim>
struct Region {
    const RegionSpec* spec = nullptr;
    std::string key;
    Box<Dim> bbox;
    bool polygon = false;
    CgalPolygon cgal; // 2D polygons only
    std::vector<Vec2d> vertices;
    double volume = 0.0;
    std::shared_ptr<const detail::Expression> inside; // fluid regions: the "inside" filter

    /// xp is the lattice point already offset by tie_break_offset.
    bool contains(const Vec<Dim>& xp) const {
        if (!bbox.contains(xp))
            return false;
        if (polygon && cgal.bounded_side(CgalPoint(xp[0], xp[1])) != CGAL::ON_BOUNDED_SIDE)
            return false;
        return !inside || (*inside)(xp[0], xp[1], Dim == 3 ? xp[Dim - 1] : 0.0) != 0.0;
    }
};

template <int Dim>
Region<Dim> make_region(const RegionSpec& r, const std::string& fallback_key) {
    Region<Dim> reg;
    reg.spec = &r;
    reg.key = key_of(r.where, fallback_key);
    if (!r.inside.empty())
        reg.inside = std::make_shared<const detail::Expression>(r.inside, Dim);
    if (r.shape == RegionSpec::Shape::Box) {
        reg.volume = 1.0;
        for (int k = 0; k < Dim; ++k) {
            reg.bbox.lo[k] = r.box_min[static_cast<std::size_t>(k)];
            reg.bbox.hi[k] = r.box_max[static_cast<std::size_t>(k)];
            if (!std::isfinite(reg.bbox.lo[k]) || !std::isfinite(reg.bbox.hi[k]))
                fail(r.where, "", "box bounds must be finite numbers");
            if (reg.bbox.hi[k] < reg.bbox.lo[k])
                fail(r.where, "",
                     fmt::format("box.max.{} = {} is below box.min.{} = {}", axis_name(k),
                                 num(reg.bbox.hi[k]), axis_name(k), num(reg.bbox.lo[k])));
            reg.volume *= reg.bbox.hi[k] - reg.bbox.lo[k];
        }
        return reg;
    }
    if constexpr (Dim != 2) {
        fail(r.where, "", "a polygon region is only available in 2D; use a box in 3D");
    } else {
        if (r.polygon.size() < 3)
            fail(r.where, "",
                 fmt::format("a polygon needs at least 3 vertices, got {}", r.polygon.size()));
        reg.polygon = true;
        reg.bbox.lo.setConstant(std::numeric_limits<Real>::infinity());
        reg.bbox.hi.setConstant(-std::numeric_limits<Real>::infinity());
        for (const auto& v : r.polygon) {
            if (!std::isfinite(v[0]) || !std::isfinite(v[1]))
                fail(r.where, "", "polygon vertices must be finite numbers");
            const Vec2d p(v[0], v[1]);
            reg.vertices.push_back(p);
            reg.cgal.push_back(CgalPoint(v[0], v[1]));
            reg.bbox.lo = reg.bbox.lo.cwiseMin(p);
            reg.bbox.hi = reg.bbox.hi.cwiseMax(p);
        }
        if (!reg.cgal.is_simple())
            fail(r.where, "",
                 "the polygon is not simple (its edges cross or touch, or a vertex repeats)");
        reg.volume = std::abs(CGAL::to_double(reg.cgal.area()));
        if (!(reg.volume > 0.0))
            fail(r.where, "", "the polygon has zero area");
    }
    return reg;
}

/// Calls f(index, point) for every lattice point in the index box covering bbox.
template <int Dim, class F>
void for_each_lattice_point(const std::array<Lattice1D, Dim>& lat, const Box<Dim>& bbox, F&& f) {
    std::array<std::int64_t, 3> lo{0, 0, 0}, hi{0, 0, 0};
    for (int k = 0; k < Dim; ++k) {
        lo[static_cast<std::size_t>(k)] = lat[static_cast<std::size_t>(k)].first(bbox.lo[k]);
        hi[static_cast<std::size_t>(k)] = lat[static_cast<std::size_t>(k)].last(bbox.hi[k]);
    }
    Vec<Dim> x;
    std::array<std::int64_t, 3> i{0, 0, 0};
    for (i[2] = lo[2]; i[2] <= hi[2]; ++i[2]) {
        if constexpr (Dim == 3)
            x[2] = lat[2].at(i[2]);
        for (i[1] = lo[1]; i[1] <= hi[1]; ++i[1]) {
            x[1] = lat[1].at(i[1]);
            for (i[0] = lo[0]; i[0] <= hi[0]; ++i[0]) {
                x[0] = lat[0].at(i[0]);
                f(x);
            }
        }
    }
}

/// Number of lattice points of the index box covering bbox (for the sanity guard), in floating
/// point: a huge or far-away box must be refused, not overflow the integer indices.
template <int Dim>
double lattice_box_count(const std::array<Lattice1D, Dim>& lat, const Box<Dim>& bbox) {
    double n = 1.0;
    for (int k = 0; k < Dim; ++k) {
        const auto& l = lat[static_cast<std::size_t>(k)];
        const double lo = (bbox.lo[k] - l.origin) / l.dx, hi = (bbox.hi[k] - l.origin) / l.dx;
        n *= (hi - lo) + 2.0;
        // Indices beyond 2^53 would also lose the exactness of the lattice positions.
        if (!(std::abs(lo) < 0x1.0p53 && std::abs(hi) < 0x1.0p53))
            return std::numeric_limits<double>::infinity();
    }
    return n;
}

/// As for_each_lattice_point, over the points that can lie in reg: a polygon is scanned row by
/// row between its leftmost and rightmost edge crossing, so that a thin slanted polygon costs
/// its own points, not those of its bounding box.
template <int Dim, class F>
void for_each_candidate_point(const std::array<Lattice1D, Dim>& lat, const Region<Dim>& reg,
                              const Vec<Dim>& delta, F&& f) {
    if constexpr (Dim == 2) {
        if (reg.polygon) {
            const auto& ly = lat[1];
            const auto& lx = lat[0];
            const auto& v = reg.vertices;
            for (std::int64_t j = ly.first(reg.bbox.lo[1]); j <= ly.last(reg.bbox.hi[1]); ++j) {
                const Real y = ly.at(j), yp = y + delta[1];
                Real xmin = std::numeric_limits<Real>::infinity(), xmax = -xmin;
                for (std::size_t e = 0; e < v.size(); ++e) {
                    const Vec2d& a = v[e];
                    const Vec2d& b = v[(e + 1) % v.size()];
                    if ((a[1] <= yp) == (b[1] <= yp))
                        continue;
                    const Real x = a[0] + (yp - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
                    xmin = std::min(xmin, x);
                    xmax = std::max(xmax, x);
                }
                if (!(xmin <= xmax))
                    continue;
                // One spacing of slack each side: the exact test is contains() in f's caller.
                const std::int64_t i0 = std::max(lx.first(reg.bbox.lo[0]), lx.first(xmin - lx.dx));
                const std::int64_t i1 = std::min(lx.last(reg.bbox.hi[0]), lx.last(xmax + lx.dx));
                Vec<Dim> x;
                x[1] = y;
                for (std::int64_t i = i0; i <= i1; ++i) {
                    x[0] = lx.at(i);
                    f(x);
                }
            }
            return;
        }
    }
    for_each_lattice_point<Dim>(lat, reg.bbox, f);
}

/// Calls f(x, xp) for every lattice point x inside reg, xp being x + delta (where containment
/// is tested, tie_break_offset); returns how many there were.
template <int Dim, class F>
Index for_each_point_inside(const std::array<Lattice1D, Dim>& lat, const Region<Dim>& reg,
                            const Vec<Dim>& delta, F&& f) {
    Index n = 0;
    for_each_candidate_point<Dim>(lat, reg, delta, [&](const Vec<Dim>& x) {
        const Vec<Dim> xp = x + delta;
        if (!reg.contains(xp))
            return;
        ++n;
        f(x, xp);
    });
    return n;
}

// ---- tank ----

template <int Dim>
struct Tank {
    bool present = false;
    Box<Dim> box;
    std::array<bool, Dim> wall_lo{};
    std::array<bool, Dim> wall_hi{};
    std::string key = "walls.tank";
    bool any_wall() const {
        for (int k = 0; k < Dim; ++k)
            if (wall_lo[static_cast<std::size_t>(k)] || wall_hi[static_cast<std::size_t>(k)])
                return true;
        return false;
    }
};

/// One coordinate of the tank wall particles in one direction; `wall` marks a layer position.
struct WallCoord {
    Real x;
    bool wall;
};

// ---- everything a build needs, shared by the estimate and the build ----

template <int Dim>
struct Setup {
    Real dx = 0.0;
    Real cell_volume = 0.0;
    Real support_radius = 0.0;
    int layers = 0;
    Vec<Dim> origin = Vec<Dim>::Zero();
    std::array<Lattice1D, Dim> lattice{};
    Vec<Dim> delta = Vec<Dim>::Zero();
    Domain<Dim> domain;
    Tank<Dim> tank;
    std::array<std::vector<WallCoord>, Dim> wall_coords; // empty if no tank walls
    std::vector<Box<Dim>> slabs;                         // one per walled side
    std::vector<Region<Dim>> obstacles;
    std::vector<std::vector<Region<Dim>>> fluid_regions; // per fluid
    SceneEstimate estimate;
};

// A probe no fluid can ever reach is a mistake in the case file (a sign or a unit), not a probe
// that reads 0: outside the periodic box, beyond a tank wall by more than the kernel support (in

// ---- the parts of a build ----

/// The tank's wall particle coordinates per direction (s.wall_coords) and its wall slabs
/// (s.slabs), from s.tank, s.layers, s.lattice and s.domain.
template <int Dim>
void list_tank_walls(Setup<Dim>& s);

/// Appends the wall particles: the tank's walls, then every obstacle's lattice points (those not
/// already a wall particle). CaseError for an obstacle outside the periodic box or without a
/// lattice point.
template <int Dim>
void add_wall_particles(const CaseSpec& spec, const Setup<Dim>& s, Scene<Dim>& scene);

/// Appends the fluid particles, fluid by fluid and region by region, with their initial fields
/// and jitter, and fills scene.fluid_counts; scene.walls must hold the walls already. CaseError
/// for overlapping fluids, fluid in or next to a wall, outside the tank or the periodic box, a
/// region without a lattice point, or an initial field the equation of state cannot take.
template <int Dim>
void add_fluid_particles(const CaseSpec& spec, const Setup<Dim>& s, Scene<Dim>& scene);

/// A probe no fluid can ever reach is a mistake in the case file (a sign or a unit), not a probe
/// that reads 0: CaseError naming its key.
template <int Dim>
void check_probes(const CaseSpec& spec, const Setup<Dim>& s);

} // namespace mlsph::scene_detail
