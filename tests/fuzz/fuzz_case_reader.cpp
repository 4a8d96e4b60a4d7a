// libFuzzer target: arbitrary bytes as a case file (lines "# set: K=V" are --set overrides),
// through the reader, the validator and the scene builder. See tests/fuzz/case_reader_harness.hpp
// for the contract and scripts/fuzz-case-reader for how it is built and run.
#include "case_reader_harness.hpp"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // Any exception but CaseError escapes: libFuzzer then reports it as a crash (std::terminate).
    mlsph::fuzz::run_case_reader_input(std::string_view(reinterpret_cast<const char*>(data), size));
    return 0;
}
