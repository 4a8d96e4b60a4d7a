#include "run/banner.hpp"

#include "run/human_units.hpp"

#include "mlsph/case/case_keys.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <cmath>
#include <ostream>

namespace mlsph::run_detail {

namespace {

std::string derivative_words(const CaseSpec& spec) {
    if (spec.mls_derivative == MlsDerivative::Kernel)
        return "plain-kernel baseline (no MLS)";
    return fmt::format("MLS {} / {} derivative",
                       case_value_text(spec, "particles.mls_weighting"),
                       case_value_text(spec, "particles.mls_derivative"));
}

} // namespace

void print_start(std::ostream& out, std::ostream& err, const CaseSpec& spec,
                 const BannerFacts& facts, bool banner) {
    if (!banner) {
        for (const auto& w : facts.warnings) // --quiet: no banner, but the warnings still
            fmt::print(err, "mlsph-run: warning: {}\n", w);
        return;
    }
    fmt::print(out, "mlsph-run: case '{}' ({}D), {}\n", spec.name, facts.dimension,
               spec.source_file);
    for (std::size_t f = 0; f < spec.fluids.size(); ++f) {
        const auto& fl = spec.fluids[f];
        fmt::print(out,
                   "  fluid {:<12} {:>9} particles  rho0 {:g} kg/m3  mu {:g} Pa s  c0 {:.4g} "
                   "m/s  B {:.4g} Pa\n",
                   fl.name, facts.fluid_counts[f], fl.density, fl.viscosity, fl.eos.sound_speed,
                   fl.eos.bulk_modulus);
    }
    fmt::print(out, "  walls              {:>9} particles  ({} layers)\n", facts.wall_count,
               facts.wall_layers);
    fmt::print(out, "  dx {:g} m  h {:g} m  kernel {}  {}  mode {}  viscous operator {}\n",
               spec.spacing, facts.h, facts.kernel_name, derivative_words(spec),
               case_value_text(spec, "stabilisation.mode"),
               case_value_text(spec, "physics.viscous_operator"));
    fmt::print(out,
               "  end time {:g} s  integrator {}  first dt {:.3e} s  estimated steps {:.0f}  "
               "estimated memory {}  threads {}\n",
               spec.time.end_time, case_value_text(spec, "time.integrator"), facts.first_dt,
               std::ceil(spec.time.end_time / facts.first_dt), human_bytes(facts.estimated_bytes),
               facts.threads);
    fmt::print(out, "  output {}\n", facts.output_directory.string());
    for (const auto& w : facts.warnings)
        fmt::print(out, "  warning: {}\n", w);
    if (const auto& r = facts.restart)
        fmt::print(out, "  restart from {} ({}): t = {:.6g} s, step {}, {} frames, {} CSV rows\n",
                   r->checkpoint.string(), r->reason, r->time, r->step, r->frames, r->csv_rows);
}

} // namespace mlsph::run_detail
