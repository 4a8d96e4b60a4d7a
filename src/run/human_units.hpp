#pragma once
// Sizes and durations as the runner prints them (the banner, the progress display, the
// checkpoint log lines).
#include <string>

namespace mlsph::run_detail {

/// b bytes in the largest binary unit that keeps the number at least 1: "1.5 KiB", "3.0 GiB".
std::string human_bytes(double b);

/// s seconds as "42s", "3m07s" or "2h05m"; "?" for a negative or non-finite time (an ETA not
/// known yet).
std::string human_seconds(double s);

} // namespace mlsph::run_detail
