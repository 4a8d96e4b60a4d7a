#pragma once
// Checkpoints: one HDF5 file with everything a run needs to continue as if it had never stopped
// (docs/restart.md): the solver state (SolverState), the output counters of the case runner, and
// the case as read (its TOML text and the --set overrides), so that a restart runs the same case
// and refuses a checkpoint of another one. Written under a temporary name, flushed to disk and
// renamed, so a crash during the write leaves the previous checkpoint as it was.
#include "mlsph/solver/solver_state.hpp"

#include <cstdint>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace mlsph {

/// Version of the checkpoint layout; a reader refuses any other.
// 2: the energy budget; 3: the PEC integrator's carried rates (optional group)
inline constexpr std::int64_t checkpoint_format_version = 3;

/// A checkpoint that cannot be used: what() names the file and what is wrong with it.
class CheckpointError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// The case a checkpoint was written for.
struct CheckpointCase {
    std::int64_t format_version = checkpoint_format_version;
    int dimension = 2;
    std::string case_text;              ///< the case file's bytes as read
    std::string case_source;            ///< its path as given (for messages only)
    std::vector<std::string> overrides; ///< the --set KEY=VALUE options, in order
    std::string reason; ///< why it was written: "periodic", "signal", "end", "last good state"
    double time = 0.0;
    std::int64_t step = 0;
};

/// The case runner's output state: where the frame and CSV schedules stand, and the reference
/// values of the end-of-run summary.
struct OutputState {
    std::vector<double> frame_times; ///< one per frame written so far (frame k: number k)
    double next_frame = 0.0, next_csv = 0.0;
    double last_frame_time = -1.0;
    std::int64_t csv_rows = 0;  ///< data rows in NAME_globals.csv
    std::int64_t csv_bytes = 0; ///< its size after those rows (a restart cuts it back to this)
    double energy_start = 0.0;
    double energy_max = -std::numeric_limits<double>::infinity();
    double energy_scale = 0.0;
    double min_wall_distance = std::numeric_limits<double>::infinity();
    std::vector<double> mass0, volume0; ///< per fluid, at t = 0
};

template <int Dim>
struct Checkpoint {
    CheckpointCase header;
    SolverState<Dim> solver;
    OutputState output;
};

/// Writes a checkpoint to path atomically (temporary file in the same directory, fsync, rename,
/// fsync of the directory). std::runtime_error naming the file on failure; an existing file at
/// path is then unchanged. The time and step are the solver's (header.time / step are ignored).
template <int Dim>
void write_checkpoint(const std::filesystem::path& path, const CheckpointCase& header,
                      const SolverState<Dim>& solver, const OutputState& output);

/// Reads only the header (the case) of a checkpoint, to know how to run it. CheckpointError
/// naming the file for a missing, non-HDF5, truncated or damaged file, a file that is not an
/// mlsph checkpoint, or another format version.
CheckpointCase read_checkpoint_case(const std::filesystem::path& path);

/// Reads a whole checkpoint of dimension Dim; CheckpointError naming the file and the dataset
/// for anything missing, of the wrong shape or inconsistent.
template <int Dim>
Checkpoint<Dim> read_checkpoint(const std::filesystem::path& path);

} // namespace mlsph
