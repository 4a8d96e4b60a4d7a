#pragma once
// The case reader's parts (private to the library): the context that collects diagnostics, the
// typed value readers, the declared-key reader (case_keys.hpp), the region readers and the
// tables. case_reader.cpp joins them: text -> (--set overrides) -> validate -> CaseSpec.
#include "mlsph/case/case_error.hpp"
#include "mlsph/case/case_keys.hpp"
#include "mlsph/case/case_spec.hpp"

#include <toml++/toml.h>

#include <array>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mlsph::reading {

/// Source name prefix of every TOML node made from a --set option; a node's origin is recognised
/// by it (toml++ keeps the source of moved nodes).
inline constexpr std::string_view override_prefix = "--set ";

// ---- text

/// "; did you mean 'X'?" for the closest candidate (edit distance <= 2, or a prefix), or "".
std::string did_you_mean(std::string_view got, const std::vector<std::string_view>& candidates);
/// 'a', 'b' or 'c'
std::string quoted_list(const std::vector<std::string_view>& items);
std::string join_path(const std::string& path, std::string_view key);
std::string index_path(const std::string& path, std::size_t i);
std::string format_double(double v);
std::string_view type_name(const toml::node& n);
std::string toml_string_literal(std::string_view s);
/// The value as TOML-like text, shortened to about 80 characters.
std::string render(const toml::node& n);
/// Whether a diagnostic quotes the value: not a table written as a [header] or [[header]]s.
bool quote_value(const toml::node& n);

// ---- diagnostics

struct Ctx {
    std::string file;
    std::vector<Diagnostic> diags;
    int dim = 0; ///< 2 or 3 once [case].dimension is known and valid; 0 = unknown

    static bool from_override(const toml::node& n);
    static int line_of(const toml::node& n);

    /// A problem with the value `n` at dotted path `key`.
    void error(const toml::node& n, std::string key, std::string message);
    /// A problem with something absent from the table `parent` (nullptr: the top level).
    void missing(const toml::node* parent, std::string key, std::string message);
    /// A problem not tied to a TOML node (malformed overrides).
    void plain(std::string message);
    SourceRef ref(const toml::node& n, std::string key) const;
    std::size_t components() const { return dim == 0 ? 0 : static_cast<std::size_t>(dim); }
};

// ---- typed readers: each reports its own problems and returns whether it set `out`

/// Unknown keys of `t` (at `path`; its declarations' table is `table`), with a did-you-mean.
void check_keys(Ctx& c, const toml::table& t, const std::string& path, std::string_view table);
/// Unknown keys of a structured value (a box's min / max).
void check_keys(Ctx& c, const toml::table& t, const std::string& path,
                const std::vector<std::string_view>& allowed);
std::optional<double> as_number(Ctx& c, const toml::node& n, const std::string& key, KeyRange r);
bool read_number(Ctx& c, const toml::table& t, const std::string& path, std::string_view key,
                 double& out, KeyRange r, bool required = false);
/// A vector of `dimension` numbers, stored padded with zeros to 3.
bool as_vector(Ctx& c, const toml::node& n, const std::string& key, std::array<double, 3>& out);
bool read_vector(Ctx& c, const toml::table& t, const std::string& path, std::string_view key,
                 std::array<double, 3>& out, bool required = false);
/// An array of tables ([[key]]); nullptr (after a diagnostic if it is there but wrong) if not.
const toml::array* read_table_array(Ctx& c, const toml::table& t, const std::string& path,
                                    std::string_view key);
/// A table that must be a table; nullptr (after a diagnostic if it is there but wrong) if not.
const toml::table* read_table(Ctx& c, const toml::table& t, const std::string& path,
                              std::string_view key, bool required);

/// Which declared keys of a table were read: set, or there (or required) but refused.
struct KeysRead {
    std::vector<std::string_view> good, bad;
    bool ok(std::string_view name) const;
    bool refused(std::string_view name) const;
};

/// Reads one declared key of `t` into `owner` (the spec that the key's target reaches).
template <class Owner>
bool read_key(Ctx& c, const toml::table& t, const std::string& path, const CaseKey& key,
              Owner& owner);

/// Checks the keys of `t` against the declarations of `table`, then reads every declared key
/// that has a target of type Owner, except those in `by_hand` (the caller reads them).
template <class Owner>
KeysRead read_keys(Ctx& c, const toml::table& t, const std::string& path, std::string_view table,
                   Owner& owner, std::initializer_list<std::string_view> by_hand = {});

/// The declaration of a key that must exist (a programming error otherwise).
const CaseKey& declared(std::string_view table, std::string_view name);

// ---- regions (reader_regions.cpp)

/// box = { min = [...], max = [...] }
bool read_box(Ctx& c, const toml::node& n, const std::string& key, RegionSpec& out);
/// A table holding exactly one of box / polygon (fluid regions, wall obstacles); its keys are
/// those declared for `table`.
bool read_region(Ctx& c, const toml::table& t, const std::string& path, std::string_view table,
                 RegionSpec& out);
/// A [[fluid.region]]: a region plus optional analytic initial fields.
bool read_fluid_region(Ctx& c, const toml::table& t, const std::string& path, RegionSpec& out,
                       bool hydrostatic);

// ---- the tables (reader_tables.cpp)

CaseSpec validate(Ctx& c, const toml::table& root);

// ---- input that the packaged toml++ must not see, and --set (reader_overrides.cpp)

struct UnsafeText {
    std::size_t offset = 0;
    std::string message;
};
/// The first place where toml++ 3.3.0 would reach undefined behaviour on `t`, if any.
std::optional<UnsafeText> unsafe_for_toml(std::string_view t);
/// Puts one --set KEY=VALUE into `root`, or reports why it cannot.
void apply_override(Ctx& c, toml::table& root, const std::string& text);

} // namespace mlsph::reading
