#pragma once
// The case-file keys, each declared once (src/case/case_keys.cpp): its table, name, type, range or
// allowed spellings, unit, meaning and the CaseSpec member it sets; its default is that member's
// initialiser in case_spec.hpp. The reader's type, range and unknown-key checks (and so those of
// --set), the banner's spellings and the key tables of docs/case-files.md (mlsph-run --list-keys)
// all come from this one list.
#include "mlsph/case/case_spec.hpp"

#include <array>
#include <cstddef>
#include <initializer_list>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

namespace mlsph {

enum class KeyType {
    Name,        ///< a string by the name rule (mlsph/io/names.hpp); always required
    String,      ///< free text
    Integer,     ///< an int in `range`
    Float,       ///< a finite number in `range` (integers accepted)
    Boolean,     ///<
    Choice,      ///< one of `choices`: sets an enum (choice i is enumerator i)
    ChoiceList,  ///< an array of distinct `choices`, stored by their canonical spelling
    Vector,      ///< Dim numbers
    BoolVector,  ///< Dim booleans
    Box,         ///< { min = vector, max = vector }
    Polygon,     ///< [[x, y], ...], 2D
    Expression,  ///< an expression of x, y[, z] (a string) or a number
    Expressions, ///< Dim expressions
    Table,       ///< [name]
    Tables,      ///< [[name]]
};

/// A closed, open or half-open interval of numbers; `why` is added to an out-of-range message
/// when the bound is not obvious.
struct KeyRange {
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    bool lo_open = false;
    bool hi_open = false;
    const char* why = nullptr;

    bool contains(double v) const {
        return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
    }
    /// "> 0", ">= 1", "in [1, 3]", "in (0, 0.4]", "finite".
    std::string describe() const;
    /// As describe(), but two neighbouring integers as "2 or 3".
    std::string describe_integers() const;
};

/// One allowed value: the canonical spelling (what the docs and the banner print) and, if any,
/// a second spelling that is read as it.
struct KeyChoice {
    std::string_view spelling;
    std::string_view alias = {};
    bool only_3d = false;
};

/// A key's allowed spellings, in enum order for a Choice.
class KeyChoices {
public:
    constexpr KeyChoices() = default;
    constexpr KeyChoices(std::initializer_list<KeyChoice> choices) {
        for (const KeyChoice& c : choices)
            items_[size_++] = c;
    }
    constexpr std::span<const KeyChoice> all() const { return {items_.data(), size_}; }
    constexpr bool empty() const { return size_ == 0; }

private:
    std::array<KeyChoice, 12> items_{};
    std::size_t size_ = 0;
};

/// An enum member, reached by its choice index.
struct EnumField {
    void* field = nullptr;
    int (*get)(const void* field) = nullptr;
    void (*set)(void* field, int index) = nullptr;
};

/// The member a key sets, by its type.
using FieldRef = std::variant<std::monostate, double*, int*, bool*, std::string*,
                              std::array<double, 3>*, std::vector<std::string>*, EnumField>;

template <class E>
FieldRef field_ref(E& e) {
    if constexpr (std::is_enum_v<E>)
        return EnumField{&e,
                         [](const void* p) { return static_cast<int>(*static_cast<const E*>(p)); },
                         [](void* p, int i) { *static_cast<E*>(p) = static_cast<E>(i); }};
    else
        return &e;
}

namespace detail {
template <class M>
struct member_owner;
template <class T, class C>
struct member_owner<T C::*> {
    using type = C;
};
} // namespace detail

/// The field a key sets, reached from its table's owner through a chain of members (a left fold
/// over .*): field_at<&CaseSpec::time, &TimeSpec::cfl> sets spec.time.cfl.
template <auto First, auto... Rest>
FieldRef field_at(typename detail::member_owner<decltype(First)>::type& owner) {
    return field_ref(((owner.*First).*....*Rest));
}

template <class Owner>
using FieldOf = FieldRef (*)(Owner&);

namespace detail {
/// The owner a target reaches its field from: target_owner<FieldOf<FluidSpec>>::type is FluidSpec.
template <class Target>
struct target_owner;
template <class Owner>
struct target_owner<FieldOf<Owner>> {
    using type = Owner;
};
} // namespace detail

/// Where a read value lands: a member of the spec that its table fills (the case for the single
/// tables, one fluid for [[fluid]], one probe for [[probe.*]]). Empty: the table's reader sets it
/// by hand (structured values: boxes, polygons, expressions, the periodic flags).
using KeyTarget =
    std::variant<std::monostate, FieldOf<CaseSpec>, FieldOf<FluidSpec>, FieldOf<PointProbeSpec>,
                 FieldOf<LineProbeSpec>, FieldOf<SegmentProbeSpec>>;

/// One key of a case file.
struct CaseKey {
    std::string_view table; ///< its table's header path: "particles", "fluid.region"; "" = top
    std::string_view name;
    KeyType type = KeyType::Float;
    bool required = false;
    KeyRange range = {};     ///< Float and Integer
    KeyChoices choices = {}; ///< Choice and ChoiceList
    std::string_view unit = {};
    std::string_view meaning = {};
    KeyTarget target = {};
    /// The docs' range column when the generated one does not say it all (cross-key rules).
    std::string_view range_text = {};
    /// The docs' default column when it is not the member's initialiser as written.
    std::string_view default_text = {};
    bool non_empty = false;        ///< String: "" is refused
    std::string_view element = {}; ///< ChoiceList: what one element names ("side"), for messages

    std::string path() const {
        return table.empty() ? std::string(name) : std::string(table) + "." + std::string(name);
    }
};

/// Every key, table by table in reading order.
std::span<const CaseKey> case_keys();

/// The key `name` of `table` ("" for the top level), or nullptr.
const CaseKey* find_case_key(std::string_view table, std::string_view name);

/// The names of the keys of `table`, in declaration order.
std::vector<std::string_view> case_key_names(std::string_view table);

/// The accepted spellings of a Choice or ChoiceList key for `dimension` (0: unknown, all):
/// canonical spellings first, then their aliases; those valid in 3D only after the others.
std::vector<std::string_view> accepted_spellings(const CaseKey& key, int dimension);

/// The canonical spelling of an accepted one (an alias maps to its canonical spelling); empty if
/// `spelling` is not accepted.
std::string_view canonical_spelling(const CaseKey& key, std::string_view spelling);

/// The value of a key of a single table as the file would spell it (an enum by its canonical
/// spelling, unquoted), e.g. case_value_text(spec, "particles.mls_weighting") == "WV".
std::string case_value_text(const CaseSpec& spec, std::string_view path);

/// Every declared key that a target sets, with its value in `spec` (defaults included), as JSON:
/// { "particles": { "spacing": 0.02, "kernel": "wendland_c2", ... }, "fluid": [ {...} ], ... }.
/// Enums by their canonical spelling, vectors with Dim components (toml++'s JSON writer).
std::string case_settings_json(const CaseSpec& spec);

/// The Markdown key tables of docs/case-files.md, one block per table, each opened by the marker
/// line "<!-- case keys: HEADER -->" (HEADER as [particles] or [[fluid.region]]).
std::string case_keys_markdown();

} // namespace mlsph
