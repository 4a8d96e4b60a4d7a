// Replays through the fuzz harness every input that once broke it (tests/data/fuzz_regressions/),
// and the seed corpus, so that the normal suite (including the asan preset) keeps the fuzzer's
// contract: accepted, or a CaseError naming the file; never another exception, a crash or a hang.
#include "fuzz/case_reader_harness.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using mlsph::fuzz::Outcome;

namespace {

const fs::path source_dir = MLSPH_SOURCE_DIR;

std::vector<fs::path> inputs_in(const fs::path& dir) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.is_regular_file() && e.path().extension() != ".md")
            files.push_back(e.path());
    std::sort(files.begin(), files.end());
    return files;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

} // namespace

TEST(FuzzRegressions, EveryInputIsAcceptedOrACaseError) {
    const auto files = inputs_in(source_dir / "tests" / "data" / "fuzz_regressions");
    for (const auto& f : files) {
        SCOPED_TRACE(f.string());
        EXPECT_NO_THROW(mlsph::fuzz::run_case_reader_input(slurp(f)));
    }
}

TEST(FuzzHarness, ShippedCasesBuildTheirScenesOrHitTheMemoryCap) {
    // The shipped cases are valid: the reader accepts them, and the scene is built unless it is
    // larger than the harness's memory cap (then the builder's own check refuses it).
    for (const auto& f : inputs_in(source_dir / "cases")) {
        SCOPED_TRACE(f.string());
        Outcome o = Outcome::Rejected;
        ASSERT_NO_THROW(o = mlsph::fuzz::run_case_reader_input(slurp(f)));
        EXPECT_NE(o, Outcome::Rejected);
    }
}

TEST(FuzzHarness, BadCasesAreRejectedNamingTheFile) {
    // cases_bad/ is refused by the reader (with "# set:" lines applied as overrides, as the CLI
    // test does); cases_bad_scene/ passes the reader and is refused later (by the scene builder
    // or by run_case, which the harness does not run).
    for (const char* dir : {"cases_bad", "cases_bad_scene"}) {
        for (const auto& f : inputs_in(source_dir / "tests" / "data" / dir)) {
            SCOPED_TRACE(f.string());
            Outcome o = Outcome::SceneBuilt;
            ASSERT_NO_THROW(o = mlsph::fuzz::run_case_reader_input(slurp(f)));
            if (std::string(dir) == "cases_bad")
                EXPECT_EQ(o, Outcome::Rejected);
            else
                EXPECT_NE(o, Outcome::Rejected);
        }
    }
}

TEST(FuzzHarness, OverrideLinesAreComments) {
    EXPECT_EQ(mlsph::fuzz::overrides_in("# set: a=1\nx = 2\n# set: b.c=[1,2]"),
              (std::vector<std::string>{"a=1", "b.c=[1,2]"}));
    EXPECT_TRUE(mlsph::fuzz::overrides_in("#set: a=1\n x # set: b=2").empty());
}

TEST(FuzzHarness, ADiagnosticWithoutTheFileBreaksTheContract) {
    mlsph::Diagnostic d;
    d.message = "no file";
    EXPECT_THROW(mlsph::fuzz::check_case_error(mlsph::CaseError(d)), std::logic_error);
    d.file = std::string(mlsph::fuzz::source_name);
    EXPECT_NO_THROW(mlsph::fuzz::check_case_error(mlsph::CaseError(d)));
}
