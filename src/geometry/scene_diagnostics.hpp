#pragma once
// The scene builder's messages: a CaseError naming the file, line and key of the offending
// region or key, and how points and numbers are written in them.
#include "mlsph/case/case_error.hpp"
#include "mlsph/case/case_spec.hpp"
#include "mlsph/core/types.hpp"

#include <fmt/format.h>

#include <string>

namespace mlsph::scene_detail {

[[noreturn]] inline void fail(const SourceRef& where, std::string value, std::string message) {
    Diagnostic d = make_diagnostic(where, std::move(message));
    d.value = std::move(value);
    throw CaseError(std::move(d));
}

[[noreturn]] inline void fail_key(const CaseSpec& spec, std::string key, std::string value,
                                  std::string message) {
    SourceRef where;
    where.file = spec.source_file;
    where.key = std::move(key);
    fail(where, std::move(value), std::move(message));
}

inline std::string num(double v) {
    return fmt::format("{:.6g}", v);
}

template <int Dim>
std::string point_str(const Vec<Dim>& x) {
    std::string s = "(";
    for (int k = 0; k < Dim; ++k) {
        if (k > 0)
            s += ", ";
        s += num(x[k]);
    }
    return s + ")";
}

inline const char* axis_name(int k) {
    return k == 0 ? "x" : k == 1 ? "y" : "z";
}

/// A key for messages: the region's dotted key, or a fallback when the reader left it empty.
inline std::string key_of(const SourceRef& where, const std::string& fallback) {
    return where.key.empty() ? fallback : where.key;
}

} // namespace mlsph::scene_detail
