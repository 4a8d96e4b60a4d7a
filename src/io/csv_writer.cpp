// CSV time series: header, then one flushed row per append().
#include "mlsph/io/csv_writer.hpp"

#include "io/io_detail.hpp"
#include "mlsph/io/names.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace mlsph {

namespace fs = std::filesystem;

namespace {

std::string header_line(const std::vector<std::string>& columns) {
    std::string h;
    for (std::size_t i = 0; i < columns.size(); ++i) {
        if (i > 0)
            h += ',';
        h += columns[i];
    }
    return h;
}

} // namespace

CsvTimeSeries::CsvTimeSeries(fs::path path, std::vector<std::string> columns, Mode mode)
    : path_(std::move(path)), columns_(std::move(columns)) {
    if (columns_.empty())
        throw std::invalid_argument("CsvTimeSeries: no columns for '" + path_.string() + "'");
    for (const auto& c : columns_)
        if (!valid_name(c))
            throw std::invalid_argument("CsvTimeSeries: invalid column name '" + c +
                                        "' (use letters, digits, '_', '-', '.')");
    const fs::path dir = path_.parent_path();
    if (!dir.empty()) {
        std::error_code ec;
        fs::create_directories(dir, ec);
        if (ec || !fs::is_directory(dir))
            throw std::runtime_error("CsvTimeSeries: cannot create directory '" + dir.string() +
                                     "'" + (ec ? ": " + ec.message() : std::string()));
    }
    const std::string header = header_line(columns_);
    bool write_header = true;
    if (mode == Mode::Append) {
        std::error_code ec;
        if (fs::exists(path_, ec) && fs::file_size(path_, ec) > 0 && !ec) {
            std::ifstream in(path_);
            std::string first;
            std::getline(in, first);
            if (!first.empty() && first.back() == '\r')
                first.pop_back();
            if (first != header)
                throw std::runtime_error("CsvTimeSeries: '" + path_.string() + "' has header '" +
                                         first + "', expected '" + header + "'");
            write_header = false;
        }
    }
    file_ = std::fopen(path_.c_str(), write_header ? "w" : "a");
    if (file_ == nullptr)
        throw std::runtime_error("CsvTimeSeries: cannot open '" + path_.string() +
                                 "': " + std::strerror(errno));
    if (write_header &&
        (std::fprintf(file_, "%s\n", header.c_str()) < 0 || std::fflush(file_) != 0)) {
        std::fclose(file_);
        file_ = nullptr;
        throw std::runtime_error("CsvTimeSeries: cannot write '" + path_.string() + "'");
    }
}

CsvTimeSeries::~CsvTimeSeries() {
    if (file_ != nullptr)
        std::fclose(file_);
}

CsvTimeSeries::CsvTimeSeries(CsvTimeSeries&& o) noexcept
    : path_(std::move(o.path_)), columns_(std::move(o.columns_)), file_(o.file_) {
    o.file_ = nullptr;
}

CsvTimeSeries& CsvTimeSeries::operator=(CsvTimeSeries&& o) noexcept {
    if (this != &o) {
        if (file_ != nullptr)
            std::fclose(file_);
        path_ = std::move(o.path_);
        columns_ = std::move(o.columns_);
        file_ = o.file_;
        o.file_ = nullptr;
    }
    return *this;
}

void CsvTimeSeries::append(std::span<const double> row) {
    if (file_ == nullptr)
        throw std::logic_error("CsvTimeSeries: append on a moved-from series");
    if (row.size() != columns_.size())
        throw std::invalid_argument("CsvTimeSeries: row of " + std::to_string(row.size()) +
                                    " values for " + std::to_string(columns_.size()) +
                                    " columns in '" + path_.string() + "'");
    std::string line;
    for (std::size_t i = 0; i < row.size(); ++i) {
        if (!std::isfinite(row[i]))
            throw std::runtime_error("CsvTimeSeries: non-finite value " +
                                     io_detail::format_double(row[i]) + " in column '" +
                                     columns_[i] + "' of '" + path_.string() + "'");
        if (i > 0)
            line += ',';
        line += io_detail::format_double(row[i]);
    }
    line += '\n';
    if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0)
        throw std::runtime_error("CsvTimeSeries: cannot write '" + path_.string() +
                                 "': " + std::strerror(errno));
}

} // namespace mlsph
