#pragma once
// Diagnostics for bad input (case files, --set overrides, and later geometry checks by the scene
// builder). One Diagnostic names one problem at one place; a CaseError carries all the problems
// found, so that a user can fix a case file in one pass.
#include <stdexcept>
#include <string>
#include <vector>

namespace mlsph {

struct SourceRef;

/// One problem in the input. str() gives one line:
///   FILE:LINE: KEY = VALUE: MESSAGE
/// with ":LINE" left out when line is 0, " = VALUE" when value is empty, "KEY..." when key is
/// empty and "FILE:" when file is empty. A problem with a value given by --set (from_override) is
/// reported as
///   --set KEY=VALUE: MESSAGE
struct Diagnostic {
    std::string file;    ///< case file as given (or the source name given to parse_case)
    int line = 0;        ///< 1-based line in file; 0 = unknown / not applicable
    std::string key;     ///< dotted path, e.g. "fluid[1].region[0].box.max"
    std::string value;   ///< the offending value as TOML text (may be shortened); may be empty
    std::string message; ///< what is wrong, and how to fix it where that is known
    bool from_override = false; ///< the value came from a --set KEY=VALUE option

    std::string str() const;
};

/// A diagnostic at a place remembered in a CaseSpec (e.g. RegionSpec::where).
Diagnostic make_diagnostic(const SourceRef& where, std::string message);

/// Thrown for any bad input. what() is the diagnostics' str(), one per line.
class CaseError : public std::runtime_error {
public:
    explicit CaseError(std::vector<Diagnostic> diagnostics);
    explicit CaseError(Diagnostic diagnostic);

    const std::vector<Diagnostic>& diagnostics() const noexcept { return diagnostics_; }

private:
    std::vector<Diagnostic> diagnostics_;
};

} // namespace mlsph
