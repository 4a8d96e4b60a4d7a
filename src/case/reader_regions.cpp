// The case reader's structured values: boxes, simple polygons, regions and the analytic initial
// fields of [[fluid.region]]. Their keys are declared in case_keys.cpp like every other key; their
// values keep readers of their own, since a box or a polygon is more than a type and a range.
#include "case/reader_detail.hpp"

#include "case/expression.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace mlsph::reading {
namespace {

using P2 = std::array<double, 2>;

double orient(const P2& o, const P2& a, const P2& b) {
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

int sign(double x) {
    return (x > 0) - (x < 0);
}

/// q lies in the bounding box of segment p-r (q collinear with it).
bool within(const P2& p, const P2& q, const P2& r) {
    return std::min(p[0], r[0]) <= q[0] && q[0] <= std::max(p[0], r[0]) &&
           std::min(p[1], r[1]) <= q[1] && q[1] <= std::max(p[1], r[1]);
}

bool segments_touch(const P2& p1, const P2& p2, const P2& p3, const P2& p4) {
    const int d1 = sign(orient(p3, p4, p1)), d2 = sign(orient(p3, p4, p2));
    const int d3 = sign(orient(p1, p2, p3)), d4 = sign(orient(p1, p2, p4));
    if (d1 * d2 < 0 && d3 * d4 < 0)
        return true;
    return (d1 == 0 && within(p3, p1, p4)) || (d2 == 0 && within(p3, p2, p4)) ||
           (d3 == 0 && within(p1, p3, p2)) || (d4 == 0 && within(p1, p4, p2));
}

/// Empty if the closed polygon is simple, else what is wrong.
std::string polygon_problem(const std::vector<P2>& v) {
    const std::size_t n = v.size();
    for (std::size_t i = 0; i < n; ++i)
        if (v[i] == v[(i + 1) % n])
            return fmt::format("vertices {} and {} are the same point{}", i, (i + 1) % n,
                               i + 1 == n ? " (do not repeat the first vertex at the end)" : "");
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j) {
            const P2 &a = v[i], &b = v[(i + 1) % n], &p = v[j], &q = v[(j + 1) % n];
            const bool adjacent = j == i + 1 || (i == 0 && j == n - 1);
            bool bad = false;
            if (adjacent) {
                // Edges a-b and b-c (sharing b) overlap only if collinear and folding back.
                const P2& shared = j == i + 1 ? b : a;
                const P2& u = j == i + 1 ? a : b;
                const P2& w = j == i + 1 ? q : p;
                const double dot = (u[0] - shared[0]) * (w[0] - shared[0]) +
                                   (u[1] - shared[1]) * (w[1] - shared[1]);
                bad = orient(shared, u, w) == 0.0 && dot > 0.0;
            } else {
                bad = segments_touch(a, b, p, q);
            }
            if (bad)
                return fmt::format("polygon is self-intersecting: edge {}-{} meets edge {}-{}", i,
                                   (i + 1) % n, j, (j + 1) % n);
        }
    double area2 = 0.0;
    for (std::size_t i = 0; i < n; ++i)
        area2 += v[i][0] * v[(i + 1) % n][1] - v[(i + 1) % n][0] * v[i][1];
    if (area2 == 0.0)
        return "polygon has zero area";
    return {};
}

} // namespace

bool read_box(Ctx& c, const toml::node& n, const std::string& key, RegionSpec& out) {
    const auto* t = n.as_table();
    if (!t) {
        c.error(
            n, key,
            fmt::format("expected a table {{ min = [...], max = [...] }}, got {}", type_name(n)));
        return false;
    }
    check_keys(c, *t, key, std::vector<std::string_view>{"min", "max"});
    std::array<double, 3> lo{}, hi{};
    const bool ok_lo = read_vector(c, *t, key, "min", lo, true);
    const bool ok_hi = read_vector(c, *t, key, "max", hi, true);
    if (!ok_lo || !ok_hi)
        return false;
    const std::size_t m = t->get("min")->as_array()->size();
    if (t->get("max")->as_array()->size() != m)
        return false;
    for (std::size_t d = 0; d < m; ++d)
        if (!(lo[d] < hi[d])) {
            c.error(*t->get("max"), join_path(key, "max"),
                    fmt::format("box min must be < max in every component; component {} has "
                                "min {} >= max {}",
                                d, format_double(lo[d]), format_double(hi[d])));
            return false;
        }
    out.shape = RegionSpec::Shape::Box;
    out.box_min = lo;
    out.box_max = hi;
    out.polygon.clear();
    out.where = c.ref(n, key);
    return true;
}

namespace {

/// polygon = [[x, y], ...]  (2D only)
bool read_polygon(Ctx& c, const toml::node& n, const std::string& key, RegionSpec& out) {
    if (c.dim == 3) {
        c.error(n, key, "polygon regions are 2D only (case.dimension = 3); use a box");
        return false;
    }
    const auto* a = n.as_array();
    if (!a) {
        c.error(n, key, fmt::format("expected an array of [x, y] vertices, got {}", type_name(n)));
        return false;
    }
    std::vector<P2> v;
    bool ok = true;
    for (std::size_t i = 0; i < a->size(); ++i) {
        const toml::node& e = (*a)[i];
        const std::string ep = index_path(key, i);
        const auto* p = e.as_array();
        if (!p || p->size() != 2) {
            c.error(e, ep,
                    p ? fmt::format("a vertex needs 2 coordinates [x, y], got {}", p->size())
                      : fmt::format("expected a vertex [x, y], got {}", type_name(e)));
            ok = false;
            continue;
        }
        const auto x = as_number(c, (*p)[0], index_path(ep, 0), KeyRange{});
        const auto y = as_number(c, (*p)[1], index_path(ep, 1), KeyRange{});
        if (x && y)
            v.push_back({*x, *y});
        else
            ok = false;
    }
    if (!ok)
        return false;
    if (v.size() < 3) {
        c.error(n, key, fmt::format("a polygon needs at least 3 vertices, got {}", v.size()));
        return false;
    }
    if (const std::string problem = polygon_problem(v); !problem.empty()) {
        c.error(n, key, problem);
        return false;
    }
    out.shape = RegionSpec::Shape::Polygon;
    out.polygon = std::move(v);
    out.where = c.ref(n, key);
    return true;
}

} // namespace

bool read_region(Ctx& c, const toml::table& t, const std::string& path, std::string_view table,
                 RegionSpec& out) {
    check_keys(c, t, path, table);
    const toml::node* box = t.get("box");
    const toml::node* poly = t.get("polygon");
    if (box && poly) {
        c.error(*poly, join_path(path, "polygon"), "give either box or polygon, not both");
        return false;
    }
    if (box)
        return read_box(c, *box, join_path(path, "box"), out);
    if (poly)
        return read_polygon(c, *poly, join_path(path, "polygon"), out);
    c.missing(&t, path,
              "a region needs box = { min = [...], max = [...] } or polygon = [[x, y], ...]");
    return false;
}

namespace {

/// An analytic expression of x, y (and z in 3D), or a plain number; compiled here so that a bad
/// expression is reported with its key and line before any work is done.
bool as_expression(Ctx& c, const toml::node& n, const std::string& key, std::string& out) {
    const char* vars = c.dim == 3 ? "x, y, z" : "x, y";
    if (n.is_number()) {
        const auto v = as_number(c, n, key, KeyRange{});
        if (v)
            out = format_double(*v);
        return v.has_value();
    }
    const auto* str = n.as_string();
    if (!str) {
        c.error(n, key,
                fmt::format("expected an expression of {} (a string) or a number, got {}", vars,
                            type_name(n)));
        return false;
    }
    try {
        detail::Expression e(str->get(), c.dim == 3 ? 3 : 2);
    } catch (const std::invalid_argument& e) {
        c.error(n, key,
                fmt::format("invalid expression: {}; the variables are {}", e.what(), vars));
        return false;
    }
    out = str->get();
    return true;
}

} // namespace

bool read_fluid_region(Ctx& c, const toml::table& t, const std::string& path, RegionSpec& out,
                       bool hydrostatic) {
    bool ok = read_region(c, t, path, "fluid.region", out);
    if (const toml::node* n = t.get("inside")) {
        const std::string kp = join_path(path, "inside");
        if (as_expression(c, *n, kp, out.inside))
            out.inside_where = c.ref(*n, kp);
        else
            ok = false;
    }
    if (const toml::node* n = t.get("velocity")) {
        const std::string kp = join_path(path, "velocity");
        const auto* a = n->as_array();
        const std::size_t want = c.components();
        if (!a) {
            c.error(*n, kp,
                    fmt::format("expected an array of {} expressions, got {}",
                                want ? std::to_string(want) : std::string("2 or 3"),
                                type_name(*n)));
            ok = false;
        } else if (want == 0 ? (a->size() != 2 && a->size() != 3) : a->size() != want) {
            c.error(*n, kp,
                    fmt::format("expected {} expressions (dimension {}), got {}", want, c.dim,
                                a->size()));
            ok = false;
        } else {
            std::vector<std::string> comps(a->size());
            bool all = true;
            for (std::size_t k = 0; k < a->size(); ++k)
                all = as_expression(c, (*a)[k], index_path(kp, k), comps[k]) && all;
            if (all) {
                out.velocity = std::move(comps);
                out.velocity_where = c.ref(*n, kp);
            }
            ok = ok && all;
        }
    }
    if (const toml::node* n = t.get("pressure")) {
        const std::string kp = join_path(path, "pressure");
        if (hydrostatic) {
            c.error(*n, kp,
                    "an initial pressure field needs hydrostatic = false in its [[fluid]] (the "
                    "hydrostatic start would replace it)");
            ok = false;
        } else if (as_expression(c, *n, kp, out.pressure)) {
            out.pressure_where = c.ref(*n, kp);
        } else {
            ok = false;
        }
    }
    return ok;
}

} // namespace mlsph::reading
