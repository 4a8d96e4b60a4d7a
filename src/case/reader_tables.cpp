// The case file's tables, read into a CaseSpec. Each table's keys are checked and read from their
// declarations (case_keys.cpp); what is left here is what a declaration does not say: rules
// between keys (sound_speed or bulk_modulus, min_dt <= max_dt), unique names, and the arrays of
// tables and structured values.
#include "case/reader_detail.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <type_traits>
#include <utility>

namespace mlsph::reading {
namespace {

void read_case_table(Ctx& c, const toml::table& root, CaseSpec& s) {
    const toml::table* t = read_table(c, root, "", "case", true);
    if (!t)
        return;
    if (read_keys(c, *t, "case", "case", s).ok("dimension"))
        c.dim = s.dimension;
}

/// A single table whose keys are all declared scalars of the case.
void read_plain_table(Ctx& c, const toml::table& root, std::string_view name, bool required,
                      CaseSpec& s) {
    if (const toml::table* t = read_table(c, root, "", name, required))
        read_keys(c, *t, std::string(name), name, s);
}

/// One [[fluid]]; whether its name was read.
bool read_fluid(Ctx& c, const toml::table& t, const std::string& p, FluidSpec& f) {
    const KeysRead read = read_keys(c, t, p, "fluid", f, {"sound_speed", "bulk_modulus"});
    const toml::node* c0 = t.get("sound_speed");
    const toml::node* bulk = t.get("bulk_modulus");
    bool ok_c0 = false, ok_bulk = false;
    if (c0 && bulk)
        c.error(*bulk, join_path(p, "bulk_modulus"),
                "give either sound_speed or bulk_modulus, not both");
    else if (!c0 && !bulk)
        c.missing(&t, join_path(p, "sound_speed"),
                  "missing: give exactly one of sound_speed or bulk_modulus");
    else if (c0)
        ok_c0 = read_key(c, t, p, declared("fluid", "sound_speed"), f);
    else
        ok_bulk = read_key(c, t, p, declared("fluid", "bulk_modulus"), f);

    if (read.ok("density") && !read.refused("gamma") && (ok_c0 || ok_bulk)) {
        const double rho = f.density, g = f.eos.gamma;
        if (ok_c0)
            f.eos.bulk_modulus = rho * f.eos.sound_speed * f.eos.sound_speed / g;
        else
            f.eos.sound_speed = std::sqrt(g * f.eos.bulk_modulus / rho);
        const double derived = ok_c0 ? f.eos.bulk_modulus : f.eos.sound_speed;
        if (!std::isfinite(derived) || !(derived > 0.0)) {
            const char* key = ok_c0 ? "sound_speed" : "bulk_modulus";
            c.error(*t.get(key), join_path(p, key),
                    fmt::format("the derived {} ({}) is out of range",
                                ok_c0 ? "bulk_modulus" : "sound_speed", format_double(derived)));
        }
    }

    if (!t.get("region"))
        c.missing(&t, join_path(p, "region"),
                  "each fluid needs at least one [[fluid.region]] (a box or a polygon)");
    else if (const toml::array* regions = read_table_array(c, t, p, "region")) {
        if (regions->empty())
            c.error(*t.get("region"), join_path(p, "region"),
                    "each fluid needs at least one [[fluid.region]] (a box or a polygon)");
        for (std::size_t j = 0; j < regions->size(); ++j) {
            RegionSpec r;
            if (read_fluid_region(c, *(*regions)[j].as_table(),
                                  index_path(join_path(p, "region"), j), r, f.hydrostatic_init))
                f.regions.push_back(std::move(r));
        }
    }
    return read.ok("name");
}

void read_fluids(Ctx& c, const toml::table& root, CaseSpec& s) {
    const toml::node* node = root.get("fluid");
    if (!node) {
        c.missing(nullptr, "fluid", "at least one [[fluid]] is required");
        return;
    }
    const toml::array* fluids = read_table_array(c, root, "", "fluid");
    if (!fluids)
        return;
    if (fluids->empty()) {
        c.error(*node, "fluid", "at least one [[fluid]] is required");
        return;
    }
    std::map<std::string, std::pair<std::size_t, int>> names; // name -> (index, line)
    for (std::size_t i = 0; i < fluids->size(); ++i) {
        const toml::table& t = *(*fluids)[i].as_table();
        const std::string p = index_path("fluid", i);
        FluidSpec f;
        f.where = c.ref(t, p);
        const bool names_ok = read_fluid(c, t, p, f);
        if (names_ok) {
            const toml::node& n = *t.get("name");
            const auto [it, fresh] = names.emplace(f.name, std::pair{i, Ctx::line_of(n)});
            if (!fresh)
                c.error(n, join_path(p, "name"),
                        fmt::format("duplicate fluid name '{}' (also fluid[{}]{})", f.name,
                                    it->second.first,
                                    it->second.second ? fmt::format(", line {}", it->second.second)
                                                      : std::string()));
        }
        s.fluids.push_back(std::move(f));
    }
}

void read_walls(Ctx& c, const toml::table& root, CaseSpec& s) {
    const toml::table* t = read_table(c, root, "", "walls", false);
    if (!t)
        return;
    read_keys(c, *t, "walls", "walls", s);
    if (const toml::node* tank = t->get("tank")) {
        RegionSpec r;
        if (read_box(c, *tank, "walls.tank", r))
            s.walls.tank = std::move(r);
    }
    if (const toml::array* obstacles = read_table_array(c, *t, "walls", "obstacle"))
        for (std::size_t j = 0; j < obstacles->size(); ++j) {
            RegionSpec r;
            if (read_region(c, *(*obstacles)[j].as_table(), index_path("walls.obstacle", j),
                            "walls.obstacle", r))
                s.walls.obstacles.push_back(std::move(r));
        }
}

void read_domain_periodic(Ctx& c, const toml::node& n, bool have_box, CaseSpec& s) {
    const std::string kp = "domain.periodic";
    const auto* a = n.as_array();
    const std::size_t want = c.components();
    if (!a) {
        c.error(n, kp, fmt::format("expected an array of booleans, got {}", type_name(n)));
        return;
    }
    if (want == 0 ? (a->size() != 2 && a->size() != 3) : a->size() != want) {
        c.error(n, kp,
                want == 0 ? fmt::format("expected 2 or 3 booleans, got {}", a->size())
                          : fmt::format("expected {} booleans (dimension {}), got {}", want, want,
                                        a->size()));
        return;
    }
    std::array<bool, 3> per{false, false, false};
    bool ok = true;
    for (std::size_t d = 0; d < a->size(); ++d) {
        const auto* b = (*a)[d].as_boolean();
        if (!b) {
            c.error((*a)[d], index_path(kp, d),
                    fmt::format("expected a boolean, got {}", type_name((*a)[d])));
            ok = false;
        } else {
            per[d] = b->get();
        }
    }
    if (!ok)
        return;
    s.domain.periodic = per;
    if ((per[0] || per[1] || per[2]) && !have_box)
        c.error(n, kp, "periodic directions need domain.min and domain.max");
}

void read_domain(Ctx& c, const toml::table& root, CaseSpec& s) {
    const toml::table* t = read_table(c, root, "", "domain", false);
    if (!t)
        return;
    check_keys(c, *t, "domain", "domain");
    const toml::node* nmin = t->get("min");
    const toml::node* nmax = t->get("max");
    if (nmin && !nmax)
        c.missing(t, "domain.max", "domain.min and domain.max go together; domain.max is missing");
    if (nmax && !nmin)
        c.missing(t, "domain.min", "domain.min and domain.max go together; domain.min is missing");
    if (nmin && nmax) {
        std::array<double, 3> lo{}, hi{};
        const bool ok_lo = as_vector(c, *nmin, "domain.min", lo);
        const bool ok_hi = as_vector(c, *nmax, "domain.max", hi);
        if (ok_lo && ok_hi && nmin->as_array()->size() == nmax->as_array()->size()) {
            bool ok = true;
            for (std::size_t d = 0; d < nmin->as_array()->size() && ok; ++d)
                if (!(lo[d] < hi[d])) {
                    c.error(*nmax, "domain.max",
                            fmt::format("domain min must be < max in every component; component "
                                        "{} has min {} >= max {}",
                                        d, format_double(lo[d]), format_double(hi[d])));
                    ok = false;
                }
            if (ok) {
                RegionSpec r;
                r.shape = RegionSpec::Shape::Box;
                r.box_min = lo;
                r.box_max = hi;
                r.where = c.ref(*t, "domain");
                s.domain.box = std::move(r);
            }
        }
    }
    if (const toml::node* n = t->get("periodic"))
        read_domain_periodic(c, *n, nmin && nmax, s);
}

void read_time(Ctx& c, const toml::table& root, CaseSpec& s) {
    const toml::table* t = read_table(c, root, "", "time", true);
    if (!t)
        return;
    const KeysRead read = read_keys(c, *t, "time", "time", s);
    const TimeSpec& tm = s.time;
    if (read.ok("min_dt") && tm.min_dt > tm.max_dt && !read.refused("max_dt"))
        c.error(*t->get("min_dt"), "time.min_dt",
                fmt::format("must not exceed time.max_dt ({})", format_double(tm.max_dt)));
}

/// The probes of one [[probe.KIND]], each read from its declarations; `names` holds the probe
/// names seen so far (name -> key of its first use), unique over all kinds.
template <class Probe>
void read_probe_kind(Ctx& c, const toml::table& t, std::string_view kind, int dimension,
                     std::map<std::string, std::string>& names, std::vector<Probe>& out) {
    const std::string table = "probe." + std::string(kind);
    const toml::array* probes = read_table_array(c, t, "probe", kind);
    if (!probes)
        return;
    for (std::size_t i = 0; i < probes->size(); ++i) {
        const toml::table& pt = *(*probes)[i].as_table();
        const std::string p = index_path(table, i);
        Probe probe;
        const KeysRead read = read_keys(c, pt, p, table, probe);
        if (read.ok("name")) {
            const auto [it, fresh] = names.emplace(probe.name, p);
            if (!fresh)
                c.error(*pt.get("name"), join_path(p, "name"),
                        fmt::format("duplicate probe name '{}' (also {})", probe.name, it->second));
        }
        if constexpr (!std::is_same_v<Probe, PointProbeSpec>) {
            if (read.ok("start") && read.ok("end") && probe.start == probe.end)
                c.error(*pt.get("end"), join_path(p, "end"),
                        std::is_same_v<Probe, LineProbeSpec>
                            ? "a line probe needs start != end"
                            : "a segment probe needs start != end (use [[probe.point]] for a "
                              "point)");
        }
        if constexpr (std::is_same_v<Probe, SegmentProbeSpec>) {
            if (probe.method == SegmentMethod::WallForce && dimension != 2)
                c.error(*pt.get("method"), join_path(p, "method"),
                        "method = \"wall_force\" is a force per unit length: 2D cases only");
        }
        out.push_back(std::move(probe));
    }
}

void read_probes(Ctx& c, const toml::table& root, CaseSpec& s) {
    const toml::table* t = read_table(c, root, "", "probe", false);
    if (!t)
        return;
    check_keys(c, *t, "probe", "probe");
    std::map<std::string, std::string> names;
    read_probe_kind(c, *t, "point", s.dimension, names, s.point_probes);
    read_probe_kind(c, *t, "line", s.dimension, names, s.line_probes);
    read_probe_kind(c, *t, "segment", s.dimension, names, s.segment_probes);
}

} // namespace

CaseSpec validate(Ctx& c, const toml::table& root) {
    CaseSpec s;
    s.source_file = c.file;
    check_keys(c, root, "", "");
    read_case_table(c, root, s); // first: the dimension decides vector lengths
    read_plain_table(c, root, "particles", true, s);
    read_plain_table(c, root, "physics", false, s);
    read_fluids(c, root, s);
    read_walls(c, root, s);
    read_domain(c, root, s);
    read_plain_table(c, root, "stabilisation", false, s);
    read_time(c, root, s);
    read_plain_table(c, root, "output", false, s);
    read_plain_table(c, root, "checkpoint", false, s);
    read_probes(c, root, s);
    read_plain_table(c, root, "limits", false, s);
    return s;
}

} // namespace mlsph::reading
