#pragma once
// Reading and validating case files (TOML, see docs/case-files.md). All checks that need no
// geometry are done here, before any work, and all problems are reported together in one
// CaseError.
#include "mlsph/case/case_error.hpp"
#include "mlsph/case/case_spec.hpp"

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace mlsph {

/// Reads, overrides and validates a case file. `overrides` are the command line's
/// `--set key.path=value` arguments without the "--set" (e.g. "fluid[1].viscosity=1e-3"); the
/// value is parsed as a TOML value, or taken as a bare string when it is not one, and put into
/// the file's table at the dotted path (creating tables on the way) before validation. Elements of
/// arrays are addressed as `fluid.1.viscosity` or `fluid[1].viscosity` (0-based).
/// Throws CaseError for an unreadable file, a TOML syntax error, a malformed override, or any
/// number of validation problems.
CaseSpec read_case_file(const std::filesystem::path& file,
                        const std::vector<std::string>& overrides = {});

/// As read_case_file, for a case given as text; `source_name` names it in diagnostics and in the
/// SourceRefs of the result.
CaseSpec parse_case(std::string_view text, std::string_view source_name,
                    const std::vector<std::string>& overrides = {});

} // namespace mlsph
