// Case-file reader: a complete case with every value checked, defaults, the derived EOS field,
// --set overrides, odd input that must not crash, and the table of bad files in
// tests/data/cases_bad/, each of which states in its header what the CaseError must say:
//   # expect: <substring>   a diagnostic line must contain it (one or more of these)
//   # line: <N>             ...and that diagnostic must be at line N of the file
//   # set: <key=value>      an override to apply (one or more)
//   # count: <N>            the number of diagnostics
#include "mlsph/case/case_reader.hpp"
#include "mlsph/solver/case_settings.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

using namespace mlsph;
namespace fs = std::filesystem;

namespace {

const fs::path data_dir = fs::path(MLSPH_SOURCE_DIR) / "tests" / "data";

using V3 = std::array<double, 3>;

/// The CaseError thrown by `f`, or a test failure.
template <class F>
CaseError error_of(F&& f) {
    try {
        f();
    } catch (const CaseError& e) {
        return e;
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected a CaseError, got " << e.what();
        return CaseError(Diagnostic{});
    }
    ADD_FAILURE() << "expected a CaseError, got none";
    return CaseError(Diagnostic{});
}

const char* minimal_case = R"(
[case]
name = "m"
dimension = 2
[particles]
spacing = 0.02
[[fluid]]
name = "water"
density = 1000
sound_speed = 10
[[fluid.region]]
box = { min = [0, 0], max = [1, 0.5] }
[time]
end = 1
)";

} // namespace

// ---- Diagnostic and CaseError ----

TEST(Diagnostic, FormatsAllParts) {
    EXPECT_EQ((Diagnostic{"a.toml", 3, "x.y", "1", "bad"}).str(), "a.toml:3: x.y = 1: bad");
    EXPECT_EQ((Diagnostic{"a.toml", 0, "x.y", "1", "bad"}).str(), "a.toml: x.y = 1: bad");
    EXPECT_EQ((Diagnostic{"a.toml", 3, "x.y", "", "bad"}).str(), "a.toml:3: x.y: bad");
    EXPECT_EQ((Diagnostic{"a.toml", 3, "", "", "bad"}).str(), "a.toml:3: bad");
    EXPECT_EQ((Diagnostic{"", 0, "", "", "bad"}).str(), "bad");
    EXPECT_EQ((Diagnostic{"a.toml", 0, "x.y", "2", "bad", true}).str(), "--set x.y=2: bad");
}

TEST(CaseError, JoinsDiagnosticsWithNewlines) {
    const CaseError e({Diagnostic{"f", 1, "a", "", "one"}, Diagnostic{"f", 2, "b", "", "two"}});
    EXPECT_STREQ(e.what(), "f:1: a: one\nf:2: b: two");
    EXPECT_EQ(e.diagnostics().size(), 2u);
    SourceRef where{"g.toml", 7, "fluid[0].region[1].box"};
    EXPECT_EQ(make_diagnostic(where, "outside the tank").str(),
              "g.toml:7: fluid[0].region[1].box: outside the tank");
}

// ---- good cases ----

TEST(CaseReader, CompleteCaseEveryValue) {
    const fs::path file = data_dir / "cases_good" / "complete_2d.toml";
    const CaseSpec s = read_case_file(file);
    const std::string f = file.string();
    EXPECT_EQ(s.source_file, f);
    EXPECT_EQ(s.name, "dam_break_2d");
    EXPECT_EQ(s.description, "Two fluids collapse in a tank with a wedge");
    EXPECT_EQ(s.dimension, 2);

    EXPECT_DOUBLE_EQ(s.spacing, 0.01);
    EXPECT_EQ(s.kernel, KernelType::QuinticSpline);
    EXPECT_DOUBLE_EQ(s.h_over_dx, 1.5);
    EXPECT_EQ(s.mls_weighting, MlsWeighting::VolumeWeighted);
    EXPECT_EQ(s.mls_derivative, MlsDerivative::Diffuse);
    EXPECT_DOUBLE_EQ(s.mls_max_condition, 1e8);
    EXPECT_DOUBLE_EQ(s.jitter, 0.1);
    EXPECT_EQ(s.jitter_seed, 3);
    EXPECT_EQ(s.gravity, (V3{0.5, -9.81, 0}));

    ASSERT_EQ(s.fluids.size(), 2u);
    const FluidSpec& w = s.fluids[0];
    EXPECT_EQ(w.name, "water");
    EXPECT_DOUBLE_EQ(w.density, 1000);
    EXPECT_DOUBLE_EQ(w.viscosity, 1e-3);
    EXPECT_DOUBLE_EQ(w.eos.gamma, 7);
    EXPECT_DOUBLE_EQ(w.eos.sound_speed, 20);
    EXPECT_DOUBLE_EQ(w.eos.bulk_modulus, 1000 * 20.0 * 20.0 / 7);
    EXPECT_DOUBLE_EQ(w.eos.background_pressure, 100);
    EXPECT_EQ(w.initial_velocity, (V3{0.1, 0, 0}));
    EXPECT_FALSE(w.hydrostatic_init);
    EXPECT_EQ(w.where.file, f);
    EXPECT_EQ(w.where.line, 21);
    EXPECT_EQ(w.where.key, "fluid[0]");
    ASSERT_EQ(w.regions.size(), 2u);
    EXPECT_EQ(w.regions[0].shape, RegionSpec::Shape::Box);
    EXPECT_EQ(w.regions[0].box_min, (V3{0, 0, 0}));
    EXPECT_EQ(w.regions[0].box_max, (V3{0.5, 1.0, 0}));
    EXPECT_EQ(w.regions[0].where.file, f);
    EXPECT_EQ(w.regions[0].where.line, 32);
    EXPECT_EQ(w.regions[0].where.key, "fluid[0].region[0].box");
    EXPECT_EQ(w.regions[1].shape, RegionSpec::Shape::Polygon);
    using P = std::array<double, 2>;
    EXPECT_EQ(w.regions[1].polygon, (std::vector<P>{{0.5, 0.0}, {0.8, 0.0}, {0.5, 0.3}}));
    EXPECT_EQ(w.regions[1].where.line, 35);
    EXPECT_EQ(w.regions[1].where.key, "fluid[0].region[1].polygon");

    const FluidSpec& o = s.fluids[1];
    EXPECT_EQ(o.name, "oil");
    EXPECT_DOUBLE_EQ(o.density, 900);
    EXPECT_DOUBLE_EQ(o.viscosity, 0.05);
    EXPECT_DOUBLE_EQ(o.eos.gamma, 1);
    EXPECT_DOUBLE_EQ(o.eos.bulk_modulus, 3.6e5);
    EXPECT_DOUBLE_EQ(o.eos.sound_speed, 20.0); // sqrt(1 * 3.6e5 / 900)
    EXPECT_DOUBLE_EQ(o.eos.background_pressure, 0);
    EXPECT_TRUE(o.hydrostatic_init);
    EXPECT_EQ(o.where.line, 37);
    EXPECT_EQ(o.where.key, "fluid[1]");
    ASSERT_EQ(o.regions.size(), 1u);
    EXPECT_EQ(o.regions[0].box_min, (V3{1.2, 0, 0}));
    EXPECT_EQ(o.regions[0].box_max, (V3{1.6, 0.2, 0}));

    ASSERT_TRUE(s.walls.tank.has_value());
    EXPECT_EQ(s.walls.tank->shape, RegionSpec::Shape::Box);
    EXPECT_EQ(s.walls.tank->box_min, (V3{0, 0, 0}));
    EXPECT_EQ(s.walls.tank->box_max, (V3{1.6, 1.2, 0}));
    EXPECT_EQ(s.walls.tank->where.key, "walls.tank");
    EXPECT_EQ(s.walls.tank->where.line, 48);
    EXPECT_EQ(s.walls.tank_sides, (std::vector<std::string>{"left", "right", "bottom", "top"}));
    EXPECT_EQ(s.walls.layers, 4);
    EXPECT_EQ(s.walls.condition, WallCondition::NoSlip);
    EXPECT_DOUBLE_EQ(s.walls.pressure_floor, -1000);
    ASSERT_EQ(s.walls.obstacles.size(), 2u);
    EXPECT_EQ(s.walls.obstacles[0].box_min, (V3{1.0, 0, 0}));
    EXPECT_EQ(s.walls.obstacles[0].box_max, (V3{1.1, 0.1, 0}));
    EXPECT_EQ(s.walls.obstacles[0].where.key, "walls.obstacle[0].box");
    EXPECT_EQ(s.walls.obstacles[1].shape, RegionSpec::Shape::Polygon);
    EXPECT_EQ(s.walls.obstacles[1].polygon.size(), 4u);
    EXPECT_EQ(s.walls.obstacles[1].where.key, "walls.obstacle[1].polygon");
    EXPECT_EQ(s.walls.obstacles[1].where.line, 58);

    ASSERT_TRUE(s.domain.box.has_value());
    EXPECT_EQ(s.domain.box->box_min, (V3{-0.1, -0.1, 0}));
    EXPECT_EQ(s.domain.box->box_max, (V3{1.7, 1.3, 0}));
    EXPECT_EQ(s.domain.box->where.key, "domain");
    EXPECT_EQ(s.domain.periodic, (std::array<bool, 3>{true, false, false}));

    EXPECT_EQ(s.stabilisation.mode, StabilisationMode::Paper);
    EXPECT_DOUBLE_EQ(s.stabilisation.bulk_viscosity, 0.1);
    EXPECT_DOUBLE_EQ(s.stabilisation.density_diffusion, 0.0);
    EXPECT_EQ(s.stabilisation.density_reinit_interval, 20);
    EXPECT_DOUBLE_EQ(s.stabilisation.shifting, 0.5);

    EXPECT_DOUBLE_EQ(s.time.end_time, 2.5);
    EXPECT_DOUBLE_EQ(s.time.cfl, 0.2);
    EXPECT_DOUBLE_EQ(s.time.viscous_cfl, 0.1);
    EXPECT_DOUBLE_EQ(s.time.force_cfl, 0.2);
    EXPECT_DOUBLE_EQ(s.time.max_dt, 1e-3);
    EXPECT_DOUBLE_EQ(s.time.min_dt, 1e-9);

    EXPECT_EQ(s.output.directory, "results/dam");
    EXPECT_DOUBLE_EQ(s.output.interval, 0.02);
    EXPECT_EQ(s.output.formats, (std::vector<std::string>{"vtk"}));
    EXPECT_EQ(s.output.fields, (std::vector<std::string>{"velocity", "pressure", "kind", "id",
                                                         "fallback", "velocity_gradient"}));
    EXPECT_DOUBLE_EQ(s.output.csv_interval, 0.001);
    EXPECT_FALSE(s.output.write_walls);

    ASSERT_EQ(s.point_probes.size(), 2u);
    EXPECT_EQ(s.point_probes[0].name, "p1");
    EXPECT_EQ(s.point_probes[0].position, (V3{1.6, 0.05, 0}));
    EXPECT_EQ(s.point_probes[1].name, "p2");
    EXPECT_EQ(s.point_probes[1].position, (V3{1.6, 0.15, 0}));
    ASSERT_EQ(s.line_probes.size(), 1u);
    EXPECT_EQ(s.line_probes[0].name, "h1");
    EXPECT_EQ(s.line_probes[0].start, (V3{0.3, 0, 0}));
    EXPECT_EQ(s.line_probes[0].end, (V3{0.3, 1.2, 0}));

    EXPECT_DOUBLE_EQ(s.max_memory_gib, 2.5);
}

TEST(CaseReader, DefaultsApply) {
    const CaseSpec s = read_case_file(data_dir / "cases_good" / "minimal_2d.toml");
    const CaseSpec d; // the documented defaults
    EXPECT_EQ(s.name, "minimal");
    EXPECT_EQ(s.description, "");
    EXPECT_EQ(s.kernel, d.kernel);
    EXPECT_EQ(s.kernel, KernelType::WendlandC2);
    EXPECT_DOUBLE_EQ(s.h_over_dx, 1.3);
    EXPECT_EQ(s.mls_weighting, MlsWeighting::Classical);
    EXPECT_EQ(s.mls_derivative, MlsDerivative::Full);
    EXPECT_DOUBLE_EQ(s.mls_max_condition, 1e2);
    EXPECT_EQ(s.jitter, 0.0);
    EXPECT_EQ(s.jitter_seed, 0);
    EXPECT_EQ(s.gravity, (V3{0, -9.81, 0}));
    ASSERT_EQ(s.fluids.size(), 1u);
    EXPECT_DOUBLE_EQ(s.fluids[0].viscosity, 0.0);
    EXPECT_DOUBLE_EQ(s.fluids[0].eos.gamma, 7.0);
    EXPECT_DOUBLE_EQ(s.fluids[0].eos.background_pressure, 0.0);
    EXPECT_EQ(s.fluids[0].initial_velocity, (V3{0, 0, 0}));
    EXPECT_TRUE(s.fluids[0].hydrostatic_init);
    EXPECT_FALSE(s.walls.tank.has_value());
    EXPECT_EQ(s.walls.tank_sides, d.walls.tank_sides);
    EXPECT_TRUE(s.walls.obstacles.empty());
    EXPECT_EQ(s.walls.layers, 0);
    EXPECT_EQ(s.walls.condition, WallCondition::FreeSlip);
    EXPECT_DOUBLE_EQ(s.walls.pressure_floor, 0.0);
    EXPECT_FALSE(s.domain.box.has_value());
    EXPECT_EQ(s.domain.periodic, (std::array<bool, 3>{false, false, false}));
    EXPECT_EQ(s.stabilisation.mode, StabilisationMode::Stabilised);
    EXPECT_DOUBLE_EQ(s.stabilisation.bulk_viscosity, 0.05);
    EXPECT_DOUBLE_EQ(s.stabilisation.density_diffusion, 0.1);
    EXPECT_EQ(s.stabilisation.density_reinit_interval, 0);
    EXPECT_DOUBLE_EQ(s.stabilisation.shifting, 1.0);
    EXPECT_DOUBLE_EQ(s.time.end_time, 1.0);
    EXPECT_DOUBLE_EQ(s.time.cfl, 0.25);
    EXPECT_DOUBLE_EQ(s.time.viscous_cfl, 0.125);
    EXPECT_DOUBLE_EQ(s.time.force_cfl, 0.25);
    EXPECT_DOUBLE_EQ(s.time.max_dt, 1.0);
    EXPECT_DOUBLE_EQ(s.time.min_dt, 0.0);
    EXPECT_EQ(s.output.directory, "out");
    EXPECT_DOUBLE_EQ(s.output.interval, 0.05);
    EXPECT_EQ(s.output.formats, d.output.formats);
    EXPECT_EQ(s.output.fields, d.output.fields);
    EXPECT_DOUBLE_EQ(s.output.csv_interval, 0.0);
    EXPECT_TRUE(s.output.write_walls);
    EXPECT_TRUE(s.point_probes.empty());
    EXPECT_TRUE(s.line_probes.empty());
    EXPECT_DOUBLE_EQ(s.max_memory_gib, 16.0);
}

TEST(CaseReader, ThreeDimensionalCase) {
    const CaseSpec s = read_case_file(data_dir / "cases_good" / "tank_3d.toml");
    EXPECT_EQ(s.dimension, 3);
    EXPECT_EQ(s.kernel, KernelType::CubicSpline);
    EXPECT_EQ(s.gravity, (V3{0, 0, -9.81}));
    ASSERT_EQ(s.fluids.size(), 1u);
    EXPECT_EQ(s.fluids[0].initial_velocity, (V3{0, 0, -0.5}));
    EXPECT_EQ(s.fluids[0].regions[0].box_max, (V3{1, 1, 0.5}));
    EXPECT_EQ(s.walls.tank_sides.size(), 6u);
    EXPECT_EQ(s.domain.periodic, (std::array<bool, 3>{true, false, true}));
    EXPECT_EQ(s.line_probes[0].end, (V3{0.5, 0.5, 1}));
}

TEST(CaseReader, DerivedEquationOfState) {
    const CaseSpec a = parse_case(minimal_case, "a.toml", {"fluid[0].gamma=7"});
    EXPECT_DOUBLE_EQ(a.fluids[0].eos.sound_speed, 10.0);
    EXPECT_DOUBLE_EQ(a.fluids[0].eos.bulk_modulus, 1000.0 * 100.0 / 7.0);
    const CaseSpec d = parse_case(minimal_case, "d.toml"); // default gamma = 7
    EXPECT_DOUBLE_EQ(d.fluids[0].eos.bulk_modulus, 1000.0 * 100.0 / 7.0);
    const CaseSpec g = parse_case(minimal_case, "g.toml", {"fluid[0].gamma=1"});
    EXPECT_DOUBLE_EQ(g.fluids[0].eos.bulk_modulus, 1000.0 * 100.0);
}

TEST(CaseReader, DerivedSoundSpeedFromBulkModulus) {
    std::string text = minimal_case;
    text.replace(text.find("sound_speed = 10"), 16, "bulk_modulus = 2.2e5\ngamma = 7.15");
    const CaseSpec s = parse_case(text, "b.toml");
    EXPECT_DOUBLE_EQ(s.fluids[0].eos.bulk_modulus, 2.2e5);
    EXPECT_DOUBLE_EQ(s.fluids[0].eos.sound_speed, std::sqrt(7.15 * 2.2e5 / 1000.0));
}

// ---- overrides ----

TEST(CaseOverrides, ChangeValues) {
    const fs::path file = data_dir / "cases_good" / "complete_2d.toml";
    const CaseSpec s = read_case_file(
        file, {"particles.spacing=0.005", "fluid[1].viscosity=0.5", "fluid.0.density = 998",
               "case.description=a bare string, not TOML", "particles.kernel=cubic_spline",
               "physics.gravity=[0, -10]", "physics.gravity[0]=0.25", "walls.sides=[\"left\"]",
               "time.end=3", "output.walls=true"});
    EXPECT_DOUBLE_EQ(s.spacing, 0.005);
    EXPECT_DOUBLE_EQ(s.fluids[1].viscosity, 0.5);
    EXPECT_DOUBLE_EQ(s.fluids[0].viscosity, 1e-3);
    EXPECT_DOUBLE_EQ(s.fluids[0].density, 998);
    EXPECT_DOUBLE_EQ(s.fluids[0].eos.bulk_modulus, 998 * 20.0 * 20.0 / 7); // derived after --set
    EXPECT_EQ(s.description, "a bare string, not TOML");
    EXPECT_EQ(s.kernel, KernelType::CubicSpline);
    EXPECT_EQ(s.gravity, (V3{0.25, -10, 0}));
    EXPECT_EQ(s.walls.tank_sides, (std::vector<std::string>{"left"}));
    EXPECT_DOUBLE_EQ(s.time.end_time, 3);
    EXPECT_TRUE(s.output.write_walls);
}

TEST(CaseOverrides, CreateKeysAndTables) {
    const CaseSpec s =
        parse_case(minimal_case, "m.toml",
                   {"output.csv_interval=0.01", "limits.max_memory_gib=2",
                    "fluid[0].viscosity=1e-3", "walls.tank.min=[0, 0]", "walls.tank.max=[2, 1]"});
    EXPECT_DOUBLE_EQ(s.output.csv_interval, 0.01);
    EXPECT_DOUBLE_EQ(s.max_memory_gib, 2);
    EXPECT_DOUBLE_EQ(s.fluids[0].viscosity, 1e-3);
    ASSERT_TRUE(s.walls.tank.has_value());
    EXPECT_EQ(s.walls.tank->box_max, (V3{2, 1, 0}));
}

TEST(CaseOverrides, ProblemsAreReportedAsSet) {
    const CaseError e = error_of([] {
        parse_case(minimal_case, "m.toml", {"particles.spacng=0.01", "time.end=\"soon\""});
    });
    ASSERT_EQ(e.diagnostics().size(), 2u);
    EXPECT_EQ(e.diagnostics()[0].str(), "--set particles.spacng=0.01: unknown key; did you mean "
                                        "'spacing'?");
    EXPECT_EQ(e.diagnostics()[1].str(), "--set time.end=\"soon\": expected a number, got string");
    EXPECT_TRUE(e.diagnostics()[0].from_override);

    // A table created by --set is reported as coming from it, too.
    const CaseError u = error_of([] { parse_case(minimal_case, "m.toml", {"solver.x=1"}); });
    ASSERT_EQ(u.diagnostics().size(), 1u);
    EXPECT_TRUE(u.diagnostics()[0].from_override);
    EXPECT_NE(std::string(u.what()).find("solver"), std::string::npos);

    // A number too big for a double is out of range, not a string.
    const CaseError h =
        error_of([] { parse_case(minimal_case, "m.toml", {"particles.spacing=1e400"}); });
    EXPECT_EQ(std::string(h.what()), "--set particles.spacing=inf: out of range: must be > 0 "
                                     "(and finite)");
}

TEST(CaseOverrides, MalformedOverridesAllReported) {
    const CaseError e = error_of([] {
        parse_case(minimal_case, "m.toml",
                   {"nothing", "=1", "a..b=1", "fluid[x].name=a", "fluid[1].name=b",
                    "case.name.first=x", "fluid.name=y", "case[0]=1"});
    });
    const auto& d = e.diagnostics();
    ASSERT_EQ(d.size(), 8u) << e.what();
    EXPECT_NE(d[0].str().find("--set nothing: expected KEY=VALUE"), std::string::npos);
    EXPECT_NE(d[1].str().find("empty key"), std::string::npos);
    EXPECT_NE(d[2].str().find("malformed key 'a..b'"), std::string::npos);
    EXPECT_NE(d[3].str().find("'x' is not an element number"), std::string::npos);
    EXPECT_NE(d[4].str().find("element 1 is out of range: fluid has 1 element"), std::string::npos);
    EXPECT_NE(d[5].str().find("case.name is a string, not a table"), std::string::npos);
    EXPECT_NE(d[6].str().find("fluid is an array; address an element as fluid[N]"),
              std::string::npos);
    EXPECT_NE(d[7].str().find("case is not an array"), std::string::npos);
}

// ---- odd input must give a CaseError, never a crash ----

TEST(CaseReaderRobustness, MissingFileAndDirectory) {
    const CaseError m = error_of([] { read_case_file(data_dir / "no_such_case.toml"); });
    EXPECT_NE(std::string(m.what()).find("no_such_case.toml: cannot read case file: no such file"),
              std::string::npos);
    const CaseError d = error_of([] { read_case_file(data_dir); });
    EXPECT_NE(std::string(d.what()).find("it is a directory"), std::string::npos);
}

TEST(CaseReaderRobustness, EmptyText) {
    const CaseError e = error_of([] { parse_case("", "empty.toml"); });
    EXPECT_EQ(e.diagnostics().size(), 4u) << e.what();
}

TEST(CaseReaderRobustness, BinaryGarbage) {
    std::string junk;
    for (int i = 0; i < 4096; ++i)
        junk += static_cast<char>((i * 7919 + 13) % 256);
    const CaseError e = error_of([&] { parse_case(junk, "junk.toml"); });
    EXPECT_NE(std::string(e.what()).find("TOML syntax error"), std::string::npos);
    const std::string nul("[case]\nname = \"a\0b\"\n", 20);
    error_of([&] { parse_case(nul, "nul.toml"); });
}

TEST(CaseReaderRobustness, NonAsciiOutsideStringsIsASyntaxErrorNotUndefinedBehaviour) {
    // toml++ 3.3.0 reaches TOML_UNREACHABLE when it asks whether such a character is whitespace
    // (found by scripts/fuzz-case-reader); the reader refuses the text before toml++ sees it.
    const std::string base = minimal_case;
    const std::vector<std::pair<std::string, int>> bad_texts{
        {"[[fluid\xC3\xA9]]\n", 15},
        {"x\xD2\x8D = 1\n", 15},
        {"x = 1\xC2\xA7\n", 15},
        {"\xEF\xAC\xA6 = 1\n", 15},
        {"s = \"\"\"\\\xC2\xA7\"\"\"\n", 15},
        {"s = \"\"\"\\\n  \xC2\xA7\"\"\"\n", 16}};
    for (const auto& [bad, line] : bad_texts) {
        SCOPED_TRACE(bad);
        const CaseError e = error_of([&] { parse_case(base + bad, "u.toml"); });
        EXPECT_NE(
            std::string(e.what()).find("u.toml:" + std::to_string(line) + ": TOML syntax error:"),
            std::string::npos)
            << e.what();
    }
    const CaseError e = error_of([&] { parse_case(base + "naïve = 1\n", "u.toml"); });
    EXPECT_EQ(std::string(e.what()),
              "u.toml:15: TOML syntax error: the character U+00EF '\xC3\xAF' outside a string or "
              "comment (TOML allows characters beyond ASCII only in quotes and after #)");
    // Beyond ASCII in strings, quoted keys and comments is fine, as is a byte-order mark.
    const CaseSpec s =
        parse_case("\xEF\xBB\xBF# \xCF\x81 in kg/m\xC2\xB3\n" + base +
                       "[output]\ndirectory = '\xC2\xA7 \xEF\xAC\xA6'\n",
                   "u.toml", {"case.description=caf\xC3\xA9 \xC2\xA7"});
    EXPECT_EQ(s.description, "caf\xC3\xA9 \xC2\xA7");
    // ...but not in a name, which becomes part of file and column names (mlsph/io/names.hpp).
    const CaseError n = error_of([&] { parse_case(base, "u.toml", {"case.name=\"\xC2\xA7\""}); });
    EXPECT_EQ(std::string(n.what()),
              "--set case.name=\"\xC2\xA7\": a non-ASCII character is not allowed: a name is one "
              "or more letters, digits, '_', '-' or '.' (it becomes part of file and column names)");
    EXPECT_EQ(s.output.directory, "\xC2\xA7 \xEF\xAC\xA6");
    const CaseSpec m =
        parse_case(base + "[output]\ndirectory = \"\"\"\\\n  a\xC2\xA7\\\"\"\"\"\"\n", "u.toml");
    EXPECT_EQ(m.output.directory, "a\xC2\xA7\"\"");
}

TEST(CaseReaderRobustness, DeeplyNestedArrays) {
    for (int depth : {10, 250, 300, 5000}) {
        std::string text = std::string(minimal_case) +
                           "[physics]\ngravity = " + std::string(depth, '[') + "1" +
                           std::string(depth, ']') + "\n";
        const CaseError e = error_of([&] { parse_case(text, "deep.toml"); });
        EXPECT_NE(std::string(e.what()).find("deep.toml:16:"), std::string::npos) << e.what();
    }
    const CaseError o = error_of([&] {
        parse_case(minimal_case, "deep.toml",
                   {"physics.gravity=" + std::string(300, '[') + std::string(300, ']')});
    });
    EXPECT_NE(std::string(o.what()).find("--set physics.gravity="), std::string::npos);
}

TEST(CaseReaderRobustness, HugeNanAndNegativeZero) {
    std::string text = minimal_case;
    text.replace(text.find("spacing = 0.02"), 14, "spacing = 1e400");
    EXPECT_NE(
        std::string(error_of([&] { parse_case(text, "h.toml"); }).what()).find("out of range"),
        std::string::npos);

    for (const char* v : {"inf", "-inf", "+inf", "nan", "-nan", "-0.0", "0", "-1e-300"}) {
        std::string t = minimal_case;
        t.replace(t.find("spacing = 0.02"), 14, std::string("spacing = ") + v);
        const CaseError e = error_of([&] { parse_case(t, "v.toml"); });
        EXPECT_NE(std::string(e.what()).find("v.toml:6: particles.spacing"), std::string::npos)
            << v << ": " << e.what();
    }
    // -0.0 is a valid non-negative value and is stored as +0.
    const CaseSpec s = parse_case(minimal_case, "z.toml", {"fluid[0].viscosity=-0.0"});
    EXPECT_EQ(s.fluids[0].viscosity, 0.0);
    EXPECT_FALSE(std::signbit(s.fluids[0].viscosity));
    // Integers are accepted for floats; the extreme ones too.
    const CaseSpec big =
        parse_case(minimal_case, "z.toml", {"limits.max_memory_gib=9223372036854775807"});
    EXPECT_GT(big.max_memory_gib, 9e18);
    error_of([&] { parse_case(minimal_case, "z.toml", {"case.dimension=-9223372036854775808"}); });
    // A derived value that overflows is reported.
    const CaseError ov =
        error_of([&] { parse_case(minimal_case, "z.toml", {"fluid[0].sound_speed=1e200"}); });
    EXPECT_NE(std::string(ov.what()).find("derived bulk_modulus"), std::string::npos);
}

// ---- the table of bad files ----

namespace {

struct BadCase {
    fs::path file;
    std::vector<std::pair<std::string, int>> expects; ///< (substring, line or 0)
    std::vector<std::string> overrides;
    int count = -1;
};

std::vector<BadCase> load_bad_cases() {
    std::vector<BadCase> cases;
    const fs::path dir = data_dir / "cases_bad";
    if (!fs::is_directory(dir))
        return cases;
    for (const auto& entry : fs::directory_iterator(dir)) {
        if (entry.path().extension() != ".toml")
            continue;
        BadCase c;
        c.file = entry.path();
        std::ifstream in(c.file);
        std::string line;
        while (std::getline(in, line) && line.starts_with("# ")) {
            auto value = [&](std::string_view tag) { return line.substr(tag.size()); };
            if (line.starts_with("# expect: "))
                c.expects.emplace_back(value("# expect: "), 0);
            else if (line.starts_with("# line: ") && !c.expects.empty())
                c.expects.back().second = std::stoi(value("# line: "));
            else if (line.starts_with("# set: "))
                c.overrides.push_back(value("# set: "));
            else if (line.starts_with("# count: "))
                c.count = std::stoi(value("# count: "));
        }
        cases.push_back(std::move(c));
    }
    std::sort(cases.begin(), cases.end(),
              [](const BadCase& a, const BadCase& b) { return a.file < b.file; });
    return cases;
}

class BadCaseFile : public ::testing::TestWithParam<BadCase> {};

} // namespace

TEST(BadCaseFiles, EnoughOfThem) {
    EXPECT_GE(load_bad_cases().size(), 15u);
}

TEST_P(BadCaseFile, ReportsTheExpectedProblem) {
    const BadCase& c = GetParam();
    std::ifstream in(c.file);
    std::string first;
    std::getline(in, first);
    ASSERT_TRUE(first.starts_with("# expect: ")) << c.file << " must start with '# expect: '";
    ASSERT_FALSE(c.expects.empty());
    const CaseError e = error_of([&] { read_case_file(c.file, c.overrides); });
    const std::string what = e.what();
    for (const auto& [sub, line] : c.expects) {
        const auto& d = e.diagnostics();
        const auto hit = std::find_if(d.begin(), d.end(), [&](const Diagnostic& x) {
            const std::string s = x.str();
            return s.find(sub) != std::string::npos &&
                   (line == 0 || (x.line == line && s.starts_with(c.file.string() + ":" +
                                                                  std::to_string(line) + ":")));
        });
        EXPECT_NE(hit, d.end()) << "expected '" << sub << "'"
                                << (line ? " at line " + std::to_string(line) : std::string())
                                << "\ngot:\n"
                                << what;
    }
    if (c.count >= 0)
        EXPECT_EQ(e.diagnostics().size(), static_cast<std::size_t>(c.count)) << what;
}

INSTANTIATE_TEST_SUITE_P(CasesBad, BadCaseFile, ::testing::ValuesIn(load_bad_cases()),
                         [](const ::testing::TestParamInfo<BadCase>& info) {
                             std::string n = info.param.file.stem().string();
                             for (char& ch : n)
                                 if (!std::isalnum(static_cast<unsigned char>(ch)))
                                     ch = '_';
                             return n;
                         });

TEST(CaseReader, ThePlainKernelBaselineIsADerivativeChoice) {
    const CaseSpec s = parse_case(minimal_case, "k.toml", {"particles.mls_derivative=\"kernel\""});
    EXPECT_EQ(s.mls_derivative, MlsDerivative::Kernel);
    EXPECT_THROW(parse_case(minimal_case, "x.toml", {"particles.mls_derivative=\"sph\""}),
                 CaseError);
}

// A case with no [stabilisation] table gets the default scheme (docs/formulation.md,
// "Stabilisation: the default"), and the plain-kernel baseline the same one, so that the two
// compare like for like.
TEST(CaseReader, NoStabilisationTableGivesTheDefaultSchemeForBothShapeFunctions) {
    for (const char* derivative : {"\"full\"", "\"kernel\""}) {
        SCOPED_TRACE(derivative);
        const CaseSpec s = parse_case(minimal_case, "k.toml",
                                      {std::string("particles.mls_derivative=") + derivative});
        const SolverSettings st = solver_settings(s);
        EXPECT_DOUBLE_EQ(st.shifting, 1.0);
        EXPECT_DOUBLE_EQ(st.artificial_viscosity, 0.05);
        EXPECT_DOUBLE_EQ(st.bulk_viscosity, 0.05);
        EXPECT_DOUBLE_EQ(st.density_diffusion, 0.1);
        EXPECT_TRUE(st.clip_tension);
    }
}

// Tank sides by axis: -x / +x / -y / +y (and -z / +z in 3D) are the words left / right / bottom /
// top (back / front), and read as them.
TEST(CaseReader, TankSidesByAxisReadAsTheirWords) {
    const CaseSpec s =
        parse_case(minimal_case, "k.toml", {"walls.sides=[\"-x\", \"+x\", \"-y\", \"top\"]"});
    EXPECT_EQ(s.walls.tank_sides, (std::vector<std::string>{"left", "right", "bottom", "top"}));
    EXPECT_THROW(parse_case(minimal_case, "k.toml", {"walls.sides=[\"+z\"]"}), CaseError);
}
