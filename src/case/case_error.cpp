// Diagnostic formatting and CaseError.
#include "mlsph/case/case_error.hpp"
#include "mlsph/case/case_spec.hpp"

#include <utility>

namespace mlsph {

std::string Diagnostic::str() const {
    std::string s;
    if (from_override) {
        s.append("--set ").append(key).append("=").append(value);
    } else {
        s = file;
        if (!file.empty() && line > 0)
            s.append(":").append(std::to_string(line));
        if (!key.empty()) {
            if (!s.empty())
                s.append(": ");
            s.append(key);
            if (!value.empty())
                s.append(" = ").append(value);
        }
    }
    if (!message.empty()) {
        if (!s.empty())
            s.append(": ");
        s.append(message);
    }
    return s;
}

Diagnostic make_diagnostic(const SourceRef& where, std::string message) {
    Diagnostic d;
    d.file = where.file;
    d.line = where.line;
    d.key = where.key;
    d.message = std::move(message);
    return d;
}

namespace {
std::string join(const std::vector<Diagnostic>& diagnostics) {
    std::string s;
    for (const auto& d : diagnostics) {
        if (!s.empty())
            s += '\n';
        s += d.str();
    }
    return s.empty() ? std::string("invalid case") : s;
}
} // namespace

CaseError::CaseError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(join(diagnostics)), diagnostics_(std::move(diagnostics)) {}

CaseError::CaseError(Diagnostic diagnostic)
    : CaseError(std::vector<Diagnostic>{std::move(diagnostic)}) {}

} // namespace mlsph
