// Uses the installed headers and library: builds a small particle set, its neighbour table and
// MLS shape functions, and checks partition of unity. Exit code 0 means the package works.
#include <mlsph/mlsph.hpp>

#include <cmath>
#include <cstdio>

int main() {
    using namespace mlsph;
    ParticleSet<2> ps;
    const double dx = 0.1;
    for (int i = 0; i < 10; ++i)
        for (int j = 0; j < 10; ++j)
            ps.add(Vec2d(i * dx, j * dx), Vec2d::Zero(), dx * dx * 1000, dx * dx, 0,
                   ParticleKind::Fluid);
    const WendlandC2<2> kernel(1.3 * dx);
    NeighborSearch<2> search(kernel.support_radius());
    NeighborTable table;
    search.build(ps.position, table);
    MlsShapeFunctions<2> mls;
    mls.compute(kernel, ps.position, ps.volume, table, MlsSettings{});
    double worst = 0.0;
    for (Index i = 0; i < ps.size(); ++i) {
        double s = 0.0;
        for (PairIndex p = table.begin(i); p < table.end(i); ++p)
            s += mls.N[p];
        worst = std::max(worst, std::abs(s - 1.0));
    }
    std::printf("mlsph %s: partition of unity error %.3g\n", version_string, worst);
    return worst < 1e-12 ? 0 : 1;
}
