// The case reader's value readers: the diagnostics context, the typed readers and
// the reader of declared keys (case_keys.hpp), which turns a key's declaration into its type and
// range checks and sets the member it names.
#include "case/reader_detail.hpp"

#include "mlsph/io/names.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <variant>

namespace mlsph::reading {

// ------------------------------------------------------------------------------------------
// Validation context: collects diagnostics.

bool Ctx::from_override(const toml::node& n) {
    const auto& p = n.source().path;
    return p && std::string_view(*p).starts_with(override_prefix);
}

int Ctx::line_of(const toml::node& n) {
    return from_override(n) ? 0 : static_cast<int>(n.source().begin.line);
}

void Ctx::error(const toml::node& n, std::string key, std::string message) {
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

void Ctx::missing(const toml::node* parent, std::string key, std::string message) {
    Diagnostic d;
    d.file = file;
    d.key = std::move(key);
    d.message = std::move(message);
    d.line = parent ? line_of(*parent) : 0;
    diags.push_back(std::move(d));
}

void Ctx::plain(std::string message) {
    Diagnostic d;
    d.file = file;
    d.message = std::move(message);
    diags.push_back(std::move(d));
}

SourceRef Ctx::ref(const toml::node& n, std::string key) const {
    SourceRef r;
    r.file = file;
    r.line = line_of(n);
    r.key = std::move(key);
    return r;
}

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

void check_keys(Ctx& c, const toml::table& t, const std::string& path, std::string_view table) {
    check_keys(c, t, path, case_key_names(table));
}

std::optional<double> as_number(Ctx& c, const toml::node& n, const std::string& key, KeyRange r) {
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
                 double& out, KeyRange r, bool required) {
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

namespace {

bool read_int(Ctx& c, const toml::table& t, const std::string& path, const CaseKey& key, int& out) {
    const toml::node* n = t.get(key.name);
    const std::string kp = join_path(path, key.name);
    const std::string range_text = key.range.describe_integers();
    if (!n) {
        if (key.required)
            c.missing(&t, kp, "missing required key (an integer, " + range_text + ")");
        return false;
    }
    const auto* i = n->as_integer();
    if (!i) {
        c.error(*n, kp, fmt::format("expected an integer, got {}", type_name(*n)));
        return false;
    }
    const std::int64_t v = i->get();
    if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max() ||
        !key.range.contains(static_cast<double>(v))) {
        c.error(*n, kp, "out of range: must be " + range_text);
        return false;
    }
    out = static_cast<int>(v);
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
        const auto bad = std::find_if_not(
            v.begin(), v.end(), [](char ch) { return valid_name(std::string_view(&ch, 1)); });
        const auto u = static_cast<unsigned char>(*bad);
        const std::string what = u >= 0x80  ? std::string("a non-ASCII character")
                                 : u == ' ' ? std::string("a space")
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

bool read_choice(Ctx& c, const toml::table& t, const std::string& path, const CaseKey& key,
                 const EnumField& out) {
    const toml::node* n = t.get(key.name);
    if (!n)
        return false;
    const std::string kp = join_path(path, key.name);
    const std::vector<std::string_view> names = accepted_spellings(key, c.dim);
    const auto* s = n->as_string();
    if (!s) {
        c.error(*n, kp,
                fmt::format("expected a string ({}), got {}", quoted_list(names), type_name(*n)));
        return false;
    }
    const auto all = key.choices.all();
    const std::string_view canonical = canonical_spelling(key, s->get());
    for (std::size_t i = 0; i < all.size(); ++i)
        if (!canonical.empty() && all[i].spelling == canonical) {
            out.set(out.field, static_cast<int>(i));
            return true;
        }
    c.error(*n, kp, "unknown value; must be " + quoted_list(names) + did_you_mean(s->get(), names));
    return false;
}

/// An array of distinct spellings of `key`'s choices, stored by their canonical spellings; those
/// valid in 3D only are refused in 2D.
bool read_choice_list(Ctx& c, const toml::table& t, const std::string& path, const CaseKey& key,
                      std::vector<std::string>& out) {
    const toml::node* n = t.get(key.name);
    if (!n)
        return false;
    const std::string kp = join_path(path, key.name);
    const std::vector<std::string_view> valid = accepted_spellings(key, c.dim);
    const std::vector<std::string_view> any_dim = accepted_spellings(key, 0);
    const auto* a = n->as_array();
    if (!a) {
        c.error(*n, kp, fmt::format("expected an array of strings, got {}", type_name(*n)));
        return false;
    }
    std::vector<std::string> written, items; // as written, and by canonical spelling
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
        const std::string canonical(canonical_spelling(key, v));
        if (std::find(valid.begin(), valid.end(), v) == valid.end()) {
            if (std::find(any_dim.begin(), any_dim.end(), v) != any_dim.end())
                c.error(e, ep, "'" + v + "' is only valid in 3D; must be " + quoted_list(valid));
            else
                c.error(e, ep,
                        "unknown value; must be " + quoted_list(valid) + did_you_mean(v, valid));
            ok = false;
        } else if (std::find(written.begin(), written.end(), v) != written.end()) {
            c.error(e, ep, "'" + v + "' is listed twice");
            ok = false;
        } else if (std::find(items.begin(), items.end(), canonical) != items.end()) {
            c.error(e, ep,
                    fmt::format("'{}' names the {} '{}' a second time", v, key.element, canonical));
            ok = false;
        } else {
            written.push_back(v);
            items.push_back(canonical);
        }
    }
    if (ok)
        out = std::move(items);
    return ok;
}

} // namespace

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
        const auto x = as_number(c, (*a)[i], index_path(key, i), KeyRange{});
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
                 std::array<double, 3>& out, bool required) {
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
// Declared keys

bool KeysRead::ok(std::string_view name) const {
    return std::find(good.begin(), good.end(), name) != good.end();
}

bool KeysRead::refused(std::string_view name) const {
    return std::find(bad.begin(), bad.end(), name) != bad.end();
}

const CaseKey& declared(std::string_view table, std::string_view name) {
    const CaseKey* k = find_case_key(table, name);
    if (!k)
        throw std::logic_error(fmt::format("case key {}.{} is not declared", table, name));
    return *k;
}

template <class Owner>
bool read_key(Ctx& c, const toml::table& t, const std::string& path, const CaseKey& key,
              Owner& owner) {
    const auto* target = std::get_if<FieldOf<Owner>>(&key.target);
    if (!target)
        throw std::logic_error(fmt::format("case key {} has no target here", key.path()));
    const FieldRef field = (*target)(owner);
    switch (key.type) {
    case KeyType::Float:
        return read_number(c, t, path, key.name, *std::get<double*>(field), key.range,
                           key.required);
    case KeyType::Integer:
        return read_int(c, t, path, key, *std::get<int*>(field));
    case KeyType::Boolean:
        return read_bool(c, t, path, key.name, *std::get<bool*>(field));
    case KeyType::String:
        return read_string(c, t, path, key.name, *std::get<std::string*>(field), key.required,
                           key.non_empty);
    case KeyType::Name:
        return read_name(c, t, path, key.name, *std::get<std::string*>(field));
    case KeyType::Choice:
        return read_choice(c, t, path, key, std::get<EnumField>(field));
    case KeyType::ChoiceList:
        return read_choice_list(c, t, path, key, *std::get<std::vector<std::string>*>(field));
    case KeyType::Vector:
        return read_vector(c, t, path, key.name, *std::get<std::array<double, 3>*>(field),
                           key.required);
    default:
        throw std::logic_error(fmt::format("case key {} has a structured type", key.path()));
    }
}

template <class Owner>
KeysRead read_keys(Ctx& c, const toml::table& t, const std::string& path, std::string_view table,
                   Owner& owner, std::initializer_list<std::string_view> by_hand) {
    check_keys(c, t, path, table);
    KeysRead read;
    for (const CaseKey& key : case_keys()) {
        if (key.table != table || !std::holds_alternative<FieldOf<Owner>>(key.target) ||
            std::find(by_hand.begin(), by_hand.end(), key.name) != by_hand.end())
            continue;
        if (read_key(c, t, path, key, owner))
            read.good.push_back(key.name);
        else if (key.required || t.get(key.name))
            read.bad.push_back(key.name);
    }
    return read;
}

#define MLSPH_READ_KEYS_FOR(Owner)                                                                 \
    template bool read_key<Owner>(Ctx&, const toml::table&, const std::string&, const CaseKey&,    \
                                  Owner&);                                                         \
    template KeysRead read_keys<Owner>(Ctx&, const toml::table&, const std::string&,               \
                                       std::string_view, Owner&,                                   \
                                       std::initializer_list<std::string_view>);
MLSPH_READ_KEYS_FOR(CaseSpec)
MLSPH_READ_KEYS_FOR(FluidSpec)
MLSPH_READ_KEYS_FOR(PointProbeSpec)
MLSPH_READ_KEYS_FOR(LineProbeSpec)
MLSPH_READ_KEYS_FOR(SegmentProbeSpec)
#undef MLSPH_READ_KEYS_FOR

} // namespace mlsph::reading
