// The key declarations (mlsph/case/case_keys.hpp): every declared table has a parent, every
// target has the type its key says, every key of a single table is read from its declaration,
// every choice spelling (and alias) reads as its enumerator and prints by its canonical spelling,
// and the generated docs name every key.
#include "mlsph/case/case_keys.hpp"
#include "mlsph/case/case_reader.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>
#include <variant>

using namespace mlsph;

namespace {

const std::filesystem::path minimal_case =
    std::filesystem::path(MLSPH_SOURCE_DIR) / "tests" / "data" / "cases_good" / "minimal_2d.toml";

CaseSpec read_minimal(const std::vector<std::string>& overrides = {}) {
    return read_case_file(minimal_case, overrides);
}

/// Whether the member a target reaches has the type the key declares.
bool field_fits(KeyType type, const FieldRef& f) {
    switch (type) {
    case KeyType::Float:
        return std::holds_alternative<double*>(f);
    case KeyType::Integer:
        return std::holds_alternative<int*>(f);
    case KeyType::Boolean:
        return std::holds_alternative<bool*>(f);
    case KeyType::Name:
    case KeyType::String:
        return std::holds_alternative<std::string*>(f);
    case KeyType::Choice:
        return std::holds_alternative<EnumField>(f);
    case KeyType::ChoiceList:
        return std::holds_alternative<std::vector<std::string>*>(f);
    case KeyType::Vector:
        return std::holds_alternative<std::array<double, 3>*>(f);
    default:
        return false; // structured values are read by hand: no target
    }
}

} // namespace

TEST(CaseKeys, EveryTableIsDeclaredInItsParent) {
    std::set<std::string> paths;
    for (const CaseKey& k : case_keys())
        paths.insert(k.path());
    for (const CaseKey& k : case_keys()) {
        SCOPED_TRACE(k.path());
        if (!k.table.empty()) {
            ASSERT_TRUE(paths.count(std::string(k.table))) << "no key declares the table";
            const std::string t(k.table);
            const std::size_t dot = t.rfind('.');
            const CaseKey* parent = dot == std::string::npos
                                        ? find_case_key("", t)
                                        : find_case_key(t.substr(0, dot), t.substr(dot + 1));
            ASSERT_NE(parent, nullptr);
            EXPECT_TRUE(parent->type == KeyType::Table || parent->type == KeyType::Tables);
        }
        EXPECT_FALSE(k.meaning.empty());
        EXPECT_EQ(find_case_key(k.table, k.name), &k) << "declared twice";
    }
}

TEST(CaseKeys, EveryTargetHasTheDeclaredType) {
    for (const CaseKey& k : case_keys()) {
        SCOPED_TRACE(k.path());
        std::visit(
            [&](auto target) {
                if constexpr (std::is_same_v<decltype(target), std::monostate>) {
                    EXPECT_FALSE(field_fits(k.type, FieldRef{}));
                } else {
                    typename detail::target_owner<decltype(target)>::type owner{};
                    const FieldRef f = target(owner);
                    EXPECT_TRUE(field_fits(k.type, f));
                    if (const auto* e = std::get_if<EnumField>(&f)) // the default is a choice
                        EXPECT_LT(static_cast<std::size_t>(e->get(e->field)),
                                  k.choices.all().size());
                }
            },
            k.target);
        if (k.type == KeyType::Choice || k.type == KeyType::ChoiceList)
            EXPECT_FALSE(k.choices.empty());
    }
}

// Each key of a single table, set by --set to the value it has by default, is accepted and keeps
// that value: the reader knows every declared key and puts it where case_value_text finds it.
TEST(CaseKeys, EverySingleTableKeyIsReadFromItsDeclaration) {
    const CaseSpec defaults = read_minimal();
    int read = 0;
    for (const CaseKey& k : case_keys()) {
        if (!std::holds_alternative<FieldOf<CaseSpec>>(k.target) || k.required ||
            k.type == KeyType::Vector)
            continue;
        SCOPED_TRACE(k.path());
        const std::string value = case_value_text(defaults, k.path());
        const bool quote = k.type == KeyType::String || k.type == KeyType::Choice;
        const std::string text = quote ? "\"" + value + "\"" : value;
        CaseSpec s;
        ASSERT_NO_THROW(s = read_minimal({k.path() + "=" + text}));
        EXPECT_EQ(case_value_text(s, k.path()), value);
        ++read;
    }
    EXPECT_GE(read, 30);
}

TEST(CaseKeys, ChoicesReadAsTheirEnumeratorsAndPrintCanonically) {
    const auto read = [](const std::string& set) { return read_minimal({set}); };
    EXPECT_EQ(read("particles.kernel=cubic_spline").kernel, KernelType::CubicSpline);
    EXPECT_EQ(read("particles.kernel=wendland_c2").kernel, KernelType::WendlandC2);
    EXPECT_EQ(read("particles.kernel=quintic_spline").kernel, KernelType::QuinticSpline);
    EXPECT_EQ(read("particles.mls_weighting=W").mls_weighting, MlsWeighting::Classical);
    EXPECT_EQ(read("particles.mls_derivative=diffuse").mls_derivative, MlsDerivative::Diffuse);
    EXPECT_EQ(read("particles.mls_derivative=kernel").mls_derivative, MlsDerivative::Kernel);
    EXPECT_EQ(read("physics.viscous_operator=morris").viscous_operator, ViscousOperator::Morris);
    EXPECT_EQ(read("physics.viscous_operator=morris_normalised").viscous_operator,
              ViscousOperator::MorrisNormalised);
    EXPECT_EQ(read("walls.condition=no_slip").walls.condition, WallCondition::NoSlip);
    EXPECT_EQ(read("stabilisation.mode=paper").stabilisation.mode, StabilisationMode::Paper);
    // The volume-weighted MLS by either spelling; the banner and the docs print "WV".
    for (const char* spelling : {"WV", "W_V"}) {
        SCOPED_TRACE(spelling);
        const CaseSpec s = read(std::string("particles.mls_weighting=") + spelling);
        EXPECT_EQ(s.mls_weighting, MlsWeighting::VolumeWeighted);
        EXPECT_EQ(case_value_text(s, "particles.mls_weighting"), "WV");
    }
    // Every spelling of every choice of the single tables reads back as its canonical one.
    for (const CaseKey& k : case_keys()) {
        if (k.type != KeyType::Choice || !std::holds_alternative<FieldOf<CaseSpec>>(k.target))
            continue;
        for (const KeyChoice& c : k.choices.all())
            for (const std::string_view spelling : {c.spelling, c.alias}) {
                if (spelling.empty())
                    continue;
                SCOPED_TRACE(k.path() + " = " + std::string(spelling));
                const CaseSpec s = read(k.path() + "=" + std::string(spelling));
                EXPECT_EQ(case_value_text(s, k.path()), c.spelling);
            }
    }
}

TEST(CaseKeys, TheDocsTablesNameEveryKey) {
    const std::string md = case_keys_markdown();
    for (const CaseKey& k : case_keys()) {
        SCOPED_TRACE(k.path());
        const std::string t(k.table);
        std::size_t block = md.find("<!-- case keys: " + (t.empty() ? "top level" : "[" + t + "]"));
        if (block == std::string::npos)
            block = md.find("<!-- case keys: [[" + t + "]]");
        ASSERT_NE(block, std::string::npos);
        const std::string rows = md.substr(block, md.find("<!--", block + 1) - block);
        const std::string row =
            t.empty() ? "[" + std::string(k.name) + "]" : "| `" + std::string(k.name) + "` |";
        EXPECT_NE(rows.find(row), std::string::npos) << rows;
    }
    EXPECT_NE(md.find("| `mls_weighting` | string | `\"W\"`, `\"WV\"` (or `\"W_V\"`) | `\"W\"` |"),
              std::string::npos)
        << md;
}
