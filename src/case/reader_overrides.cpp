// The case reader's --set overrides: KEY=VALUE parsed into a path and a TOML value and put into
// the file's table before validation, so that an override is checked against the same key
// declarations as the file (case_keys.hpp) and reported as coming from --set. Also the guard
// against text that the packaged toml++ must not see, which the overrides' values pass too.
#include "case/reader_detail.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iterator>
#include <optional>
#include <utility>

namespace mlsph::reading {
namespace {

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

/// The character at byte i, for a message.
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

} // namespace

/// Where text would make toml++ 3.3.0 classify a non-ASCII code point as whitespace: its
/// is_non_ascii_horizontal_whitespace() reaches TOML_UNREACHABLE for most of U+00A1..U+0499 and
/// U+FB26..U+FEFE (undefined behaviour; upstream issues #190 and #295, found here by
/// scripts/fuzz-case-reader). It does so only outside strings and comments, where TOML allows no
/// non-ASCII character anyway, and in a multi-line basic string right after a backslash. This
/// lexer finds the first such place; the text before it is lexed as toml++ lexes it, and what
/// comes after toml++'s own first error does not matter.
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

namespace {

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

} // namespace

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

} // namespace mlsph::reading
