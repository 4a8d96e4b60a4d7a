#pragma once
// What the output-layer tests (tests/unit/test_io_writers.cpp, tests/io/test_io_hdf5.cpp) share:
// a fresh output directory, reading a file whole, counting a substring, and the sample particle
// sets their frames are made of.
#include "mlsph/core/particle_set.hpp"

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace mlsph::test {

/// MLSPH_BINARY_DIR/test-output/<group>/<name>, removed if it exists (not created).
inline std::filesystem::path fresh_dir(const std::string& group, const std::string& name) {
    const std::filesystem::path d =
        std::filesystem::path(MLSPH_BINARY_DIR) / "test-output" / group / name;
    std::filesystem::remove_all(d);
    return d;
}

inline std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// How often `what` occurs in `s` (overlapping occurrences too).
inline std::size_t count(const std::string& s, const std::string& what) {
    std::size_t n = 0;
    for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1))
        ++n;
    return n;
}

/// Every field make_frame knows.
inline const std::vector<std::string> all_fields = {"velocity", "density", "pressure", "mass",
                                                    "volume",   "fluid",   "kind",     "id"};

/// n particles of frame `frame`: component d of particle i at position(i, d) with velocity
/// velocity(i, d); mass 0.001 (i + 1), volume 1e-6 (i + 2), fluid i % 3, every fourth particle
/// (from 0) a wall, pressure 101325 / 7 (i + frame).
template <int Dim, class Position, class Velocity>
ParticleSet<Dim> sample_particles(int n, int frame, Position position, Velocity velocity) {
    ParticleSet<Dim> ps;
    for (int i = 0; i < n; ++i) {
        Vec<Dim> x, v;
        for (int d = 0; d < Dim; ++d) {
            x[d] = position(i, d);
            v[d] = velocity(i, d);
        }
        ps.add(x, v, 0.001 * (i + 1), 1e-6 * (i + 2), i % 3,
               i % 4 == 0 ? ParticleKind::Wall : ParticleKind::Fluid);
        ps.pressure.back() = 101325.0 / 7.0 * (i + frame);
    }
    return ps;
}

} // namespace mlsph::test
