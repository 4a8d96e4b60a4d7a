// The case reader's text helpers: did-you-mean suggestions, key paths, and values rendered as
// TOML-like text for diagnostics.
#include "case/reader_detail.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

namespace mlsph::reading {
namespace {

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

} // namespace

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

namespace {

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

} // namespace

std::string render(const toml::node& n) {
    std::string s;
    render_to(s, n, 0);
    if (s.size() > render_limit)
        s = s.substr(0, render_limit - 3) + "...";
    return s;
}

bool quote_value(const toml::node& n) {
    if (const auto* t = n.as_table())
        return t->is_inline();
    if (const auto* a = n.as_array())
        return !(a->is_array_of_tables() && !a->empty() && !a->front().as_table()->is_inline());
    return true;
}

} // namespace mlsph::reading
