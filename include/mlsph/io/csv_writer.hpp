#pragma once
// A CSV time series (e.g. energy, mass, probes per step): a header line, then one row per
// append() with every value in shortest round-trip form (parsing it back gives the same double),
// flushed after each row so that a killed run keeps every row written.
#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <span>
#include <string>
#include <vector>

namespace mlsph {

class CsvTimeSeries {
public:
    enum class Mode {
        Truncate, ///< start a new file with the header
        Append    ///< restart: keep the rows of an existing file with the same header (a missing
                  ///< or empty file is started anew; a different header is std::runtime_error)
    };

    /// Column names must be non-empty and contain no comma, quote or line break
    /// (std::invalid_argument). The parent directory is created if needed; failure to create or
    /// open gives std::runtime_error naming the path.
    CsvTimeSeries(std::filesystem::path path, std::vector<std::string> columns,
                  Mode mode = Mode::Truncate);
    ~CsvTimeSeries();
    CsvTimeSeries(const CsvTimeSeries&) = delete;
    CsvTimeSeries& operator=(const CsvTimeSeries&) = delete;
    CsvTimeSeries(CsvTimeSeries&& o) noexcept;
    CsvTimeSeries& operator=(CsvTimeSeries&& o) noexcept;

    /// Writes one row and flushes. std::invalid_argument if row.size() != columns().size(),
    /// std::runtime_error (naming the column) for a NaN or infinite value, or on a write error.
    void append(std::span<const double> row);
    void append(std::initializer_list<double> row) {
        append(std::span<const double>(row.begin(), row.size()));
    }

    const std::vector<std::string>& columns() const { return columns_; }
    const std::filesystem::path& path() const { return path_; }

private:
    std::filesystem::path path_;
    std::vector<std::string> columns_;
    std::FILE* file_ = nullptr;
};

} // namespace mlsph
