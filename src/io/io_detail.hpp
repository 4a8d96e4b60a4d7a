#pragma once
// Helpers shared by the writers in src/io (private to the library).
#include <filesystem>
#include <string>
#include <string_view>

namespace mlsph::io_detail {

/// Creates `dir` (and parents) if needed and checks that a file can be created in it;
/// std::runtime_error naming the path otherwise.
void prepare_directory(const std::filesystem::path& dir);

/// A unique temporary name in the directory of `final_path` (hidden, ends in ".tmp").
std::filesystem::path temp_name(const std::filesystem::path& final_path);

/// Writes `bytes` to a temporary file next to `final_path`, flushes it to disk, and renames it to
/// `final_path`. std::runtime_error naming the path on any failure (the temporary is removed).
void write_atomically(const std::filesystem::path& final_path, std::string_view bytes);

/// Renames `tmp` to `final_path`; on failure removes `tmp` and throws std::runtime_error.
void commit_rename(const std::filesystem::path& tmp, const std::filesystem::path& final_path);

/// Shortest decimal form that reads back to the same double (locale independent).
std::string format_double(double v);

/// Parses a whole string as a double (locale independent); std::runtime_error naming `what`.
double parse_double(std::string_view s, const std::string& what);

/// basename_NNNNNN (six digits, more if needed).
std::string frame_stem(const std::string& basename, std::size_t index);

/// Checks that a basename is usable in file names and XML attributes.
void check_basename(const std::string& basename, const char* who);

/// Escapes &, <, >, " for an XML attribute value.
std::string xml_escape(std::string_view s);

/// s as a JSON string literal, quotes included: '"' and '\\' escaped, control characters as
/// \n, \t, \r, \b, \f or \u00XX, and each byte that is not part of valid UTF-8 as \ufffd (so that
/// any byte string, a path for instance, gives valid JSON).
std::string json_string(std::string_view s);

} // namespace mlsph::io_detail
