#pragma once
// The banner mlsph-run prints before a run: the case, its particles, the numerical choices, the
// first step's estimate, the output directory, the case's warnings and, on a restart, where it
// continues from.
#include "mlsph/case/case_spec.hpp"
#include "mlsph/core/types.hpp"

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace mlsph::run_detail {

/// What the banner says besides the case itself: the built scene and the solver's first step.
struct BannerFacts {
    int dimension = 2;
    std::vector<Index> fluid_counts; ///< per entry of spec.fluids
    Index wall_count = 0;
    int wall_layers = 0;
    double h = 0.0;
    std::string kernel_name;
    double first_dt = 0.0;
    double estimated_bytes = 0.0;
    int threads = 1;
    std::filesystem::path output_directory;
    std::vector<std::string> warnings; ///< one line each (open_side_warnings)
    /// The checkpoint a restart continues from.
    struct Restart {
        std::filesystem::path checkpoint;
        std::string reason; ///< why it was written (CheckpointCase::reason)
        double time = 0.0;
        std::int64_t step = 0;
        std::size_t frames = 0;
        std::int64_t csv_rows = 0;
    };
    std::optional<Restart> restart;
};

/// With `banner`, the banner on `out`; without it (--quiet), only the warnings, on `err`.
void print_start(std::ostream& out, std::ostream& err, const CaseSpec& spec,
                 const BannerFacts& facts, bool banner);

} // namespace mlsph::run_detail
