#pragma once
// The case-reader fuzz harness, shared by the libFuzzer target (tests/fuzz/fuzz_case_reader.cpp)
// and by the unit test that replays every input that once crashed it
// (tests/unit/test_fuzz_regressions.cpp), so that a regression input is checked exactly as the
// fuzzer checked it.
//
// The contract under test is the one mlsph-run relies on for exit code 2: whatever the bytes,
// reading, overriding, validating and building the scene either succeeds or throws CaseError
// whose every line names the case file (or the --set option). Anything else escaping (a
// std::exception of another type, a CGAL assertion) is a bug, and so is a crash or a hang.
#include "mlsph/case/case_error.hpp"
#include "mlsph/case/case_reader.hpp"
#include "mlsph/geometry/scene.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace mlsph::fuzz {

/// The source name the harness gives parse_case; every diagnostic must name it.
inline constexpr std::string_view source_name = "fuzz.toml";

/// A scene may hold at most this much (estimated) memory: about 2e4 particles, so that one input
/// costs milliseconds and the fuzzer explores instead of allocating. The cap goes through the
/// case's own max_memory_gib, i.e. through the same check that refuses a too-large case for a
/// user, so an input that slips past that check is still found.
inline constexpr double scene_memory_cap_gib = 0.02;

/// Lines "# set: KEY=VALUE" of the input are --set overrides (the convention of
/// tests/data/cases_bad/); to TOML they are comments, so mutations reach both.
inline std::vector<std::string> overrides_in(std::string_view text) {
    std::vector<std::string> out;
    constexpr std::string_view tag = "# set: ";
    std::size_t pos = 0;
    while (pos < text.size()) {
        std::size_t end = text.find('\n', pos);
        if (end == std::string_view::npos)
            end = text.size();
        const std::string_view line = text.substr(pos, end - pos);
        if (line.starts_with(tag))
            out.emplace_back(line.substr(tag.size()));
        pos = end + 1;
    }
    return out;
}

/// What one input did (for the unit test's expectations and the fuzzer's statistics).
enum class Outcome { Accepted, SceneBuilt, Rejected };

/// Throws std::logic_error when a CaseError breaks the diagnostics contract of
/// docs/case-files.md: an empty message, or a line that does not say where the problem is.
inline void check_case_error(const CaseError& e) {
    const std::string what = e.what();
    if (what.empty())
        throw std::logic_error("CaseError with an empty message");
    if (e.diagnostics().empty())
        throw std::logic_error("CaseError without diagnostics: " + what);
    for (const Diagnostic& d : e.diagnostics()) {
        const std::string line = d.str();
        const bool names_source =
            d.from_override ? line.starts_with("--set ") : line.starts_with(source_name);
        if (!names_source)
            throw std::logic_error("diagnostic names neither the file nor the --set option: " +
                                   line);
    }
}

/// Runs one input. Returns the outcome; throws std::logic_error for a contract violation; lets
/// any unexpected exception escape.
inline Outcome run_case_reader_input(std::string_view text) {
    const std::vector<std::string> overrides = overrides_in(text);
    CaseSpec spec;
    try {
        spec = parse_case(text, source_name, overrides);
    } catch (const CaseError& e) {
        check_case_error(e);
        return Outcome::Rejected;
    }
    spec.max_memory_gib = std::min(spec.max_memory_gib, scene_memory_cap_gib);
    try {
        if (spec.dimension == 2) {
            estimate_scene<2>(spec);
            build_scene<2>(spec);
        } else if (spec.dimension == 3) {
            estimate_scene<3>(spec);
            build_scene<3>(spec);
        } else {
            throw std::logic_error("the reader accepted dimension " +
                                   std::to_string(spec.dimension));
        }
    } catch (const CaseError& e) {
        check_case_error(e);
        return Outcome::Accepted;
    }
    return Outcome::SceneBuilt;
}

} // namespace mlsph::fuzz
