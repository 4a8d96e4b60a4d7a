#include "run/time_series.hpp"

#include "run/run_checkpoints.hpp"

#include <fmt/format.h>

#include <fstream>

namespace mlsph::run_detail {

std::vector<std::string> globals_columns(const CaseSpec& spec, int dimension) {
    std::vector<std::string> cols{
        "time",        "dt", "step", "kinetic_energy", "potential_energy", "internal_energy",
        "total_energy"};
    const char* axis[] = {"x", "y", "z"};
    for (int k = 0; k < dimension; ++k)
        cols.push_back(std::string("momentum_") + axis[k]);
    cols.push_back("angular_momentum");
    cols.push_back("max_speed");
    for (const auto& fl : spec.fluids) {
        cols.push_back("mass_" + fl.name);
        cols.push_back("volume_" + fl.name);
        cols.push_back("front_min_x_" + fl.name);
        cols.push_back("front_max_x_" + fl.name);
    }
    for (auto& c : probe_columns(spec, dimension))
        cols.push_back(std::move(c));
    cols.push_back("mls_fallbacks");
    cols.push_back("wall_corrections");
    // The energy budget, cumulative (docs/output.md): total_energy - total_energy(0) =
    // sum of work_* + energy_residual.
    for (const char* name : EnergyBudget::names)
        cols.push_back(std::string("work_") + name);
    cols.push_back("time_integration_error");
    cols.push_back("energy_residual");
    return cols;
}

void cut_time_series(const std::filesystem::path& path, const OutputState& o,
                     const std::filesystem::path& checkpoint) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        restart_error(checkpoint, fmt::format("its time series '{}' cannot be read (restart in "
                                              "the run's directory or give it with -o)",
                                              path.string()));
    std::string head(static_cast<std::size_t>(o.csv_bytes), '\0');
    in.read(head.data(), o.csv_bytes);
    const auto lines = std::count(head.begin(), head.end(), '\n');
    if (in.gcount() != o.csv_bytes || lines != o.csv_rows + 1 ||
        (!head.empty() && head.back() != '\n'))
        restart_error(checkpoint, fmt::format("its time series '{}' does not hold the {} rows ({} "
                                              "bytes) written before it",
                                              path.string(), o.csv_rows, o.csv_bytes));
    in.close();
    std::error_code ec;
    std::filesystem::resize_file(path, static_cast<std::uintmax_t>(o.csv_bytes), ec);
    if (ec)
        restart_error(checkpoint, fmt::format("cannot cut '{}' back to {} bytes: {}", path.string(),
                                              o.csv_bytes, ec.message()));
}

} // namespace mlsph::run_detail
