// Atomic file writing and number formatting shared by the output writers.
#include "io/io_detail.hpp"

#include "mlsph/io/names.hpp"

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <system_error>

#include <fcntl.h>
#include <unistd.h>

namespace mlsph::io_detail {

namespace fs = std::filesystem;

void prepare_directory(const fs::path& dir) {
    std::error_code ec;
    if (dir.empty())
        throw std::runtime_error("output: empty output directory path");
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir))
        throw std::runtime_error("output: cannot create directory '" + dir.string() +
                                 "': " + (ec ? ec.message() : std::string("not a directory")));
    // Probe that a file can be created there.
    const fs::path probe = temp_name(dir / ".mlsph_write_probe");
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd < 0)
        throw std::runtime_error("output: directory '" + dir.string() +
                                 "' is not writable: " + std::strerror(errno));
    ::close(fd);
    fs::remove(probe, ec);
}

fs::path temp_name(const fs::path& final_path) {
    static std::atomic<unsigned long> counter{0};
    std::string name(1, '.');
    name += final_path.filename().string();
    name += '.';
    name += std::to_string(::getpid());
    name += '.';
    name += std::to_string(counter++);
    name += ".tmp";
    return final_path.parent_path() / name;
}

void commit_rename(const fs::path& tmp, const fs::path& final_path) {
    std::error_code ec;
    fs::rename(tmp, final_path, ec);
    if (ec) {
        std::error_code ignore;
        fs::remove(tmp, ignore);
        throw std::runtime_error("output: cannot rename '" + tmp.string() + "' to '" +
                                 final_path.string() + "': " + ec.message());
    }
}

void write_atomically(const fs::path& final_path, std::string_view bytes) {
    const fs::path tmp = temp_name(final_path);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0)
        throw std::runtime_error("output: cannot create '" + tmp.string() + "' (for '" +
                                 final_path.string() + "'): " + std::strerror(errno));
    const char* p = bytes.data();
    std::size_t left = bytes.size();
    bool ok = true;
    int err = 0;
    while (left > 0) {
        const ssize_t w = ::write(fd, p, left);
        if (w < 0) {
            if (errno == EINTR)
                continue;
            ok = false;
            err = errno;
            break;
        }
        p += w;
        left -= static_cast<std::size_t>(w);
    }
    if (ok && ::fsync(fd) != 0) {
        ok = false;
        err = errno;
    }
    if (::close(fd) != 0 && ok) {
        ok = false;
        err = errno;
    }
    if (!ok) {
        std::error_code ignore;
        fs::remove(tmp, ignore);
        throw std::runtime_error("output: cannot write '" + final_path.string() +
                                 "': " + std::strerror(err));
    }
    commit_rename(tmp, final_path);
}

std::string format_double(double v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

double parse_double(std::string_view s, const std::string& what) {
    double v = 0.0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size())
        throw std::runtime_error("output: cannot parse number '" + std::string(s) + "' in " + what);
    return v;
}

std::string frame_stem(const std::string& basename, std::size_t index) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "_%06zu", index);
    return basename + buf;
}

void check_basename(const std::string& basename, const char* who) {
    if (!valid_name(basename))
        throw std::invalid_argument(std::string(who) + ": invalid basename '" + basename +
                                    "' (use letters, digits, '_', '-', '.')");
}

std::string xml_escape(std::string_view s) {
    std::string r;
    r.reserve(s.size());
    for (char c : s) {
        switch (c) {
        case '&':
            r += "&amp;";
            break;
        case '<':
            r += "&lt;";
            break;
        case '>':
            r += "&gt;";
            break;
        case '"':
            r += "&quot;";
            break;
        default:
            r += c;
        }
    }
    return r;
}

namespace {

// Length of the valid UTF-8 sequence at s[i] (1 to 4), or 0 if none starts there.
std::size_t utf8_length(std::string_view s, std::size_t i) {
    const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[i + k]); };
    const unsigned char c = b(0);
    std::size_t n = 0;
    if (c < 0x80)
        return 1;
    if (c >= 0xc2 && c <= 0xdf)
        n = 2;
    else if (c >= 0xe0 && c <= 0xef)
        n = 3;
    else if (c >= 0xf0 && c <= 0xf4)
        n = 4;
    else
        return 0;
    if (i + n > s.size())
        return 0;
    for (std::size_t k = 1; k < n; ++k)
        if ((b(k) & 0xc0) != 0x80)
            return 0;
    // No overlong forms, no surrogates, nothing above U+10FFFF.
    if ((c == 0xe0 && b(1) < 0xa0) || (c == 0xed && b(1) > 0x9f) || (c == 0xf0 && b(1) < 0x90) ||
        (c == 0xf4 && b(1) > 0x8f))
        return 0;
    return n;
}

} // namespace

std::string json_string(std::string_view s) {
    std::string r = "\"";
    r.reserve(s.size() + 2);
    for (std::size_t i = 0; i < s.size();) {
        const char c = s[i];
        const auto u = static_cast<unsigned char>(c);
        if (u >= 0x80) {
            const std::size_t n = utf8_length(s, i);
            if (n == 0) {
                r += "\\ufffd";
                ++i;
            } else {
                r.append(s.substr(i, n));
                i += n;
            }
            continue;
        }
        ++i;
        switch (c) {
        case '"':
            r += "\\\"";
            break;
        case '\\':
            r += "\\\\";
            break;
        case '\n':
            r += "\\n";
            break;
        case '\t':
            r += "\\t";
            break;
        case '\r':
            r += "\\r";
            break;
        case '\b':
            r += "\\b";
            break;
        case '\f':
            r += "\\f";
            break;
        default:
            if (u < 0x20 || u == 0x7f) {
                char buf[16];
                std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(u));
                r += buf;
            } else {
                r += c;
            }
        }
    }
    return r + '"';
}

} // namespace mlsph::io_detail
