#include "run/human_units.hpp"

#include <fmt/format.h>

#include <cmath>

namespace mlsph::run_detail {

std::string human_bytes(double b) {
    const char* unit[] = {"B", "KiB", "MiB", "GiB", "TiB"};
    int u = 0;
    while (b >= 1024.0 && u < 4) {
        b /= 1024.0;
        ++u;
    }
    return fmt::format("{:.1f} {}", b, unit[u]);
}

std::string human_seconds(double s) {
    if (!std::isfinite(s) || s < 0)
        return "?";
    if (s < 60)
        return fmt::format("{:.0f}s", s);
    if (s < 3600)
        return fmt::format("{:.0f}m{:02.0f}s", std::floor(s / 60), std::fmod(s, 60.0));
    return fmt::format("{:.0f}h{:02.0f}m", std::floor(s / 3600), std::fmod(s / 60, 60.0));
}

} // namespace mlsph::run_detail
