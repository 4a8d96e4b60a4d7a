// Case files: TOML text -> (overrides) -> validation -> CaseSpec. Every problem found is collected
// as a Diagnostic and all are thrown together in one CaseError; nothing is computed from a case
// with a problem. The keys are declared once in case_keys.cpp (docs/case-files.md's key tables
// are generated from them); the parts of the reader are listed in case/reader_detail.hpp.
#include "mlsph/case/case_reader.hpp"

#include "case/reader_detail.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <system_error>
#include <utility>

namespace mlsph {
namespace {

namespace fs = std::filesystem;
using reading::Ctx;

constexpr std::uintmax_t max_file_bytes = 64u << 20;

std::string read_file_text(const fs::path& file) {
    const std::string name = file.string();
    auto fail = [&](std::string message) {
        Diagnostic d;
        d.file = name;
        d.message = std::move(message);
        return CaseError(std::move(d));
    };
    std::error_code ec;
    const fs::file_status st = fs::status(file, ec);
    if (ec || !fs::exists(st))
        throw fail("cannot read case file: no such file");
    if (fs::is_directory(st))
        throw fail("cannot read case file: it is a directory");
    if (fs::is_regular_file(st)) {
        const auto size = fs::file_size(file, ec);
        if (!ec && size > max_file_bytes)
            throw fail(fmt::format("cannot read case file: it is too large ({} bytes; a case file "
                                   "is text of at most {} bytes)",
                                   size, max_file_bytes));
    }
    std::ifstream in(file, std::ios::binary);
    if (!in)
        throw fail(fmt::format("cannot read case file: {}", std::strerror(errno)));
    std::string text;
    char buf[65536];
    while (in.read(buf, sizeof buf) || in.gcount() > 0) {
        text.append(buf, static_cast<std::size_t>(in.gcount()));
        if (text.size() > max_file_bytes)
            throw fail("cannot read case file: it is too large");
    }
    if (in.bad())
        throw fail("cannot read case file: read error");
    return text;
}

} // namespace

CaseSpec parse_case(std::string_view text, std::string_view source_name,
                    const std::vector<std::string>& overrides) {
    Ctx c;
    c.file = std::string(source_name);
    toml::table root;
    if (const auto bad = reading::unsafe_for_toml(text)) {
        Diagnostic d;
        d.file = c.file;
        d.line =
            1 + static_cast<int>(std::count(
                    text.begin(), text.begin() + static_cast<std::ptrdiff_t>(bad->offset), '\n'));
        d.message = "TOML syntax error: " + bad->message;
        throw CaseError(std::move(d));
    }
    try {
        root = toml::parse(text, source_name);
    } catch (const toml::parse_error& e) {
        Diagnostic d;
        d.file = c.file;
        d.line = static_cast<int>(e.source().begin.line);
        std::string desc(e.description());
        if (desc.find("floating-point") != std::string::npos &&
            desc.find("could not be interpreted") != std::string::npos)
            desc += " (out of range: a number must be finite, at most about 1.8e308 in magnitude)";
        d.message = "TOML syntax error: " + desc;
        throw CaseError(std::move(d));
    }
    for (const auto& o : overrides)
        reading::apply_override(c, root, o);
    if (!c.diags.empty())
        throw CaseError(std::move(c.diags));
    CaseSpec spec = reading::validate(c, root);
    if (!c.diags.empty()) {
        // In file order; problems without a line (missing tables, --set values) last.
        std::stable_sort(c.diags.begin(), c.diags.end(),
                         [](const Diagnostic& a, const Diagnostic& b) {
                             const auto key = [](const Diagnostic& d) {
                                 return d.line > 0 ? d.line : std::numeric_limits<int>::max();
                             };
                             return key(a) < key(b);
                         });
        throw CaseError(std::move(c.diags));
    }
    return spec;
}

CaseSpec read_case_file(const std::filesystem::path& file,
                        const std::vector<std::string>& overrides) {
    const std::string text = read_file_text(file);
    return parse_case(text, file.string(), overrides);
}

} // namespace mlsph
