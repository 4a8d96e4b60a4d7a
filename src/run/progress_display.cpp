#include "run/progress_display.hpp"

#include "run/human_units.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>
#include <unistd.h>

#include <algorithm>
#include <ostream>

namespace mlsph::run_detail {

std::string progress_line(const ProgressFigures& f, bool bar) {
    const double frac = std::clamp(f.time / f.end_time, 0.0, 1.0);
    const double pps = f.wall > 0 ? f.particles * static_cast<double>(f.steps) / f.wall : 0.0;
    const double eta = frac > 0 ? f.wall * (1.0 - frac) / frac : -1.0;
    const std::string escaped =
        f.escaped > 0 ? fmt::format("  escaped {}", f.escaped) : std::string();
    if (bar) {
        const int width = 30;
        const int filled = static_cast<int>(frac * width);
        return fmt::format("\r[{}{}] {:5.1f}%  t {:.4f} s  step {}  dt {:.2e}  {:.3g} "
                           "particle-steps/s  ETA {}{}   ",
                           std::string(static_cast<std::size_t>(filled), '#'),
                           std::string(static_cast<std::size_t>(width - filled), '.'), 100 * frac,
                           f.time, f.steps, f.dt, pps, human_seconds(eta), escaped);
    }
    return fmt::format(
        "  t {:.4f} s ({:.1f}%)  step {}  dt {:.2e}  {:.3g} particle-steps/s  ETA {}{}\n", f.time,
        100 * frac, f.steps, f.dt, pps, human_seconds(eta), escaped);
}

ProgressDisplay::ProgressDisplay(const RunOptions& options, std::ostream& out, std::ostream& err)
    : options_(options), out_(out), err_(err),
      bar_(options.progress == RunOptions::Progress::Bar ||
           (options.progress == RunOptions::Progress::Auto && isatty(STDERR_FILENO))),
      start_(Clock::now()), last_refresh_(start_) {}

double ProgressDisplay::elapsed() const {
    return std::chrono::duration<double>(Clock::now() - start_).count();
}

bool ProgressDisplay::shown() const {
    return !options_.quiet && options_.progress != RunOptions::Progress::None;
}

std::optional<double> ProgressDisplay::refresh_due() {
    const auto now = Clock::now();
    const double since = std::chrono::duration<double>(now - last_refresh_).count();
    if (!shown() || !(bar_ ? since > 0.5 : since > options_.log_interval_seconds))
        return std::nullopt;
    last_refresh_ = now;
    return std::chrono::duration<double>(now - start_).count();
}

void ProgressDisplay::show(const ProgressFigures& f) {
    std::ostream& o = bar_ ? err_ : out_;
    o << progress_line(f, bar_);
    o.flush();
}

void ProgressDisplay::finish() {
    if (bar_ && shown())
        fmt::print(err_, "\n");
}

void ProgressDisplay::checkpoint_written(double time, std::int64_t steps,
                                         const std::filesystem::path& path, double bytes,
                                         double seconds) {
    if (shown() && !bar_)
        fmt::print(out_, "  checkpoint at t {:.4f} s, step {}: {} ({}, {:.3f} s)\n", time, steps,
                   path.string(), human_bytes(bytes), seconds);
}

void ProgressDisplay::warning(const std::string& what) {
    fmt::print(err_, "{}mlsph-run: warning: {}\n", bar_ ? "\n" : "", what);
}

} // namespace mlsph::run_detail
