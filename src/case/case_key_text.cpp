// What the key declarations (case_keys.cpp) give besides the reader's checks: the lookups, the
// canonical spellings, a key's value as text (the banner), the case's settings as JSON (the run
// summary) and the Markdown key tables of docs/case-files.md (mlsph-run --list-keys).
#include "mlsph/case/case_keys.hpp"

#include "case/reader_detail.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <variant>

namespace mlsph {
namespace {

using K = KeyType;
constexpr double inf = std::numeric_limits<double>::infinity();

/// A member's value as a case file writes it; strings and enums quoted or bare.
struct ValueText {
    const CaseKey& key;
    bool quoted;

    std::string str(std::string_view s) const {
        return quoted ? reading::toml_string_literal(s) : std::string(s);
    }
    std::string operator()(std::monostate) const { return {}; }
    std::string operator()(const double* v) const { return reading::format_double(*v); }
    std::string operator()(const int* v) const { return std::to_string(*v); }
    std::string operator()(const bool* v) const { return *v ? "true" : "false"; }
    std::string operator()(const std::string* v) const { return str(*v); }
    std::string operator()(const std::array<double, 3>* v) const {
        return fmt::format("[{}, {}, {}]", reading::format_double((*v)[0]),
                           reading::format_double((*v)[1]), reading::format_double((*v)[2]));
    }
    std::string operator()(const std::vector<std::string>* v) const {
        std::string s;
        for (const auto& e : *v)
            s += (s.empty() ? "" : ", ") + reading::toml_string_literal(e);
        return "[" + s + "]";
    }
    std::string operator()(const EnumField& e) const {
        return str(key.choices.all()[static_cast<std::size_t>(e.get(e.field))].spelling);
    }
};

// ---- the docs' tables

std::string type_text(KeyType t) {
    switch (t) {
    case K::Name:
        return "name";
    case K::String:
        return "string";
    case K::Integer:
        return "integer";
    case K::Float:
        return "float";
    case K::Boolean:
        return "boolean";
    case K::Choice:
        return "string";
    case K::ChoiceList:
        return "array of strings";
    case K::Vector:
        return "vector";
    case K::BoolVector:
        return "array of Dim booleans";
    case K::Box:
        return "box";
    case K::Polygon:
        return "polygon";
    case K::Expression:
        return "expression";
    case K::Expressions:
        return "array of Dim expressions";
    case K::Table:
        return "table";
    case K::Tables:
        return "array of tables";
    }
    return {};
}

std::string choices_text(const CaseKey& key) {
    std::string plain, only_3d;
    for (const KeyChoice& c : key.choices.all()) {
        std::string& s = c.only_3d ? only_3d : plain;
        s += fmt::format("{}`\"{}\"`", s.empty() ? "" : ", ", c.spelling);
        if (!c.alias.empty())
            s += fmt::format(" (or `\"{}\"`)", c.alias);
    }
    return only_3d.empty() ? plain : plain + ", and in 3D " + only_3d;
}

std::string range_column(const CaseKey& key) {
    if (!key.range_text.empty())
        return std::string(key.range_text);
    switch (key.type) {
    case K::Float: {
        const std::string d = key.range.describe();
        return d.starts_with("in ") ? d.substr(3) : d;
    }
    case K::Integer: {
        const std::string d = key.range.describe_integers();
        return d.starts_with("in ") ? d.substr(3) : d;
    }
    case K::Name:
        return "a *name* (Conventions)";
    case K::String:
        return key.non_empty ? "non-empty" : "";
    case K::Choice:
        return choices_text(key);
    case K::ChoiceList:
        return "distinct; " + choices_text(key);
    case K::Vector:
        return "finite";
    case K::Box:
        return "min < max";
    case K::Polygon:
        return "2D only, simple, >= 3 vertices";
    default:
        return "";
    }
}

std::string default_column(const CaseKey& key) {
    if (key.required)
        return key.type == K::Tables ? "— (at least one)" : "—";
    if (!key.default_text.empty())
        return std::string(key.default_text);
    // The initialiser of the member the key sets, in a default-made owner.
    const std::string v = std::visit(
        [&](auto target) -> std::string {
            if constexpr (std::is_same_v<decltype(target), std::monostate>) {
                return {};
            } else {
                typename detail::target_owner<decltype(target)>::type owner{};
                return std::visit(ValueText{key, true}, target(owner));
            }
        },
        key.target);
    if (v.empty())
        return "none";
    return key.type == K::Float || key.type == K::Integer ? v : "`" + v + "`";
}

std::string escape_cell(std::string_view s) {
    std::string out;
    for (const char ch : s) {
        if (ch == '|')
            out += '\\';
        out += ch;
    }
    return out;
}

/// The header of a table as a file writes it: [particles], [[fluid.region]].
std::string table_header(std::string_view table) {
    const std::size_t dot = table.rfind('.');
    const CaseKey* self = dot == std::string_view::npos
                              ? find_case_key("", table)
                              : find_case_key(table.substr(0, dot), table.substr(dot + 1));
    const bool array = self && self->type == K::Tables;
    return fmt::format("{}{}{}", array ? "[[" : "[", table, array ? "]]" : "]");
}

} // namespace

std::string KeyRange::describe() const {
    using reading::format_double;
    if (lo == -inf && hi == inf)
        return "finite";
    if (hi == inf)
        return (lo_open ? "> " : ">= ") + format_double(lo);
    if (lo == -inf)
        return (hi_open ? "< " : "<= ") + format_double(hi);
    return fmt::format("in {}{}, {}{}", lo_open ? "(" : "[", format_double(lo), format_double(hi),
                       hi_open ? ")" : "]");
}

std::string KeyRange::describe_integers() const {
    if (!lo_open && !hi_open && hi == lo + 1.0)
        return fmt::format("{} or {}", reading::format_double(lo), reading::format_double(hi));
    return describe();
}

const CaseKey* find_case_key(std::string_view table, std::string_view name) {
    for (const CaseKey& k : case_keys())
        if (k.table == table && k.name == name)
            return &k;
    return nullptr;
}

std::vector<std::string_view> case_key_names(std::string_view table) {
    std::vector<std::string_view> names;
    for (const CaseKey& k : case_keys())
        if (k.table == table)
            names.push_back(k.name);
    return names;
}

std::vector<std::string_view> accepted_spellings(const CaseKey& key, int dimension) {
    std::vector<std::string_view> out;
    for (const bool only_3d : {false, true}) {
        if (only_3d && dimension == 2)
            break;
        for (const KeyChoice& c : key.choices.all())
            if (c.only_3d == only_3d)
                out.push_back(c.spelling);
        for (const KeyChoice& c : key.choices.all())
            if (c.only_3d == only_3d && !c.alias.empty())
                out.push_back(c.alias);
    }
    return out;
}

std::string_view canonical_spelling(const CaseKey& key, std::string_view spelling) {
    for (const KeyChoice& c : key.choices.all())
        if (c.spelling == spelling || (!c.alias.empty() && c.alias == spelling))
            return c.spelling;
    return {};
}

std::string case_value_text(const CaseSpec& spec, std::string_view path) {
    const std::size_t dot = path.rfind('.');
    const CaseKey* key = dot == std::string_view::npos
                             ? find_case_key("", path)
                             : find_case_key(path.substr(0, dot), path.substr(dot + 1));
    const auto* target = key ? std::get_if<FieldOf<CaseSpec>>(&key->target) : nullptr;
    if (!target)
        throw std::invalid_argument(fmt::format("no case key {} of a single table", path));
    CaseSpec copy = spec; // the target gives write access
    return std::visit(ValueText{*key, false}, (*target)(copy));
}

namespace {

/// A member's value as a TOML node: vectors with `dimension` components, enums by spelling.
struct TomlValue {
    const CaseKey& key;
    int dimension;

    void operator()(std::monostate, toml::table&) const {}
    void operator()(const double* v, toml::table& t) const { t.insert(key.name, *v); }
    void operator()(const int* v, toml::table& t) const {
        t.insert(key.name, static_cast<std::int64_t>(*v));
    }
    void operator()(const bool* v, toml::table& t) const { t.insert(key.name, *v); }
    void operator()(const std::string* v, toml::table& t) const { t.insert(key.name, *v); }
    void operator()(const std::array<double, 3>* v, toml::table& t) const {
        toml::array a;
        for (int d = 0; d < dimension; ++d)
            a.push_back((*v)[static_cast<std::size_t>(d)]);
        t.insert(key.name, std::move(a));
    }
    void operator()(const std::vector<std::string>* v, toml::table& t) const {
        toml::array a;
        for (const auto& e : *v)
            a.push_back(e);
        t.insert(key.name, std::move(a));
    }
    void operator()(const EnumField& e, toml::table& t) const {
        t.insert(key.name,
                 std::string(key.choices.all()[static_cast<std::size_t>(e.get(e.field))].spelling));
    }
};

/// The table at a dotted header path, made on the way.
toml::table& table_at(toml::table& root, std::string_view path) {
    toml::table* t = &root;
    while (!path.empty()) {
        const std::size_t dot = path.find('.');
        const std::string part(path.substr(0, dot));
        if (!t->get(part))
            t->insert(part, toml::table{});
        t = t->get_as<toml::table>(part);
        path = dot == std::string_view::npos ? std::string_view() : path.substr(dot + 1);
    }
    return *t;
}

/// The keys of `table` that `owner` holds, into `out`.
template <class Owner>
void put_keys(std::string_view table, Owner& owner, int dimension, toml::table& out) {
    for (const CaseKey& k : case_keys())
        if (const auto* target = std::get_if<FieldOf<Owner>>(&k.target); target && k.table == table)
            std::visit([&](const auto& f) { TomlValue{k, dimension}(f, out); }, (*target)(owner));
}

template <class Owner>
void put_array(toml::table& root, std::string_view table, std::vector<Owner>& owners,
               int dimension) {
    if (owners.empty())
        return;
    const std::size_t dot = table.rfind('.');
    toml::table& parent = table_at(root, dot == std::string_view::npos ? "" : table.substr(0, dot));
    toml::array a;
    for (Owner& o : owners) {
        toml::table t;
        put_keys(table, o, dimension, t);
        a.push_back(std::move(t));
    }
    parent.insert(std::string(dot == std::string_view::npos ? table : table.substr(dot + 1)),
                  std::move(a));
}

} // namespace

std::string case_settings_json(const CaseSpec& spec) {
    CaseSpec s = spec; // the targets give write access
    toml::table root;
    std::string_view last;
    for (const CaseKey& k : case_keys()) // the rows of a table are together
        if (std::holds_alternative<FieldOf<CaseSpec>>(k.target) && k.table != last) {
            put_keys(k.table, s, s.dimension, table_at(root, k.table));
            last = k.table;
        }
    put_array(root, "fluid", s.fluids, s.dimension);
    put_array(root, "probe.point", s.point_probes, s.dimension);
    put_array(root, "probe.line", s.line_probes, s.dimension);
    put_array(root, "probe.segment", s.segment_probes, s.dimension);
    std::ostringstream os;
    os << toml::json_formatter{root};
    return os.str();
}

std::string case_keys_markdown() {
    std::vector<std::string_view> tables;
    for (const CaseKey& k : case_keys())
        if (std::find(tables.begin(), tables.end(), k.table) == tables.end())
            tables.push_back(k.table);
    std::string md;
    for (const std::string_view table : tables) {
        if (!md.empty())
            md += '\n';
        md += fmt::format("<!-- case keys: {} -->\n",
                          table.empty() ? std::string("top level") : table_header(table));
        md += table.empty() ? "| table | type | required | meaning |\n|---|---|---|---|\n"
                            : "| key | type | range | default | unit | meaning |\n"
                              "|---|---|---|---|---|---|\n";
        for (const CaseKey& k : case_keys()) {
            if (k.table != table)
                continue;
            if (table.empty())
                md += fmt::format("| `{}` | {} | {} | {} |\n", table_header(k.name),
                                  type_text(k.type), k.required ? "yes" : "no",
                                  escape_cell(k.meaning));
            else
                md += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", k.name, type_text(k.type),
                                  escape_cell(range_column(k)), escape_cell(default_column(k)),
                                  k.unit, escape_cell(k.meaning));
        }
    }
    return md;
}

} // namespace mlsph
