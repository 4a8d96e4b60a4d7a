// CaseSpec -> Scene: fluid and wall particles on one lattice, the wall geometry, and the checks
// that refuse a case before (or while) allocating it. See docs/geometry.md.
#include "mlsph/geometry/scene.hpp"

#include "mlsph/case/case_error.hpp"
#include "mlsph/kernels/kernels.hpp"
#include "mlsph/physics/tait_eos.hpp"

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
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace mlsph {

namespace {

using CgalKernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalPoint = CgalKernel::Point_2;
using CgalPolygon = CGAL::Polygon_2<CgalKernel>;

// ---- diagnostics ----

[[noreturn]] void fail(const SourceRef& where, std::string value, std::string message) {
    Diagnostic d = make_diagnostic(where, std::move(message));
    d.value = std::move(value);
    throw CaseError(std::move(d));
}

[[noreturn]] void fail_key(const CaseSpec& spec, std::string key, std::string value,
                           std::string message) {
    SourceRef where;
    where.file = spec.source_file;
    where.key = std::move(key);
    fail(where, std::move(value), std::move(message));
}

std::string num(double v) {
    return fmt::format("{:.6g}", v);
}

template <int Dim>
std::string point_str(const Vec<Dim>& x) {
    std::string s = "(";
    for (int k = 0; k < Dim; ++k) {
        if (k > 0)
            s += ", ";
        s += num(x[k]);
    }
    return s + ")";
}

const char* axis_name(int k) {
    return k == 0 ? "x" : k == 1 ? "y" : "z";
}

/// A key for messages: the region's dotted key, or a fallback when the reader left it empty.
std::string key_of(const SourceRef& where, const std::string& fallback) {
    return where.key.empty() ? fallback : where.key;
}

// ---- initial disorder ----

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
// a walled direction; an open side lets fluid out), or that deep inside an obstacle.
template <int Dim>
void check_probe_point(const CaseSpec& spec, const Setup<Dim>& s,
                       const WallGeometry<Dim>& obstacles, const std::string& key,
                       const std::array<double, 3>& p) {
    Vec<Dim> x;
    for (int k = 0; k < Dim; ++k)
        x[k] = p[static_cast<std::size_t>(k)];
    const Real R = s.support_radius;
    auto where = [&](const std::string& what) {
        fail_key(spec, key, point_str<Dim>(x),
                 fmt::format("the probe lies {}: no fluid can come within its kernel support "
                             "(radius {} m), so it would read 0 for the whole run",
                             what, num(R)));
    };
    for (int k = 0; k < Dim; ++k) {
        const auto ku = static_cast<std::size_t>(k);
        if (s.domain.periodic[ku] && (x[k] < s.domain.box.lo[k] || x[k] > s.domain.box.hi[k]))
            fail_key(spec, key, point_str<Dim>(x),
                     fmt::format("the probe lies outside the periodic domain box in {} [{}, {}]; "
                                 "give its position inside the box",
                                 axis_name(k), num(s.domain.box.lo[k]), num(s.domain.box.hi[k])));
        if (s.tank.present && ((s.tank.wall_lo[ku] && x[k] < s.tank.box.lo[k] - R) ||
                               (s.tank.wall_hi[ku] && x[k] > s.tank.box.hi[k] + R)))
            where(fmt::format("outside the tank ({}) in {} [{}, {}], beyond its wall", s.tank.key,
                              axis_name(k), num(s.tank.box.lo[k]), num(s.tank.box.hi[k])));
    }
    if (!obstacles.empty() && obstacles.signed_distance(x) < -R)
        where(fmt::format("inside an obstacle, {} m from its surface",
                          num(-obstacles.signed_distance(x))));
}

template <int Dim>
void check_probes(const CaseSpec& spec, const Setup<Dim>& s) {
    WallGeometry<Dim> obstacles;
    for (const auto& r : s.obstacles) {
        if (r.polygon) {
            if constexpr (Dim == 2)
                obstacles.add_polygon(r.vertices);
        } else {
            obstacles.add_box(r.bbox);
        }
    }
    auto path = [](const char* kind, std::size_t i, const char* key) {
        return fmt::format("probe.{}[{}].{}", kind, i, key);
    };
    for (std::size_t i = 0; i < spec.point_probes.size(); ++i)
        check_probe_point(spec, s, obstacles, path("point", i, "position"),
                          spec.point_probes[i].position);
    for (std::size_t i = 0; i < spec.line_probes.size(); ++i) {
        check_probe_point(spec, s, obstacles, path("line", i, "start"), spec.line_probes[i].start);
        check_probe_point(spec, s, obstacles, path("line", i, "end"), spec.line_probes[i].end);
    }
    for (std::size_t i = 0; i < spec.segment_probes.size(); ++i) {
        check_probe_point(spec, s, obstacles, path("segment", i, "start"),
                          spec.segment_probes[i].start);
        check_probe_point(spec, s, obstacles, path("segment", i, "end"),
                          spec.segment_probes[i].end);
    }
}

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
            const auto e = static_cast<int>(
                std::find(tank_side_words.begin(), tank_side_words.end(), side) -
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

    const Real Ldx = s.layers * dx;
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
    const Real V = s.cell_volume;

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
            Index in_region = 0;
            for_each_candidate_point<Dim>(s.lattice, reg, s.delta, [&](const Vec<Dim>& x) {
                const Vec<Dim> xp = x + s.delta;
                if (!reg.contains(xp))
                    return;
                ++in_region;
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
                    xi = s.domain.wrap(
                        x + spec.jitter * dx * ball_offset<Dim>(spec.jitter_seed, ps.size()));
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

    // ---- wall particles ----
    const Real rho_w = spec.fluids.front().density;
    const Index first_wall = ps.size();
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
        Index in_region = 0;
        for_each_candidate_point<Dim>(s.lattice, reg, s.delta, [&](const Vec<Dim>& x) {
            const Vec<Dim> xp = x + s.delta;
            if (!reg.contains(xp))
                return;
            ++in_region;
            for (int k = 0; k < Dim; ++k)
                if (s.domain.periodic[static_cast<std::size_t>(k)] &&
                    (xp[k] < s.domain.box.lo[k] || xp[k] >= s.domain.box.hi[k]))
                    fail(reg.spec->where, "",
                         fmt::format("the obstacle reaches outside the periodic domain box in {} "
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
