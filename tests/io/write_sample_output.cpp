// Writes a small sample series for the ParaView check (tests/io/check_paraview.py): a 2D and a
// 3D particle block, 3 frames each, through VtkSeriesWriter and Hdf5SeriesWriter.
// Usage: write_sample_output <dir>. Values are deterministic so that the check can recompute
// them: at frame f, particle i has pressure = 1000 f + i, id = i, and "tag" (Int32) = i % 7.
#include "mlsph/io/hdf5_writer.hpp"
#include "mlsph/io/output_frame.hpp"
#include "mlsph/io/vtk_writer.hpp"

#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>

using namespace mlsph;

namespace {

template <int Dim>
ParticleSet<Dim> block(int nx) {
    ParticleSet<Dim> ps;
    const double dx = 0.01;
    const int nz = Dim == 3 ? nx : 1;
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < nx; ++j)
            for (int i = 0; i < nx; ++i) {
                Vec<Dim> x, v;
                x[0] = (i + 0.5) * dx;
                x[1] = (j + 0.5) * dx;
                v[0] = 0.1 * i;
                v[1] = -0.2 * j;
                if constexpr (Dim == 3) {
                    x[2] = (k + 0.5) * dx;
                    v[2] = 0.3 * k;
                }
                const bool wall = i == 0;
                ps.add(x, v, 1000.0 * std::pow(dx, Dim), std::pow(dx, Dim), wall ? 1 : 0,
                       wall ? ParticleKind::Wall : ParticleKind::Fluid);
            }
    return ps;
}

template <int Dim>
void series(const std::filesystem::path& dir, const char* name, int nx) {
    auto ps = block<Dim>(nx);
    VtkSeriesWriter vtk(dir, name);
    Hdf5SeriesWriter h5(dir, name);
    for (int f = 0; f < 3; ++f) {
        for (Index i = 0; i < ps.size(); ++i)
            ps.pressure[static_cast<std::size_t>(i)] = 1000.0 * f + i;
        auto fr = make_frame(
            ps, 0.125 * f, 10 * f,
            {"velocity", "density", "pressure", "mass", "volume", "fluid", "kind", "id"}, true);
        std::vector<std::int32_t> tag(fr.size());
        for (std::size_t i = 0; i < tag.size(); ++i)
            tag[i] = static_cast<std::int32_t>(i % 7);
        fr.add_int("tag", tag);
        vtk.write(fr);
        h5.write(fr);
    }
    std::printf("%s: %d points, 3 frames\n", name, static_cast<int>(ps.size()));
}

} // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s <output-dir>\n", argv[0]);
        return 2;
    }
    try {
        series<2>(argv[1], "sample2d", 20); // 400 points
        series<3>(argv[1], "sample3d", 7);  // 343 points
    } catch (const std::exception& e) {
        std::fprintf(stderr, "write_sample_output: %s\n", e.what());
        return 1;
    }
    return 0;
}
