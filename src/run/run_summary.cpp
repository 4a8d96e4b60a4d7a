#include "run/run_summary.hpp"

#include "io/io_detail.hpp"
#include "mlsph/case/case_keys.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>
#include <omp.h>

#include <fstream>
#include <ostream>
#include <stdexcept>
#include <string>

namespace mlsph::run_detail {

SummaryReferences SummaryReferences::from(const OutputState& o) {
    SummaryReferences r;
    r.energy_start = o.energy_start;
    r.energy_max = o.energy_max;
    r.energy_scale = o.energy_scale;
    r.min_wall = o.min_wall_distance;
    r.mass0 = o.mass0;
    r.volume0 = o.volume0;
    return r;
}

void SummaryReferences::store(OutputState& o) const {
    o.energy_start = energy_start;
    o.energy_max = energy_max;
    o.energy_scale = energy_scale;
    o.min_wall_distance = min_wall;
    o.mass0 = mass0;
    o.volume0 = volume0;
}

void print_summary(std::ostream& out, std::ostream& err, const CaseSpec& spec,
                   const RunSummary& s) {
    if (!s.error.empty())
        fmt::print(err, "mlsph-run: the run stopped: {}\n", s.error);
    if (!s.last_good_checkpoint.empty() || s.last_good_frame)
        fmt::print(err,
                   "mlsph-run: the last good state (t = {:.9g} s, step {}, the start of the "
                   "failing step) is {}{}{}\n",
                   s.last_good_time, s.last_good_step,
                   s.last_good_checkpoint.empty() ? std::string()
                                                  : "in " + s.last_good_checkpoint.string(),
                   !s.last_good_checkpoint.empty() && s.last_good_frame ? " and " : "",
                   s.last_good_frame ? fmt::format("frame {} of the series", s.frames - 1)
                                     : std::string());
    if (s.exit_code == exit_interrupted)
        fmt::print(err,
                   "mlsph-run: interrupted at t = {:.9g} s, step {}; checkpoint {}; continue "
                   "with: mlsph-run --restart {}\n",
                   s.simulated_time, s.steps, s.checkpoint.string(), s.checkpoint.string());
    fmt::print(out,
               "summary: {} steps to t = {:.6g} s in {:.2f} s wall, {:.3g} particle-steps/s, "
               "{} frames\n",
               s.steps, s.simulated_time, s.wall_seconds, s.particle_steps_per_second, s.frames);
    for (std::size_t f = 0; f < s.mass_change.size(); ++f)
        fmt::print(out, "  fluid {:<12} mass change {:+.3e}  volume change {:+.3e}\n",
                   spec.fluids[f].name, s.mass_change[f], s.volume_change[f]);
    std::string mom;
    for (double m : s.momentum)
        mom += fmt::format(" {:+.4e}", m);
    const double de = s.energy_scale > 0 ? (s.energy_end - s.energy_start) / s.energy_scale : 0.0;
    fmt::print(out, "  momentum{} kg m/s  energy change {:+.3e} of the potential energy\n", mom,
               de);
    // The energy budget, each entry over the same scale (docs/formulation.md).
    const double scale = s.energy_scale > 0 ? s.energy_scale : 1.0;
    std::string work;
    for (const auto& [name, w] : s.energy_work)
        if (w != 0.0)
            work += fmt::format("  {} {:+.3e}", name, w / scale);
    fmt::print(out, "  energy budget, work of:{}\n", work.empty() ? "  (none)" : work);
    fmt::print(out,
               "  energy residual {:+.3e} of the potential energy (time-integration error "
               "{:+.3e})\n",
               s.energy_residual / scale, s.energy_time_integration / scale);
    fmt::print(
        out,
        "  MLS fallbacks {}  wall corrections {} ({:.2e} per fluid particle-step)  particles "
        "lost {}  escaped over a wall {}  closest approach to a wall {:.3f} dx  neighbour "
        "builds {}  rejected steps {}  smallest dt {:.3e} s\n",
        s.fallbacks, s.wall_corrections, s.wall_corrections_per_fluid_step, s.particles_lost,
        s.particles_escaped, s.min_wall_distance, s.neighbour_builds, s.rejected_steps, s.min_dt);
    if (s.density_reinits > 0)
        fmt::print(out, "  density re-initialisations {}\n", s.density_reinits);
    out.flush();
}

void write_summary_json(const CaseSpec& spec, int dimension, double wall_margin_dx,
                        const RunSummary& s) {
    const auto dir = s.output_directory;
    const auto final_path = dir / (spec.name + "_summary.json");
    const auto tmp = dir / ("." + spec.name + "_summary.json.tmp");
    // Every string through io_detail::json_string (quotes, backslashes and control characters
    // escaped); numbers as {:.17g} (they read back to the same double), non-finite as null.
    using io_detail::json_string;
    auto number = [](double v) { return std::isfinite(v) ? fmt::format("{:.17g}", v) : "null"; };
    std::string j = "{\n";
    auto num = [&](const char* k, double v, bool last = false) {
        j += fmt::format("  \"{}\": {}{}\n", k, number(v), last ? "" : ",");
    };
    auto arr = [&](const char* k, const std::vector<double>& v) {
        std::string a;
        for (std::size_t i = 0; i < v.size(); ++i)
            a += fmt::format("{}{}", i ? ", " : "", number(v[i]));
        j += fmt::format("  \"{}\": [{}],\n", k, a);
    };
    j += fmt::format("  \"case\": {},\n", json_string(spec.name));
    j += fmt::format("  \"dimension\": {},\n", dimension);
    j += fmt::format("  \"settings\": {},\n", case_settings_json(spec));
    std::string names;
    for (std::size_t f = 0; f < spec.fluids.size(); ++f)
        names += fmt::format("{}{}", f ? ", " : "", json_string(spec.fluids[f].name));
    j += fmt::format("  \"fluids\": [{}],\n", names);
    j += fmt::format("  \"error\": {},\n", json_string(s.error));
    j += fmt::format("  \"checkpoint\": {},\n", json_string(s.checkpoint.string()));
    j += fmt::format("  \"last_good_checkpoint\": {},\n",
                     json_string(s.last_good_checkpoint.string()));
    j += fmt::format("  \"last_good_frame\": {},\n", s.last_good_frame ? "true" : "false");
    num("last_good_time", s.last_good_time);
    num("last_good_step", static_cast<double>(s.last_good_step));
    num("exit_code", s.exit_code);
    num("steps", static_cast<double>(s.steps));
    num("simulated_time", s.simulated_time);
    num("end_time", spec.time.end_time);
    num("wall_seconds", s.wall_seconds);
    num("particle_steps_per_second", s.particle_steps_per_second);
    num("particles", static_cast<double>(s.particles));
    num("fluid_particles", static_cast<double>(s.fluid_particles));
    arr("mass_change", s.mass_change);
    arr("volume_change", s.volume_change);
    arr("momentum", s.momentum);
    num("energy_start", s.energy_start);
    num("energy_end", s.energy_end);
    num("energy_max", s.energy_max);
    num("energy_scale", s.energy_scale);
    {
        std::string w;
        for (std::size_t k = 0; k < s.energy_work.size(); ++k)
            w += fmt::format("{}{}: {}", k ? ", " : "", json_string(s.energy_work[k].first),
                             number(s.energy_work[k].second));
        j += fmt::format("  \"energy_work\": {{{}}},\n", w);
    }
    num("energy_time_integration", s.energy_time_integration);
    num("energy_residual", s.energy_residual);
    num("energy_residual_relative", s.energy_scale > 0 ? s.energy_residual / s.energy_scale : 0.0);
    num("mls_fallbacks", static_cast<double>(s.fallbacks));
    num("wall_corrections", static_cast<double>(s.wall_corrections));
    num("wall_corrections_per_fluid_step", s.wall_corrections_per_fluid_step);
    num("density_reinits", static_cast<double>(s.density_reinits));
    num("particles_lost", static_cast<double>(s.particles_lost));
    num("particles_escaped", static_cast<double>(s.particles_escaped));
    num("rejected_steps", static_cast<double>(s.rejected_steps));
    num("min_wall_distance_dx", s.min_wall_distance);
    num("wall_margin_dx", wall_margin_dx);
    num("neighbour_builds", static_cast<double>(s.neighbour_builds));
    num("pairs", static_cast<double>(s.pairs));
    {
        double total = 0.0;
        j += "  \"memory_bytes\": {";
        for (std::size_t k = 0; k < s.memory.size(); ++k) {
            j += fmt::format("{}{}: {:.0f}", k ? ", " : "", json_string(s.memory[k].first),
                             s.memory[k].second);
            total += s.memory[k].second;
        }
        j += "},\n";
        num("memory_bytes_total", total);
    }
    num("min_dt", s.min_dt);
    num("threads", omp_get_max_threads());
    num("frames", static_cast<double>(s.frames), true);
    j += "}\n";
    {
        std::ofstream o(tmp);
        o << j;
        if (!o)
            throw std::runtime_error("cannot write " + tmp.string());
    }
    std::filesystem::rename(tmp, final_path);
}

} // namespace mlsph::run_detail
