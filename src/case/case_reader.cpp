// Case files: TOML text -> (overrides) -> validation -> CaseSpec. Every problem found is collected
// as a Diagnostic and all are thrown together in one CaseError; nothing is computed from a case
// with a problem. The schema is documented in docs/case-files.md; keep the two in step.
#include "mlsph/case/case_reader.hpp"

#include "case/expression.hpp"
#include "mlsph/io/names.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <system_error>
#include <utility>

namespace mlsph {
namespace {

namespace fs = std::filesystem;

/// Source name prefix of every TOML node made from a --set option; a node's origin is recognised
/// by it (toml++ keeps the source of moved nodes).
constexpr std::string_view override_prefix = "--set ";
constexpr double inf = std::numeric_limits<double>::infinity();
constexpr std::uintmax_t max_file_bytes = 64u << 20;

// ------------------------------------------------------------------------------------------
// Text helpers

std::size_t levenshtein(std::string_view a, std::string_view b) {
    std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j)
        prev[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t subst = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, subst});
        }
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

/// The closest candidate: edit distance <= 2 (and less than the word's length), else a
/// candidate that the word is a prefix of (or that is a prefix of the word); "" if none.
std::string suggestion(std::string_view got, const std::vector<std::string_view>& candidates) {
    std::string_view best;
    std::size_t best_d = 3;
    for (auto c : candidates) {
        const std::size_t d = levenshtein(got, c);
        if (d < best_d && d < got.size()) {
            best = c;
            best_d = d;
        }
    }
    if (best.empty() && !got.empty())
        for (auto c : candidates)
            if (c.starts_with(got) || (got.starts_with(c) && c.size() >= 2)) {
                best = c;
                break;
            }
    return std::string(best);
}

std::string did_you_mean(std::string_view got, const std::vector<std::string_view>& candidates) {
    const std::string s = suggestion(got, candidates);
    return s.empty() ? std::string() : "; did you mean '" + s + "'?";
}

std::string quoted_list(const std::vector<std::string_view>& items) {
    std::string s;
    for (std::size_t i = 0; i < items.size(); ++i) {
        if (i > 0)
            s += i + 1 == items.size() ? " or " : ", ";
        s.append("'").append(items[i]).append("'");
    }
    return s;
}

std::string join_path(const std::string& path, std::string_view key) {
    return path.empty() ? std::string(key) : path + "." + std::string(key);
}

std::string index_path(const std::string& path, std::size_t i) {
    return path + "[" + std::to_string(i) + "]";
}

std::string format_double(double v) {
    if (std::isnan(v))
        return "nan";
    if (std::isinf(v))
        return v > 0 ? "inf" : "-inf";
    return fmt::format("{}", v);
}

std::string_view type_name(const toml::node& n) {
    switch (n.type()) {
    case toml::node_type::table:
        return "table";
    case toml::node_type::array:
        return "array";
    case toml::node_type::string:
        return "string";
    case toml::node_type::integer:
        return "integer";
    case toml::node_type::floating_point:
        return "float";
    case toml::node_type::boolean:
        return "boolean";
    case toml::node_type::date:
        return "date";
    case toml::node_type::time:
        return "time";
    case toml::node_type::date_time:
        return "date-time";
    default:
        return "nothing";
    }
}

std::string toml_string_literal(std::string_view s) {
    std::string out = "\"";
    for (const char ch : s) {
        const auto u = static_cast<unsigned char>(ch);
        if (ch == '"' || ch == '\\') {
            out += '\\';
            out += ch;
        } else if (u < 0x20 || u == 0x7f) {
            out += fmt::format("\\u{:04X}", static_cast<unsigned>(u));
        } else {
            out += ch;
        }
    }
    return out + "\"";
}

constexpr std::size_t render_limit = 80;

void render_to(std::string& out, const toml::node& n, int depth) {
    if (out.size() > render_limit)
        return;
    std::ostringstream os;
    switch (n.type()) {
    case toml::node_type::string:
        out += toml_string_literal(n.as_string()->get());
        return;
    case toml::node_type::integer:
        out += std::to_string(n.as_integer()->get());
        return;
    case toml::node_type::floating_point:
        out += format_double(n.as_floating_point()->get());
        return;
    case toml::node_type::boolean:
        out += n.as_boolean()->get() ? "true" : "false";
        return;
    case toml::node_type::date:
        os << n.as_date()->get();
        out += os.str();
        return;
    case toml::node_type::time:
        os << n.as_time()->get();
        out += os.str();
        return;
    case toml::node_type::date_time:
        os << n.as_date_time()->get();
        out += os.str();
        return;
    case toml::node_type::array: {
        if (depth >= 4) {
            out += "[...]";
            return;
        }
        out += '[';
        bool first = true;
        for (const auto& e : *n.as_array()) {
            if (!first)
                out += ", ";
            first = false;
            render_to(out, e, depth + 1);
            if (out.size() > render_limit)
                return;
        }
        out += ']';
        return;
    }
    case toml::node_type::table: {
        if (depth >= 4) {
            out += "{...}";
            return;
        }
        out += "{ ";
        bool first = true;
        for (auto&& [k, v] : *n.as_table()) {
            if (!first)
                out += ", ";
            first = false;
            out += std::string(k.str()) + " = ";
            render_to(out, v, depth + 1);
            if (out.size() > render_limit)
                return;
        }
        out += first ? "}" : " }";
        return;
    }
    default:
        return;
    }
}

/// The value as TOML-like text, shortened to about 80 characters.
std::string render(const toml::node& n) {
    std::string s;
    render_to(s, n, 0);
    if (s.size() > render_limit)
        s = s.substr(0, render_limit - 3) + "...";
    return s;
}

/// Tables written as [headers] and arrays of them are too big to quote in a diagnostic.
bool quote_value(const toml::node& n) {
    if (const auto* t = n.as_table())
        return t->is_inline();
    if (const auto* a = n.as_array())
        return !(a->is_array_of_tables() && !a->empty() && !a->front().as_table()->is_inline());
    return true;
}

// ------------------------------------------------------------------------------------------
// Validation context: collects diagnostics.

struct Ctx {
    std::string file;
    std::vector<Diagnostic> diags;
    int dim = 0; ///< 2 or 3 once [case].dimension is known and valid; 0 = unknown

    static bool from_override(const toml::node& n) {
        const auto& p = n.source().path;
        return p && std::string_view(*p).starts_with(override_prefix);
    }
    static int line_of(const toml::node& n) {
        return from_override(n) ? 0 : static_cast<int>(n.source().begin.line);
    }

    /// A problem with the value `n` at dotted path `key`.
    void error(const toml::node& n, std::string key, std::string message) {
        Diagnostic d;
        d.file = file;
        d.key = std::move(key);
        d.message = std::move(message);
        d.from_override = from_override(n);
        d.line = line_of(n);
        if (quote_value(n))
            d.value = render(n);
        if (d.from_override && d.value.empty())
            d.value = "{...}";
        diags.push_back(std::move(d));
    }

    /// A problem with something absent from the table `parent` (nullptr: the top level).
    void missing(const toml::node* parent, std::string key, std::string message) {
        Diagnostic d;
        d.file = file;
        d.key = std::move(key);
        d.message = std::move(message);
        d.line = parent ? line_of(*parent) : 0;
        diags.push_back(std::move(d));
    }

    /// A problem not tied to a TOML node (malformed overrides).
    void plain(std::string message) {
        Diagnostic d;
        d.file = file;
        d.message = std::move(message);
        diags.push_back(std::move(d));
    }

    SourceRef ref(const toml::node& n, std::string key) const {
        SourceRef r;
        r.file = file;
        r.line = line_of(n);
        r.key = std::move(key);
        return r;
    }

    std::size_t components() const { return dim == 0 ? 0 : static_cast<std::size_t>(dim); }
};

// ------------------------------------------------------------------------------------------
// Typed readers. Each reports its own problems and returns whether `out` was set.

void check_keys(Ctx& c, const toml::table& t, const std::string& path,
                const std::vector<std::string_view>& allowed) {
    for (auto&& [k, v] : t) {
        const std::string_view key = k.str();
        if (std::find(allowed.begin(), allowed.end(), key) != allowed.end())
            continue;
        const bool is_table = (v.is_table() && !v.as_table()->is_inline()) ||
                              (v.is_array_of_tables() && quote_value(v) == false);
        std::string msg = is_table ? "unknown table" : "unknown key";
        const std::string hint = did_you_mean(key, allowed);
        if (!hint.empty())
            msg += hint;
        else
            msg += "; valid keys " +
                   (path.empty() ? std::string("at the top level") : "in [" + path + "]") +
                   " are " + quoted_list(allowed);
        c.error(v, join_path(path, key), std::move(msg));
    }
}

struct Range {
    double lo = -inf;
    double hi = inf;
    bool lo_open = false;
    bool hi_open = false;
    const char* why = nullptr; // appended to an out-of-range message when the bound is not obvious

    bool contains(double v) const {
        return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
    }
    std::string describe() const {
        if (lo == -inf && hi == inf)
            return "finite";
        if (hi == inf)
            return (lo_open ? "> " : ">= ") + format_double(lo);
        if (lo == -inf)
            return (hi_open ? "< " : "<= ") + format_double(hi);
        return fmt::format("in {}{}, {}{}", lo_open ? "(" : "[", format_double(lo),
                           format_double(hi), hi_open ? ")" : "]");
    }
};

constexpr Range any_finite{};
constexpr Range positive{0.0, inf, true, false};
constexpr Range non_negative{0.0, inf, false, false};
// The step coefficients stop at the stability limits of the explicit midpoint step
// (docs/robustness.md, stress matrix). Acoustic 0.4, the usual limit: the dam break still ran at
// 0.7 but its step collapsed after the impact at 1. Viscous 0.25, measured: stable at 0.25 for
// h/dx 1.2 to 2, the energy grows from 0.3 on. Body force 0.25, the usual limit: at dx = H/20
// the dam break's step collapses after the impact with 0.5 and with 1.
constexpr Range acoustic_cfl_range{
    0.0, 0.4, true, false,
    "a larger step is beyond the acoustic stability limit of the explicit midpoint step"};
constexpr Range force_cfl_range{
    0.0, 0.25, true, false,
    "a larger step lets a particle move too far under its acceleration; the step collapses"};
constexpr Range viscous_cfl_range{
    0.0, 0.25, true, false,
    "a larger step is beyond the viscous stability limit of the explicit midpoint step"};

std::optional<double> as_number(Ctx& c, const toml::node& n, const std::string& key, Range r) {
    double v = 0.0;
    if (const auto* i = n.as_integer())
        v = static_cast<double>(i->get());
    else if (const auto* f = n.as_floating_point())
        v = f->get();
    else {
        c.error(n, key, fmt::format("expected a number, got {}", type_name(n)));
        return std::nullopt;
    }
    if (std::isnan(v)) {
        c.error(n, key, "not a number (nan) is not allowed; must be " + r.describe());
        return std::nullopt;
    }
    if (std::isinf(v) || !r.contains(v)) {
        c.error(n, key,
                "out of range: must be " + r.describe() + (std::isinf(v) ? " (and finite)" : "") +
                    (r.why ? std::string(": ") + r.why : std::string()));
        return std::nullopt;
    }
    return v + 0.0; // -0 -> +0
}

bool read_number(Ctx& c, const toml::table& t, const std::string& path, std::string_view key,
                 double& out, Range r, bool required = false) {
    const toml::node* n = t.get(key);
    if (!n) {
        if (required)
            c.missing(&t, join_path(path, key),
                      "missing required key (a number, " + r.describe() + ")");
        return false;
    }
    const auto v = as_number(c, *n, join_path(path, key), r);
    if (v)
        out = *v;
    return v.has_value();
}

bool read_int(Ctx& c, const toml::table& t, const std::string& path, std::string_view key, int& out,
              std::int64_t lo, std::int64_t hi, const std::string& range_text,
              bool required = false) {
    const toml::node* n = t.get(key);
    const std::string kp = join_path(path, key);
    if (!n) {
        if (required)
            c.missing(&t, kp, "missing required key (an integer, " + range_text + ")");
        return false;
    }
    const auto* i = n->as_integer();
    if (!i) {
        c.error(*n, kp, fmt::format("expected an integer, got {}", type_name(*n)));
        return false;
    }
    if (i->get() < lo || i->get() > hi) {
        c.error(*n, kp, "out of range: must be " + range_text);
        return false;
    }
    out = static_cast<int>(i->get());
    return true;
}

bool read_string(Ctx& c, const toml::table& t, const std::string& path, std::string_view key,
                 std::string& out, bool required = false, bool non_empty = false) {
    const toml::node* n = t.get(key);
    const std::string kp = join_path(path, key);
    if (!n) {
        if (required)
            c.missing(&t, kp, "missing required key (a string)");
        return false;
    }
    const auto* s = n->as_string();
    if (!s) {
        c.error(*n, kp, fmt::format("expected a string, got {}", type_name(*n)));
        return false;
    }
    if (non_empty && s->get().empty()) {
        c.error(*n, kp, "must not be empty");
        return false;
    }
    out = s->get();
    return true;
}

// A name that becomes part of file and column names (case.name, fluid and probe names): required,
// and by the one rule the writers check too (mlsph/io/names.hpp).
bool read_name(Ctx& c, const toml::table& t, const std::string& path, std::string_view key,
               std::string& out) {
    std::string v;
    if (!read_string(c, t, path, key, v, true, true))
        return false;
    if (!valid_name(v)) {
        const auto bad = std::find_if_not(v.begin(), v.end(), [](char ch) {
            return valid_name(std::string_view(&ch, 1));
        });
        const auto u = static_cast<unsigned char>(*bad);
        const std::string what = u >= 0x80   ? std::string("a non-ASCII character")
                                 : u == ' '  ? std::string("a space")
                                 : u < 0x20 || u == 0x7f
                                     ? fmt::format("the control character U+{:04X}", unsigned{u})
                                     : fmt::format("'{}'", *bad);
        c.error(*t.get(key), join_path(path, key),
                fmt::format("{} is not allowed: {}", what, name_rule));
        out = std::move(v); // kept, so that later checks (duplicates) still see it
        return false;
    }
    out = std::move(v);
    return true;
}

bool read_bool(Ctx& c, const toml::table& t, const std::string& path, std::string_view key,
               bool& out) {
    const toml::node* n = t.get(key);
    if (!n)
        return false;
    const auto* b = n->as_boolean();
    if (!b) {
        c.error(*n, join_path(path, key),
                fmt::format("expected a boolean (true or false), got {}", type_name(*n)));
        return false;
    }
    out = b->get();
    return true;
}

template <class E>
bool read_enum(Ctx& c, const toml::table& t, const std::string& path, std::string_view key, E& out,
               const std::vector<std::pair<std::string_view, E>>& options) {
    const toml::node* n = t.get(key);
    if (!n)
        return false;
    const std::string kp = join_path(path, key);
    std::vector<std::string_view> names;
    for (const auto& o : options)
        names.push_back(o.first);
    const auto* s = n->as_string();
    if (!s) {
        c.error(*n, kp,
                fmt::format("expected a string ({}), got {}", quoted_list(names), type_name(*n)));
        return false;
    }
    for (const auto& o : options)
        if (o.first == s->get()) {
            out = o.second;
            return true;
        }
    c.error(*n, kp, "unknown value; must be " + quoted_list(names) + did_you_mean(s->get(), names));
    return false;
}

/// A vector of `dimension` numbers, stored padded with zeros to 3.
bool as_vector(Ctx& c, const toml::node& n, const std::string& key, std::array<double, 3>& out) {
    const auto* a = n.as_array();
    const std::size_t want = c.components();
    const std::string want_text =
        want == 0 ? "2 or 3 numbers" : fmt::format("{} numbers (dimension {})", want, want);
    if (!a) {
        c.error(n, key, fmt::format("expected an array of {}, got {}", want_text, type_name(n)));
        return false;
    }
    if (want == 0 ? (a->size() != 2 && a->size() != 3) : a->size() != want) {
        c.error(n, key,
                fmt::format("expected {}, got {} component{}", want_text, a->size(),
                            a->size() == 1 ? "" : "s"));
        return false;
    }
    std::array<double, 3> v{0.0, 0.0, 0.0};
    bool ok = true;
    for (std::size_t i = 0; i < a->size(); ++i) {
        const auto x = as_number(c, (*a)[i], index_path(key, i), any_finite);
        if (x)
            v[i] = *x;
        else
            ok = false;
    }
    if (ok)
        out = v;
    return ok;
}

bool read_vector(Ctx& c, const toml::table& t, const std::string& path, std::string_view key,
                 std::array<double, 3>& out, bool required = false) {
    const toml::node* n = t.get(key);
    if (!n) {
        if (required)
            c.missing(&t, join_path(path, key),
                      c.dim ? fmt::format("missing required key (an array of {} numbers)", c.dim)
                            : std::string("missing required key (an array of numbers)"));
        return false;
    }
    return as_vector(c, *n, join_path(path, key), out);
}

/// An array of distinct strings, each one of `allowed`; `only_3d` are allowed when dimension 3.
bool read_string_list(Ctx& c, const toml::table& t, const std::string& path, std::string_view key,
                      std::vector<std::string>& out, const std::vector<std::string_view>& allowed,
                      const std::vector<std::string_view>& only_3d = {}) {
    const toml::node* n = t.get(key);
    if (!n)
        return false;
    const std::string kp = join_path(path, key);
    std::vector<std::string_view> valid = allowed;
    if (c.dim != 2)
        valid.insert(valid.end(), only_3d.begin(), only_3d.end());
    const auto* a = n->as_array();
    if (!a) {
        c.error(*n, kp, fmt::format("expected an array of strings, got {}", type_name(*n)));
        return false;
    }
    std::vector<std::string> items;
    bool ok = true;
    for (std::size_t i = 0; i < a->size(); ++i) {
        const toml::node& e = (*a)[i];
        const std::string ep = index_path(kp, i);
        const auto* s = e.as_string();
        if (!s) {
            c.error(e, ep, fmt::format("expected a string, got {}", type_name(e)));
            ok = false;
            continue;
        }
        const std::string& v = s->get();
        if (std::find(valid.begin(), valid.end(), v) == valid.end()) {
            if (std::find(only_3d.begin(), only_3d.end(), v) != only_3d.end())
                c.error(e, ep, "'" + v + "' is only valid in 3D; must be " + quoted_list(valid));
            else
                c.error(e, ep,
                        "unknown value; must be " + quoted_list(valid) + did_you_mean(v, valid));
            ok = false;
        } else if (std::find(items.begin(), items.end(), v) != items.end()) {
            c.error(e, ep, "'" + v + "' is listed twice");
            ok = false;
        } else {
            items.push_back(v);
        }
    }
    if (ok)
        out = std::move(items);
    return ok;
}

/// An array of tables ([[key]]); nullptr (after a diagnostic if it is there but wrong) if not.
const toml::array* read_table_array(Ctx& c, const toml::table& t, const std::string& path,
                                    std::string_view key) {
    const toml::node* n = t.get(key);
    if (!n)
        return nullptr;
    const std::string kp = join_path(path, key);
    std::string header = "[["; // the header as written: [[fluid.region]], not fluid[0].region
    for (std::size_t i = 0; i < kp.size(); ++i) {
        if (kp[i] == '[')
            i = kp.find(']', i);
        else
            header += kp[i];
    }
    header += "]]";
    if (n->is_table()) {
        c.error(*n, kp,
                "expected an array of tables, got a table; write " + header + " (double brackets)");
        return nullptr;
    }
    const auto* a = n->as_array();
    if (!a) {
        c.error(*n, kp,
                fmt::format("expected an array of tables ({}), got {}", header, type_name(*n)));
        return nullptr;
    }
    bool ok = true;
    for (std::size_t i = 0; i < a->size(); ++i)
        if (!(*a)[i].is_table()) {
            c.error((*a)[i], index_path(kp, i),
                    fmt::format("expected a table, got {}", type_name((*a)[i])));
            ok = false;
        }
    return ok ? a : nullptr;
}

/// A table that must be a table; nullptr (after a diagnostic if it is there but wrong) if not.
const toml::table* read_table(Ctx& c, const toml::table& t, const std::string& path,
                              std::string_view key, bool required) {
    const toml::node* n = t.get(key);
    const std::string kp = join_path(path, key);
    if (!n) {
        if (required)
            c.missing(path.empty() ? nullptr : &t, kp, "missing required table [" + kp + "]");
        return nullptr;
    }
    const auto* tt = n->as_table();
    if (!tt)
        c.error(*n, kp, fmt::format("expected a table [{}], got {}", kp, type_name(*n)));
    return tt;
}

// ------------------------------------------------------------------------------------------
// Geometry checks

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

/// box = { min = [...], max = [...] }
bool read_box(Ctx& c, const toml::node& n, const std::string& key, RegionSpec& out) {
    const auto* t = n.as_table();
    if (!t) {
        c.error(
            n, key,
            fmt::format("expected a table {{ min = [...], max = [...] }}, got {}", type_name(n)));
        return false;
    }
    check_keys(c, *t, key, {"min", "max"});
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
        const auto x = as_number(c, (*p)[0], index_path(ep, 0), any_finite);
        const auto y = as_number(c, (*p)[1], index_path(ep, 1), any_finite);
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

/// A table holding exactly one of box / polygon (fluid regions, wall obstacles).
bool read_region(Ctx& c, const toml::table& t, const std::string& path, RegionSpec& out,
                 const std::vector<std::string_view>& allowed = {"box", "polygon"}) {
    check_keys(c, t, path, allowed);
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

/// An analytic expression of x, y (and z in 3D), or a plain number; compiled here so that a bad
/// expression is reported with its key and line before any work is done.
bool as_expression(Ctx& c, const toml::node& n, const std::string& key, std::string& out) {
    const char* vars = c.dim == 3 ? "x, y, z" : "x, y";
    if (n.is_number()) {
        const auto v = as_number(c, n, key, any_finite);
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

/// A [[fluid.region]]: a region plus optional analytic initial fields.
bool read_fluid_region(Ctx& c, const toml::table& t, const std::string& path, RegionSpec& out,
                       bool hydrostatic) {
    bool ok = read_region(c, t, path, out, {"box", "polygon", "inside", "velocity", "pressure"});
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

// ------------------------------------------------------------------------------------------
// Sections

void read_case_table(Ctx& c, const toml::table& root, CaseSpec& s) {
    const toml::table* t = read_table(c, root, "", "case", true);
    if (!t)
        return;
    check_keys(c, *t, "case", {"name", "description", "dimension"});
    read_name(c, *t, "case", "name", s.name);
    read_string(c, *t, "case", "description", s.description);
    if (read_int(c, *t, "case", "dimension", s.dimension, 2, 3, "2 or 3", true))
        c.dim = s.dimension;
}

void read_particles(Ctx& c, const toml::table& root, CaseSpec& s) {
    const toml::table* t = read_table(c, root, "", "particles", true);
    if (!t)
        return;
    const std::string p = "particles";
    check_keys(c, *t, p,
               {"spacing", "kernel", "h_over_dx", "mls_weighting", "mls_derivative",
                "mls_max_condition", "jitter", "jitter_seed"});
    read_number(c, *t, p, "spacing", s.spacing, positive, true);
    read_enum<KernelType>(c, *t, p, "kernel", s.kernel,
                          {{"cubic_spline", KernelType::CubicSpline},
                           {"wendland_c2", KernelType::WendlandC2},
                           {"quintic_spline", KernelType::QuinticSpline}});
    read_number(c, *t, p, "h_over_dx", s.h_over_dx, Range{1.0, 3.0, false, false});
    read_enum<MlsWeighting>(c, *t, p, "mls_weighting", s.mls_weighting,
                            {{"W", MlsWeighting::Classical}, {"WV", MlsWeighting::VolumeWeighted}});
    read_enum<MlsDerivative>(c, *t, p, "mls_derivative", s.mls_derivative,
                             {{"full", MlsDerivative::Full},
                              {"diffuse", MlsDerivative::Diffuse},
                              {"kernel", MlsDerivative::Kernel}});
    read_number(c, *t, p, "mls_max_condition", s.mls_max_condition, Range{1.0, inf, true, false});
    // Below half a spacing two neighbours can never meet and no particle reaches a wall.
    read_number(c, *t, p, "jitter", s.jitter, Range{0.0, 0.5, false, true});
    read_int(c, *t, p, "jitter_seed", s.jitter_seed, 0, std::numeric_limits<int>::max(), ">= 0");
}

void read_physics(Ctx& c, const toml::table& root, CaseSpec& s) {
    const toml::table* t = read_table(c, root, "", "physics", false);
    if (!t)
        return;
    check_keys(c, *t, "physics", {"gravity", "viscous_operator"});
    read_vector(c, *t, "physics", "gravity", s.gravity);
    read_enum<ViscousOperator>(c, *t, "physics", "viscous_operator", s.viscous_operator,
                               {{"mls", ViscousOperator::Mls},
                                {"morris", ViscousOperator::Morris},
                                {"morris_normalised", ViscousOperator::MorrisNormalised}});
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
        check_keys(c, t, p,
                   {"name", "density", "viscosity", "gamma", "sound_speed", "bulk_modulus",
                    "background_pressure", "initial_velocity", "hydrostatic", "region"});
        FluidSpec f;
        f.where = c.ref(t, p);
        if (read_name(c, t, p, "name", f.name)) {
            const toml::node& n = *t.get("name");
            const auto [it, fresh] = names.emplace(f.name, std::pair{i, Ctx::line_of(n)});
            if (!fresh)
                c.error(n, join_path(p, "name"),
                        fmt::format("duplicate fluid name '{}' (also fluid[{}]{})", f.name,
                                    it->second.first,
                                    it->second.second ? fmt::format(", line {}", it->second.second)
                                                      : std::string()));
        }
        const bool ok_rho = read_number(c, t, p, "density", f.density, positive, true);
        read_number(c, t, p, "viscosity", f.viscosity, non_negative);
        const bool ok_gamma =
            !t.get("gamma") || read_number(c, t, p, "gamma", f.eos.gamma, Range{1.0, inf});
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
            ok_c0 = read_number(c, t, p, "sound_speed", f.eos.sound_speed, positive);
        else
            ok_bulk = read_number(c, t, p, "bulk_modulus", f.eos.bulk_modulus, positive);
        read_number(c, t, p, "background_pressure", f.eos.background_pressure, non_negative);
        read_vector(c, t, p, "initial_velocity", f.initial_velocity);
        read_bool(c, t, p, "hydrostatic", f.hydrostatic_init);

        if (ok_rho && ok_gamma && (ok_c0 || ok_bulk)) {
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
                                    ok_c0 ? "bulk_modulus" : "sound_speed",
                                    format_double(derived)));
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
        s.fluids.push_back(std::move(f));
    }
}

void read_walls(Ctx& c, const toml::table& root, CaseSpec& s) {
    const toml::table* t = read_table(c, root, "", "walls", false);
    if (!t)
        return;
    const std::string p = "walls";
    check_keys(c, *t, p, {"tank", "sides", "layers", "condition", "pressure_floor", "obstacle"});
    if (const toml::node* tank = t->get("tank")) {
        RegionSpec r;
        if (read_box(c, *tank, "walls.tank", r))
            s.walls.tank = std::move(r);
    }
    // A side by its word or by its axis: left / right = -x / +x, bottom / top = -y / +y,
    // back / front = -z / +z (docs/case-files.md); the axis form is kept as the word.
    if (read_string_list(c, *t, p, "sides", s.walls.tank_sides,
                         {"left", "right", "bottom", "top", "-x", "+x", "-y", "+y"},
                         {"front", "back", "-z", "+z"})) {
        std::vector<std::string> words;
        for (std::size_t i = 0; i < s.walls.tank_sides.size(); ++i) {
            std::string w = s.walls.tank_sides[i];
            for (std::size_t e = 0; e < tank_side_axes.size(); ++e)
                if (w == tank_side_axes[e])
                    w = std::string(tank_side_words[e]);
            if (std::find(words.begin(), words.end(), w) != words.end()) {
                const toml::node& e = *(*t->get("sides")->as_array()).get(i);
                c.error(e, index_path(join_path(p, "sides"), i),
                        "'" + s.walls.tank_sides[i] + "' names the side '" + w +
                            "' a second time");
            }
            words.push_back(std::move(w));
        }
        s.walls.tank_sides = std::move(words);
    }
    read_int(c, *t, p, "layers", s.walls.layers, 0, std::numeric_limits<int>::max(), ">= 0");
    read_enum<WallCondition>(
        c, *t, p, "condition", s.walls.condition,
        {{"free_slip", WallCondition::FreeSlip}, {"no_slip", WallCondition::NoSlip}});
    read_number(c, *t, p, "pressure_floor", s.walls.pressure_floor, any_finite);
    if (const toml::array* obstacles = read_table_array(c, *t, p, "obstacle"))
        for (std::size_t j = 0; j < obstacles->size(); ++j) {
            RegionSpec r;
            if (read_region(c, *(*obstacles)[j].as_table(), index_path("walls.obstacle", j), r))
                s.walls.obstacles.push_back(std::move(r));
        }
}

void read_domain(Ctx& c, const toml::table& root, CaseSpec& s) {
    const toml::table* t = read_table(c, root, "", "domain", false);
    if (!t)
        return;
    const std::string p = "domain";
    check_keys(c, *t, p, {"min", "max", "periodic"});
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
    if (const toml::node* n = t->get("periodic")) {
        const std::string kp = "domain.periodic";
        const auto* a = n->as_array();
        const std::size_t want = c.components();
        if (!a) {
            c.error(*n, kp, fmt::format("expected an array of booleans, got {}", type_name(*n)));
        } else if (want == 0 ? (a->size() != 2 && a->size() != 3) : a->size() != want) {
            c.error(*n, kp,
                    want == 0 ? fmt::format("expected 2 or 3 booleans, got {}", a->size())
                              : fmt::format("expected {} booleans (dimension {}), got {}", want,
                                            want, a->size()));
        } else {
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
            if (ok) {
                s.domain.periodic = per;
                const bool any = per[0] || per[1] || per[2];
                if (any && !(nmin && nmax))
                    c.error(*n, kp, "periodic directions need domain.min and domain.max");
            }
        }
    }
}

void read_stabilisation(Ctx& c, const toml::table& root, CaseSpec& s) {
    const toml::table* t = read_table(c, root, "", "stabilisation", false);
    if (!t)
        return;
    const std::string p = "stabilisation";
    check_keys(c, *t, p,
               {"mode", "bulk_viscosity", "artificial_viscosity", "reconstructed_viscosity",
                "tension_clip",
                "density_diffusion", "density_diffusion_interfaces", "density_reinit_interval",
                "shifting"});
    auto& st = s.stabilisation;
    read_enum<StabilisationMode>(
        c, *t, p, "mode", st.mode,
        {{"stabilised", StabilisationMode::Stabilised}, {"paper", StabilisationMode::Paper}});
    read_number(c, *t, p, "bulk_viscosity", st.bulk_viscosity, non_negative);
    read_number(c, *t, p, "artificial_viscosity", st.artificial_viscosity, non_negative);
    read_number(c, *t, p, "reconstructed_viscosity", st.reconstructed_viscosity, non_negative);
    read_bool(c, *t, p, "tension_clip", st.tension_clip);
    read_number(c, *t, p, "density_diffusion", st.density_diffusion, non_negative);
    read_bool(c, *t, p, "density_diffusion_interfaces", st.density_diffusion_interfaces);
    read_int(c, *t, p, "density_reinit_interval", st.density_reinit_interval, 0,
             std::numeric_limits<int>::max(), ">= 0");
    read_number(c, *t, p, "shifting", st.shifting, Range{0.0, 10.0, false, false});
}

void read_time(Ctx& c, const toml::table& root, CaseSpec& s) {
    const toml::table* t = read_table(c, root, "", "time", true);
    if (!t)
        return;
    const std::string p = "time";
    check_keys(c, *t, p,
               {"end", "cfl", "viscous_cfl", "force_cfl", "max_dt", "min_dt", "integrator"});
    auto& tm = s.time;
    read_enum<TimeIntegrator>(c, *t, p, "integrator", tm.integrator,
                              {{"midpoint", TimeIntegrator::Midpoint},
                               {"pec", TimeIntegrator::Pec}});
    read_number(c, *t, p, "end", tm.end_time, positive, true);
    read_number(c, *t, p, "cfl", tm.cfl, acoustic_cfl_range);
    read_number(c, *t, p, "viscous_cfl", tm.viscous_cfl, viscous_cfl_range);
    read_number(c, *t, p, "force_cfl", tm.force_cfl, force_cfl_range);
    const bool ok_max = read_number(c, *t, p, "max_dt", tm.max_dt, positive);
    const bool ok_min = read_number(c, *t, p, "min_dt", tm.min_dt, non_negative);
    if (ok_min && tm.min_dt > tm.max_dt && (ok_max || !t->get("max_dt")))
        c.error(*t->get("min_dt"), "time.min_dt",
                fmt::format("must not exceed time.max_dt ({})", format_double(tm.max_dt)));
}

void read_output(Ctx& c, const toml::table& root, CaseSpec& s) {
    const toml::table* t = read_table(c, root, "", "output", false);
    if (!t)
        return;
    const std::string p = "output";
    check_keys(c, *t, p, {"directory", "interval", "formats", "fields", "csv_interval", "walls"});
    auto& o = s.output;
    read_string(c, *t, p, "directory", o.directory, false, true);
    read_number(c, *t, p, "interval", o.interval, non_negative);
    read_string_list(c, *t, p, "formats", o.formats, {"vtk", "hdf5"});
    read_string_list(c, *t, p, "fields", o.fields,
                     {"velocity", "density", "pressure", "mass", "volume", "fluid", "kind", "id",
                      "fallback", "velocity_gradient"});
    read_number(c, *t, p, "csv_interval", o.csv_interval, non_negative);
    read_bool(c, *t, p, "walls", o.write_walls);
}

void read_checkpoint(Ctx& c, const toml::table& root, CaseSpec& s) {
    const toml::table* t = read_table(c, root, "", "checkpoint", false);
    if (!t)
        return;
    const std::string p = "checkpoint";
    check_keys(c, *t, p, {"every_steps", "every_seconds", "at_end"});
    auto& k = s.checkpoint;
    read_int(c, *t, p, "every_steps", k.every_steps, 0, std::numeric_limits<int>::max(), ">= 0");
    read_number(c, *t, p, "every_seconds", k.every_seconds, non_negative);
    read_bool(c, *t, p, "at_end", k.at_end);
}

void read_probes(Ctx& c, const toml::table& root, CaseSpec& s) {
    const toml::table* t = read_table(c, root, "", "probe", false);
    if (!t)
        return;
    check_keys(c, *t, "probe", {"point", "line", "segment"});
    std::map<std::string, std::string> names; // probe name -> key of its first use
    auto check_name = [&](const toml::table& pt, const std::string& p, std::string& name) {
        if (!read_name(c, pt, p, "name", name))
            return;
        const auto [it, fresh] = names.emplace(name, p);
        if (!fresh)
            c.error(*pt.get("name"), join_path(p, "name"),
                    fmt::format("duplicate probe name '{}' (also {})", name, it->second));
    };
    if (const toml::array* points = read_table_array(c, *t, "probe", "point"))
        for (std::size_t i = 0; i < points->size(); ++i) {
            const toml::table& pt = *(*points)[i].as_table();
            const std::string p = index_path("probe.point", i);
            check_keys(c, pt, p, {"name", "position"});
            PointProbeSpec probe;
            check_name(pt, p, probe.name);
            read_vector(c, pt, p, "position", probe.position, true);
            s.point_probes.push_back(std::move(probe));
        }
    if (const toml::array* lines = read_table_array(c, *t, "probe", "line"))
        for (std::size_t i = 0; i < lines->size(); ++i) {
            const toml::table& pt = *(*lines)[i].as_table();
            const std::string p = index_path("probe.line", i);
            check_keys(c, pt, p, {"name", "start", "end"});
            LineProbeSpec probe;
            check_name(pt, p, probe.name);
            const bool ok_a = read_vector(c, pt, p, "start", probe.start, true);
            const bool ok_b = read_vector(c, pt, p, "end", probe.end, true);
            if (ok_a && ok_b && probe.start == probe.end)
                c.error(*pt.get("end"), join_path(p, "end"), "a line probe needs start != end");
            s.line_probes.push_back(std::move(probe));
        }
    if (const toml::array* segs = read_table_array(c, *t, "probe", "segment"))
        for (std::size_t i = 0; i < segs->size(); ++i) {
            const toml::table& pt = *(*segs)[i].as_table();
            const std::string p = index_path("probe.segment", i);
            check_keys(c, pt, p, {"name", "start", "end", "method"});
            SegmentProbeSpec probe;
            check_name(pt, p, probe.name);
            const bool ok_a = read_vector(c, pt, p, "start", probe.start, true);
            const bool ok_b = read_vector(c, pt, p, "end", probe.end, true);
            if (ok_a && ok_b && probe.start == probe.end)
                c.error(*pt.get("end"), join_path(p, "end"),
                        "a segment probe needs start != end (use [[probe.point]] for a point)");
            read_enum<SegmentMethod>(
                c, pt, p, "method", probe.method,
                {{"shepard", SegmentMethod::Shepard}, {"wall_force", SegmentMethod::WallForce}});
            if (probe.method == SegmentMethod::WallForce && s.dimension != 2)
                c.error(*pt.get("method"), join_path(p, "method"),
                        "method = \"wall_force\" is a force per unit length: 2D cases only");
            s.segment_probes.push_back(std::move(probe));
        }
}

void read_limits(Ctx& c, const toml::table& root, CaseSpec& s) {
    const toml::table* t = read_table(c, root, "", "limits", false);
    if (!t)
        return;
    check_keys(c, *t, "limits", {"max_memory_gib"});
    read_number(c, *t, "limits", "max_memory_gib", s.max_memory_gib, positive);
}

CaseSpec validate(Ctx& c, const toml::table& root) {
    CaseSpec s;
    s.source_file = c.file;
    check_keys(c, root, "",
               {"case", "particles", "physics", "fluid", "walls", "domain", "stabilisation", "time",
                "output", "checkpoint", "probe", "limits"});
    read_case_table(c, root, s); // first: the dimension decides vector lengths
    read_particles(c, root, s);
    read_physics(c, root, s);
    read_fluids(c, root, s);
    read_walls(c, root, s);
    read_domain(c, root, s);
    read_stabilisation(c, root, s);
    read_time(c, root, s);
    read_output(c, root, s);
    read_checkpoint(c, root, s);
    read_probes(c, root, s);
    read_limits(c, root, s);
    return s;
}

// ------------------------------------------------------------------------------------------
// --set overrides

std::string_view trim(std::string_view s) {
    const auto ws = [](char ch) { return ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r'; };
    while (!s.empty() && ws(s.front()))
        s.remove_prefix(1);
    while (!s.empty() && ws(s.back()))
        s.remove_suffix(1);
    return s;
}

struct Step {
    std::string key;                  ///< table key (empty for a bracketed index)
    bool bracket = false;             ///< written as [N]: must address an array element
    std::optional<std::size_t> index; ///< the element number (bracketed, or a numeric dotted key)
};

std::optional<std::size_t> parse_index(std::string_view s) {
    if (s.empty() || s.size() > 18 ||
        !std::all_of(s.begin(), s.end(), [](char ch) { return ch >= '0' && ch <= '9'; }))
        return std::nullopt;
    std::size_t v = 0;
    std::from_chars(s.data(), s.data() + s.size(), v);
    return v;
}

bool bare_key_char(char ch) {
    return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
           ch == '_' || ch == '-';
}

/// "fluid[1].region.0.box" -> steps; empty + error text if malformed.
std::vector<Step> parse_key_path(std::string_view key, std::string& error) {
    std::vector<Step> steps;
    std::size_t i = 0;
    while (true) {
        const std::size_t start = i;
        while (i < key.size() && bare_key_char(key[i]))
            ++i;
        if (i == start) {
            error = i < key.size() ? fmt::format("unexpected '{}' in key", key[i])
                                   : std::string("empty key component");
            return {};
        }
        const std::string_view name = key.substr(start, i - start);
        steps.push_back({std::string(name), false, parse_index(name)});
        while (i < key.size() && key[i] == '[') {
            const std::size_t close = key.find(']', i);
            if (close == std::string_view::npos) {
                error = "unclosed '['";
                return {};
            }
            const auto idx = parse_index(key.substr(i + 1, close - i - 1));
            if (!idx) {
                error = fmt::format("'{}' is not an element number (0, 1, ...)",
                                    key.substr(i + 1, close - i - 1));
                return {};
            }
            steps.push_back({std::string(), true, idx});
            i = close + 1;
        }
        if (i == key.size())
            return steps;
        if (key[i] != '.') {
            error = fmt::format("unexpected '{}' in key", key[i]);
            return {};
        }
        ++i;
    }
}

// ------------------------------------------------------------------------------------------
// Input that the packaged toml++ (3.3.0) must not see

/// Where text would make toml++ 3.3.0 classify a non-ASCII code point as whitespace: its
/// is_non_ascii_horizontal_whitespace() reaches TOML_UNREACHABLE for most of U+00A1..U+0499 and
/// U+FB26..U+FEFE (undefined behaviour; upstream issues #190 and #295, found here by
/// scripts/fuzz-case-reader). It does so only outside strings and comments, where TOML allows no
/// non-ASCII character anyway, and in a multi-line basic string right after a backslash. This
/// lexer finds the first such place; the text before it is lexed as toml++ lexes it, and what
/// comes after toml++'s own first error does not matter.
struct UnsafeText {
    std::size_t offset = 0;
    std::string message;
};

std::string code_point_at(std::string_view t, std::size_t i) {
    const auto b = static_cast<unsigned char>(t[i]);
    const int len = b >= 0xF0 ? 4 : b >= 0xE0 ? 3 : b >= 0xC0 ? 2 : 1;
    if (len == 1 || i + static_cast<std::size_t>(len) > t.size())
        return fmt::format("the byte 0x{:02X}", b);
    std::uint32_t cp = b & (0x7Fu >> len);
    for (int k = 1; k < len; ++k) {
        const auto c = static_cast<unsigned char>(t[i + static_cast<std::size_t>(k)]);
        if ((c & 0xC0u) != 0x80u)
            return fmt::format("the byte 0x{:02X}", b);
        cp = (cp << 6) | (c & 0x3Fu);
    }
    return fmt::format("the character U+{:04X} '{}'", cp,
                       t.substr(i, static_cast<std::size_t>(len)));
}

std::optional<UnsafeText> unsafe_for_toml(std::string_view t) {
    enum class In { Outside, Comment, Basic, MultiBasic, Literal, MultiLiteral } in = In::Outside;
    const auto non_ascii = [&](std::size_t i) { return static_cast<unsigned char>(t[i]) >= 0x80; };
    const auto ws = [&](std::size_t i) {
        return t[i] == ' ' || t[i] == '\t' || t[i] == '\n' || t[i] == '\r';
    };
    const auto run_of = [&](std::size_t i, char q) {
        std::size_t n = 0;
        while (i + n < t.size() && t[i + n] == q)
            ++n;
        return n;
    };
    std::size_t i = t.starts_with("\xEF\xBB\xBF") ? 3 : 0; // a UTF-8 byte-order mark
    while (i < t.size()) {
        const char ch = t[i];
        switch (in) {
        case In::Outside:
            if (non_ascii(i))
                return UnsafeText{i, code_point_at(t, i) +
                                         " outside a string or comment (TOML allows characters "
                                         "beyond ASCII only in quotes and after #)"};
            if (ch == '#') {
                in = In::Comment;
            } else if (ch == '"' || ch == '\'') {
                const bool multi = run_of(i, ch) >= 3;
                in = ch == '"' ? (multi ? In::MultiBasic : In::Basic)
                               : (multi ? In::MultiLiteral : In::Literal);
                i += multi ? 3 : 1;
                continue;
            }
            ++i;
            break;
        case In::Comment:
            if (ch == '\n')
                in = In::Outside;
            ++i;
            break;
        case In::Basic:
        case In::Literal:
            if (ch == '\n' || ch == (in == In::Basic ? '"' : '\''))
                in = In::Outside;
            i += (ch == '\\' && in == In::Basic && i + 1 < t.size() && t[i + 1] != '\n') ? 2 : 1;
            break;
        case In::MultiLiteral:
        case In::MultiBasic: {
            const char q = in == In::MultiBasic ? '"' : '\'';
            if (ch == q) {
                const std::size_t n = run_of(i, q);
                if (n >= 3)
                    in = In::Outside; // up to two more quotes belong to the string
                i += n;
                break;
            }
            if (ch != '\\' || in == In::MultiLiteral) {
                ++i;
                break;
            }
            // A backslash: an escape, or a line-ending backslash that trims what follows.
            if (i + 1 >= t.size())
                return std::nullopt;
            if (non_ascii(i + 1))
                return UnsafeText{i + 1, code_point_at(t, i + 1) + " after a backslash in a "
                                                                   "multi-line string (not an "
                                                                   "escape sequence)"};
            if (!ws(i + 1)) {
                i += 2;
                break;
            }
            std::size_t j = i + 1;
            while (j < t.size() && ws(j))
                ++j;
            if (j < t.size() && non_ascii(j))
                return UnsafeText{j, code_point_at(t, j) +
                                         " right after a line-ending backslash in a multi-line "
                                         "string: the TOML library cannot read this; put the "
                                         "character elsewhere or drop the backslash"};
            i = j;
            break;
        }
        }
    }
    return std::nullopt;
}

/// The node for an override's value, with the override as its source.
toml::table parse_override_value(std::string_view value, const std::string& source) {
    const std::string src(source);
    auto parse_one = [&](const std::string& text) -> std::optional<toml::table> {
        if (unsafe_for_toml(text))
            return std::nullopt; // not a TOML value: it is taken as a string below
        try {
            toml::table doc = toml::parse(std::string_view(text), std::string_view(src));
            if (doc.size() == 1 && doc.get("v"))
                return doc;
        } catch (const toml::parse_error&) {
        }
        return std::nullopt;
    };
    if (auto doc = parse_one("v = " + std::string(value)))
        return std::move(*doc);
    // A float literal beyond the range of a double (1e400): keep it as a number (+-inf, or the
    // underflowed value) so that validation reports it as out of range rather than as a string.
    if (!value.empty()) {
        const std::string v(value);
        char* end = nullptr;
        errno = 0;
        const double x = std::strtod(v.c_str(), &end);
        if (errno == ERANGE && end == v.c_str() + v.size())
            if (auto doc =
                    parse_one("v = " + (std::isinf(x) ? format_double(x)
                                                      : std::string(x < 0 ? "-0.0" : "0.0"))))
                return std::move(*doc);
    }
    if (auto doc = parse_one("v = " + toml_string_literal(value)))
        return std::move(*doc);
    toml::table doc;
    doc.insert("v", std::string(value));
    return doc;
}

void apply_override(Ctx& c, toml::table& root, const std::string& text) {
    const std::string shown = std::string(override_prefix) + text;
    const std::size_t eq = text.find('=');
    if (eq == std::string::npos) {
        c.plain(shown + ": expected KEY=VALUE (e.g. --set particles.spacing=0.01)");
        return;
    }
    const std::string_view key = trim(std::string_view(text).substr(0, eq));
    const std::string_view value = trim(std::string_view(text).substr(eq + 1));
    if (key.empty()) {
        c.plain(shown + ": empty key before '='");
        return;
    }
    std::string err;
    const std::vector<Step> steps = parse_key_path(key, err);
    if (steps.empty()) {
        c.plain(fmt::format("{}: malformed key '{}': {}", shown, key, err));
        return;
    }
    toml::table value_doc = parse_override_value(value, shown);
    toml::node* value_node = value_doc.get("v");

    toml::node* cur = &root;
    std::string at; // normalised path of cur
    for (std::size_t k = 0; k < steps.size(); ++k) {
        const Step& st = steps[k];
        const bool last = k + 1 == steps.size();
        const std::string here = st.bracket || (cur->is_array() && st.index)
                                     ? index_path(at, *st.index)
                                     : join_path(at, st.key);
        if (auto* arr = cur->as_array()) {
            if (!st.index) {
                c.plain(
                    fmt::format("{}: {} is an array; address an element as {}[N]", shown, at, at));
                return;
            }
            if (*st.index >= arr->size()) {
                c.plain(fmt::format("{}: element {} is out of range: {} has {} element{}", shown,
                                    *st.index, at, arr->size(), arr->size() == 1 ? "" : "s"));
                return;
            }
            if (last) {
                std::move(*value_node).visit([&](auto&& v) {
                    arr->replace(arr->cbegin() + static_cast<std::ptrdiff_t>(*st.index),
                                 std::move(v));
                });
                return;
            }
            cur = arr->get(*st.index);
        } else if (auto* tbl = cur->as_table()) {
            if (st.bracket) {
                c.plain(fmt::format("{}: {} is not an array", shown,
                                    at.empty() ? std::string("the top level") : at));
                return;
            }
            if (last) {
                std::move(*value_node).visit([&](auto&& v) {
                    tbl->insert_or_assign(st.key, std::move(v));
                });
                return;
            }
            toml::node* next = tbl->get(st.key);
            if (!next) {
                // A new table, marked as coming from this override.
                toml::table made = toml::parse(std::string_view("t = {}"), std::string_view(shown));
                tbl->insert_or_assign(st.key, std::move(*made.get_as<toml::table>("t")));
                next = tbl->get(st.key);
            }
            cur = next;
        } else {
            c.plain(fmt::format("{}: {} is a {}, not a table", shown, at, type_name(*cur)));
            return;
        }
        at = here;
    }
}

std::string read_file_text(const fs::path& file) {
    const std::string name = file.string();
    auto fail = [&](std::string message) {
        Diagnostic d;
        d.file = name;
        d.message = std::move(message);
        return CaseError(std::move(d));
    };
    std::error_code ec;
    const fs::file_status st = fs::status(file, ec);
    if (ec || !fs::exists(st))
        throw fail("cannot read case file: no such file");
    if (fs::is_directory(st))
        throw fail("cannot read case file: it is a directory");
    if (fs::is_regular_file(st)) {
        const auto size = fs::file_size(file, ec);
        if (!ec && size > max_file_bytes)
            throw fail(fmt::format("cannot read case file: it is too large ({} bytes; a case file "
                                   "is text of at most {} bytes)",
                                   size, max_file_bytes));
    }
    std::ifstream in(file, std::ios::binary);
    if (!in)
        throw fail(fmt::format("cannot read case file: {}", std::strerror(errno)));
    std::string text;
    char buf[65536];
    while (in.read(buf, sizeof buf) || in.gcount() > 0) {
        text.append(buf, static_cast<std::size_t>(in.gcount()));
        if (text.size() > max_file_bytes)
            throw fail("cannot read case file: it is too large");
    }
    if (in.bad())
        throw fail("cannot read case file: read error");
    return text;
}

} // namespace

CaseSpec parse_case(std::string_view text, std::string_view source_name,
                    const std::vector<std::string>& overrides) {
    Ctx c;
    c.file = std::string(source_name);
    toml::table root;
    if (const auto bad = unsafe_for_toml(text)) {
        Diagnostic d;
        d.file = c.file;
        d.line =
            1 + static_cast<int>(std::count(
                    text.begin(), text.begin() + static_cast<std::ptrdiff_t>(bad->offset), '\n'));
        d.message = "TOML syntax error: " + bad->message;
        throw CaseError(std::move(d));
    }
    try {
        root = toml::parse(text, source_name);
    } catch (const toml::parse_error& e) {
        Diagnostic d;
        d.file = c.file;
        d.line = static_cast<int>(e.source().begin.line);
        std::string desc(e.description());
        if (desc.find("floating-point") != std::string::npos &&
            desc.find("could not be interpreted") != std::string::npos)
            desc += " (out of range: a number must be finite, at most about 1.8e308 in magnitude)";
        d.message = "TOML syntax error: " + desc;
        throw CaseError(std::move(d));
    }
    for (const auto& o : overrides)
        apply_override(c, root, o);
    if (!c.diags.empty())
        throw CaseError(std::move(c.diags));
    CaseSpec spec = validate(c, root);
    if (!c.diags.empty()) {
        // In file order; problems without a line (missing tables, --set values) last.
        std::stable_sort(c.diags.begin(), c.diags.end(),
                         [](const Diagnostic& a, const Diagnostic& b) {
                             const auto key = [](const Diagnostic& d) {
                                 return d.line > 0 ? d.line : std::numeric_limits<int>::max();
                             };
                             return key(a) < key(b);
                         });
        throw CaseError(std::move(c.diags));
    }
    return spec;
}

CaseSpec read_case_file(const std::filesystem::path& file,
                        const std::vector<std::string>& overrides) {
    const std::string text = read_file_text(file);
    return parse_case(text, file.string(), overrides);
}

} // namespace mlsph
