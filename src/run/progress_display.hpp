#pragma once
// What mlsph-run shows while a case runs: a bar rewritten in place on a terminal, or log lines
// at most once per log interval, plus the periodic checkpoints' log lines and warnings.
#include "mlsph/solver/run_case.hpp"

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>

namespace mlsph::run_detail {

/// The state of the run one progress line describes.
struct ProgressFigures {
    double time = 0.0, end_time = 1.0; ///< s
    std::int64_t steps = 0;
    double dt = 0.0;          ///< the last step's, s
    double particles = 0.0;   ///< all of them, walls included
    double wall = 0.0;        ///< wall-clock seconds since the run started
    std::int64_t escaped = 0; ///< fluid particles outside the tank (shown when nonzero)
};

/// The progress text: as a bar (starting with '\r', no newline) or as a log line (ending with a
/// newline). The ETA assumes the rest of the run goes at the rate so far, in simulated time.
std::string progress_line(const ProgressFigures& f, bool bar);

class ProgressDisplay {
public:
    using Clock = std::chrono::steady_clock;

    /// The bar with Progress::Bar, or with Progress::Auto when stderr is a terminal. The clock
    /// of the run starts here.
    ProgressDisplay(const RunOptions& options, std::ostream& out, std::ostream& err);

    bool bar() const { return bar_; }
    /// Wall-clock seconds since the run started.
    double elapsed() const;
    /// The seconds since the start if a refresh is due now (at most one every 0.5 s for the
    /// bar, one every log interval for lines; never when quiet or without progress); a refresh
    /// it reports is counted as done.
    std::optional<double> refresh_due();
    void show(const ProgressFigures& f);
    /// Ends the bar's line, if there is a bar.
    void finish();
    /// A log line for a checkpoint written (not with the bar, nor when quiet).
    void checkpoint_written(double time, std::int64_t steps, const std::filesystem::path& path,
                            double bytes, double seconds);
    /// A warning on stderr, always shown, on a line of its own after the bar.
    void warning(const std::string& what);

private:
    bool shown() const; ///< progress is shown at all (not quiet, not Progress::None)

    const RunOptions& options_;
    std::ostream& out_;
    std::ostream& err_;
    bool bar_ = false;
    Clock::time_point start_, last_refresh_;
};

} // namespace mlsph::run_detail
