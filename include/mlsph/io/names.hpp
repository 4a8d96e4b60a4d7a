#pragma once
// The one rule for a name that becomes part of a file name, a CSV column, an HDF5 dataset or an
// XML attribute: the case name, fluid names, probe names and output field names. The case reader
// checks it (exit 2 at read time) and the writers check it again before they write.
#include <string_view>

namespace mlsph {

/// What valid_name() accepts, for messages.
inline constexpr std::string_view name_rule =
    "a name is one or more letters, digits, '_', '-' or '.' (it becomes part of file and column "
    "names)";

/// True when name is non-empty and every character is an ASCII letter or digit, '_', '-' or '.'.
/// No quotes, commas, spaces, slashes or control characters: the strictest of what the CSV
/// header, the VTK/XDMF XML attributes, the HDF5 dataset paths and file names take.
constexpr bool valid_name(std::string_view name) noexcept {
    if (name.empty())
        return false;
    for (const char c : name) {
        const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                        c == '_' || c == '-' || c == '.';
        if (!ok)
            return false;
    }
    return true;
}

} // namespace mlsph
