#pragma once
// Small 2D cases for the unit tests that need a scene or a Simulation (test_checkpoint,
// test_initial_fields, test_solver, test_step_allocations): one fluid in one box region,
// optionally in a tank and a (periodic) domain, written as case-file text and read by the real
// case reader, so that every default the reader applies applies here too.
#include "mlsph/case/case_reader.hpp"
#include "mlsph/geometry/scene.hpp"
#include "mlsph/solver/case_settings.hpp"
#include "mlsph/solver/simulation.hpp"

#include <array>
#include <charconv>
#include <optional>
#include <string>

namespace mlsph::test {

struct Box2 {
    std::array<double, 2> min{0.0, 0.0}, max{1.0, 1.0};
};

/// A one-fluid 2D case. Keys left at their "not written" value are not in the text, so the
/// reader's defaults apply to them.
struct BoxCase {
    std::string name = "box";
    double spacing = 0.05;
    double jitter = 0.0;       // particles.jitter; not written when 0
    bool zero_gravity = false; // physics.gravity = [0, 0]; the reader's default otherwise
    std::string fluid = "water";
    double density = 1000.0;
    double viscosity = 0.0; // not written when 0
    double sound_speed = 20.0;
    bool hydrostatic = true;  // hydrostatic = false is written when false
    std::string fluid_keys;   // more lines of the [[fluid]] table
    Box2 region;              // the fluid's box region (the unit square unless given)
    std::string region_keys;  // more lines of its [[fluid.region]] table (velocity = [...])
    std::optional<Box2> tank; // walls.tank
    std::string walls_keys;   // more lines of the [walls] table (with a tank)
    std::optional<Box2> domain;
    std::array<bool, 2> periodic{true, true}; // domain.periodic (with a domain)
    double end = 1.0;

    /// The case-file text.
    std::string toml() const;
    /// The text read by the case reader.
    CaseSpec spec() const { return parse_case(toml(), name + ".toml"); }
};

/// A double in its shortest round-trip form, always with a '.' or an exponent (a TOML float).
inline std::string number(double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    std::string s(buf, r.ptr);
    if (s.find_first_of(".eEn") == std::string::npos) // "n": inf and nan have no '.' either
        s += ".0";
    return s;
}

inline std::string pair(const std::array<double, 2>& a) {
    return "[" + number(a[0]) + ", " + number(a[1]) + "]";
}

inline std::string box(const Box2& b) {
    return "{ min = " + pair(b.min) + ", max = " + pair(b.max) + " }";
}

inline std::string BoxCase::toml() const {
    std::string t = "[case]\nname = \"" + name + "\"\ndimension = 2\n";
    t += "[particles]\nspacing = " + number(spacing) + "\n";
    if (jitter != 0.0)
        t += "jitter = " + number(jitter) + "\n";
    if (zero_gravity)
        t += "[physics]\ngravity = [0.0, 0.0]\n";
    t += "[[fluid]]\nname = \"" + fluid + "\"\ndensity = " + number(density) + "\n";
    if (viscosity != 0.0)
        t += "viscosity = " + number(viscosity) + "\n";
    t += "sound_speed = " + number(sound_speed) + "\n";
    if (!hydrostatic)
        t += "hydrostatic = false\n";
    t += fluid_keys;
    t += "  [[fluid.region]]\n  box = " + box(region) + "\n" + region_keys;
    if (tank)
        t += "[walls]\ntank = " + box(*tank) + "\n" + walls_keys;
    if (domain)
        t += "[domain]\nmin = " + pair(domain->min) + "\nmax = " + pair(domain->max) +
             "\nperiodic = [" + (periodic[0] ? "true" : "false") + ", " +
             (periodic[1] ? "true" : "false") + "]\n";
    t += "[time]\nend = " + number(end) + "\n";
    return t;
}

/// The settings that follow from the case's spacing alone: dx and h; the rest at the
/// SolverSettings defaults, for the test to set.
inline SolverSettings spacing_settings(const CaseSpec& spec) {
    SolverSettings s;
    s.dx = spec.spacing;
    s.h = spec.h_over_dx * spec.spacing;
    return s;
}

template <class Sim>
struct SimulationDim;
template <int Dim, class Kernel>
struct SimulationDim<Simulation<Dim, Kernel>> {
    static constexpr int value = Dim;
};

/// A Simulation of the case's scene and fluids (fluid_materials, as mlsph-run) with the given
/// settings.
template <class Sim>
Sim make_simulation(const CaseSpec& spec, const SolverSettings& settings) {
    return Sim(build_scene<SimulationDim<Sim>::value>(spec), fluid_materials(spec), settings);
}

/// A 0.4 m x 0.6 m water column released in a 1 m x 1 m tank (dx = 0.05, c0 = 20 m/s): the small
/// dam break of the checkpoint and integrator tests.
inline const BoxCase water_column{.name = "tank",
                                  .spacing = 0.05,
                                  .density = 1000.0,
                                  .sound_speed = 20.0,
                                  .region = {{0.0, 0.0}, {0.4, 0.6}},
                                  .tank = Box2{{0.0, 0.0}, {1.0, 1.0}}};

} // namespace mlsph::test
