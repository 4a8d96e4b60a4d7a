// build_scene: lattice counts, masses and volumes, wall layers on the listed sides only, a full
// kernel support at a fluid corner, polygon regions, 3D, periodic domains, and the checks (a)-(e)
// raising a CaseError that names the key. The CaseSpecs are built by hand (no case file reader).
#include "mlsph/case/case_error.hpp"
#include "mlsph/geometry/scene.hpp"
#include "mlsph/kernels/kernels.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <string>
#include <tuple>

using namespace mlsph;

namespace {

RegionSpec box_region(std::array<double, 3> lo, std::array<double, 3> hi, std::string key,
                      int line = 1) {
    RegionSpec r;
    r.shape = RegionSpec::Shape::Box;
    r.box_min = lo;
    r.box_max = hi;
    r.where = SourceRef{"case.toml", line, std::move(key)};
    return r;
}

RegionSpec polygon_region(std::vector<std::array<double, 2>> v, std::string key, int line = 1) {
    RegionSpec r;
    r.shape = RegionSpec::Shape::Polygon;
    r.polygon = std::move(v);
    r.where = SourceRef{"case.toml", line, std::move(key)};
    return r;
}

FluidSpec fluid(std::string name, double rho, RegionSpec region) {
    FluidSpec f;
    f.name = std::move(name);
    f.density = rho;
    f.regions.push_back(std::move(region));
    f.where = SourceRef{"case.toml", 1, "fluid[0]"};
    return f;
}

/// A 1 m x 2 m water column in a 4 m x 3 m tank with an open top, dx = 0.1.
CaseSpec dam_break() {
    CaseSpec s;
    s.source_file = "case.toml";
    s.dimension = 2;
    s.spacing = 0.1;
    s.kernel = KernelType::WendlandC2; // support 2h = 2.6 dx -> 3 layers
    s.h_over_dx = 1.3;
    s.walls.tank = box_region({0, 0, 0}, {4, 3, 0}, "walls.tank", 20);
    s.walls.tank_sides = {"left", "right", "bottom"};
    s.fluids.push_back(
        fluid("water", 1000.0, box_region({0, 0, 0}, {1, 2, 0}, "fluid[0].region[0]", 10)));
    return s;
}

template <int Dim>
std::int64_t key_of(const Vec<Dim>& x, double dx) {
    std::int64_t k = 0;
    for (int d = 0; d < Dim; ++d)
        k = k * 100003 + static_cast<std::int64_t>(std::llround(x[d] / dx * 2.0) + 50000);
    return k;
}

/// Runs f and returns the CaseError it throws (fails the test if it does not).
template <class F>
CaseError expect_case_error(F&& f) {
    try {
        f();
    } catch (const CaseError& e) {
        return e;
    }
    ADD_FAILURE() << "no CaseError thrown";
    return CaseError(Diagnostic{});
}

} // namespace

TEST(SceneBuilder, BoxColumnInATank) {
    const CaseSpec spec = dam_break();
    const Scene<2> sc = build_scene<2>(spec);
    ASSERT_EQ(sc.fluid_counts.size(), 1u);
    EXPECT_EQ(sc.fluid_counts[0], 200); // 10 x 20
    EXPECT_EQ(sc.wall_layers, 3);
    // Walls on the lattice: x from -3 to 42 layers (46 columns), y from -3 up to the tank top
    // (33 rows), minus the 40 x 30 interior.
    EXPECT_EQ(sc.wall_count, 46 * 33 - 40 * 30);
    EXPECT_EQ(sc.particles.size(), 200 + sc.wall_count);
    EXPECT_EQ(sc.particles.count(ParticleKind::Fluid), 200);
    EXPECT_EQ(sc.particles.count(ParticleKind::Wall), sc.wall_count);
    EXPECT_EQ(sc.fluid_count(), 200);
    EXPECT_FALSE(sc.domain.any_periodic());
    EXPECT_NEAR(sc.bounds.lo.x(), -0.25, 1e-12);
    EXPECT_NEAR(sc.bounds.lo.y(), -0.25, 1e-12);
    EXPECT_NEAR(sc.bounds.hi.x(), 4.25, 1e-12);
    EXPECT_NEAR(sc.bounds.hi.y(), 2.95, 1e-12);
    EXPECT_GT(sc.estimated_bytes, 400.0 * sc.particles.size());

    const auto& p = sc.particles;
    for (Index i = 0; i < p.size(); ++i) {
        const auto u = static_cast<std::size_t>(i);
        EXPECT_NEAR(p.volume[u], 0.01, 1e-15);
        EXPECT_NEAR(p.mass[u], 10.0, 1e-12);
        EXPECT_EQ(p.density[u], 1000.0);
        EXPECT_EQ(p.id[u], i);
        EXPECT_EQ(p.pressure[u], 0.0);
        if (i < 200) { // fluid first
            EXPECT_EQ(p.kind[u], ParticleKind::Fluid);
            EXPECT_EQ(p.fluid[u], 0);
            const Vec2d x = p.position[u];
            EXPECT_TRUE(x.x() > 0 && x.x() < 1 && x.y() > 0 && x.y() < 2);
            // half-integer lattice positions
            EXPECT_NEAR(x.x() / 0.1 - std::floor(x.x() / 0.1), 0.5, 1e-9);
            EXPECT_NEAR(x.y() / 0.1 - std::floor(x.y() / 0.1), 0.5, 1e-9);
        } else {
            EXPECT_EQ(p.kind[u], ParticleKind::Wall);
            EXPECT_EQ(p.fluid[u], -1);
            EXPECT_EQ(p.velocity[u], Vec2d::Zero());
            // outside the tank interior, below the open top
            const Vec2d x = p.position[u];
            EXPECT_TRUE(x.x() < 0 || x.x() > 4 || x.y() < 0);
            EXPECT_LT(x.y(), 3.0);
            EXPECT_LT(sc.walls.signed_distance(x), 0.0);
        }
    }
    // No duplicate positions (corners are shared by two slabs).
    std::set<std::int64_t> keys;
    for (const auto& x : p.position)
        keys.insert(key_of<2>(x, 0.1));
    EXPECT_EQ(keys.size(), p.position.size());

    // Wall geometry: three slabs of thickness 3 dx, including the corners, open at the top.
    EXPECT_EQ(sc.walls.size(), 3u);
    EXPECT_NEAR(sc.walls.signed_distance(Vec2d(0.05, 1.0)), 0.05, 1e-12);
    EXPECT_NEAR(sc.walls.signed_distance(Vec2d(3.9, 1.0)), 0.1, 1e-12);
    EXPECT_NEAR(sc.walls.signed_distance(Vec2d(2.0, 0.3)), 0.3, 1e-12);
    EXPECT_NEAR(sc.walls.signed_distance(Vec2d(-0.1, -0.1)), -0.1, 1e-12);
    EXPECT_NEAR(sc.walls.signed_distance(Vec2d(-0.1, 3.5)), 0.5, 1e-12); // above the open top
}

TEST(SceneBuilder, InitialVelocityAndSecondFluid) {
    CaseSpec spec = dam_break();
    spec.fluids[0].initial_velocity = {1.0, -2.0, 0.0};
    FluidSpec oil = fluid("oil", 800.0, box_region({1, 0, 0}, {1.5, 1, 0}, "fluid[1].region[0]"));
    spec.fluids.push_back(oil);
    const Scene<2> sc = build_scene<2>(spec);
    ASSERT_EQ(sc.fluid_counts.size(), 2u);
    EXPECT_EQ(sc.fluid_counts[0], 200);
    EXPECT_EQ(sc.fluid_counts[1], 50); // shares the face x = 1 without a shared point
    const auto& p = sc.particles;
    for (Index i = 0; i < 250; ++i) {
        const auto u = static_cast<std::size_t>(i);
        const int f = i < 200 ? 0 : 1;
        EXPECT_EQ(p.fluid[u], f);
        EXPECT_EQ(p.density[u], f == 0 ? 1000.0 : 800.0);
        EXPECT_NEAR(p.mass[u], f == 0 ? 10.0 : 8.0, 1e-12);
        EXPECT_EQ(p.velocity[u], f == 0 ? Vec2d(1, -2) : Vec2d(0, 0));
    }
    // Walls take the density of fluid 0.
    EXPECT_EQ(p.density.back(), 1000.0);
}

TEST(SceneBuilder, CornerParticleHasAFullSupport) {
    const CaseSpec spec = dam_break();
    const Scene<2> sc = build_scene<2>(spec);
    const double dx = 0.1;
    const double R = kernel_support_factor(spec.kernel) * spec.h_over_dx * dx;
    std::set<std::int64_t> occupied;
    std::set<std::int64_t> walls;
    for (Index i = 0; i < sc.particles.size(); ++i) {
        const auto k = key_of<2>(sc.particles.position[static_cast<std::size_t>(i)], dx);
        occupied.insert(k);
        if (sc.particles.kind[static_cast<std::size_t>(i)] == ParticleKind::Wall)
            walls.insert(k);
    }
    // The fluid corners at the walls: bottom-left and bottom-right of the column touch the
    // left wall and the floor; a lattice point at the right bottom corner of the tank as well.
    for (const Vec2d c : {Vec2d(0.05, 0.05), Vec2d(0.05, 1.95), Vec2d(0.95, 0.05)}) {
        int wall_neighbours = 0;
        const int m = static_cast<int>(std::ceil(R / dx));
        for (int i = -m; i <= m; ++i)
            for (int j = -m; j <= m; ++j) {
                const Vec2d off(i * dx, j * dx);
                if (off.norm() >= R)
                    continue;
                const Vec2d y = c + off;
                const bool in_tank_air = y.x() > 1.0 || y.y() > 2.0; // outside the column
                const auto k = key_of<2>(y, dx);
                if (in_tank_air && y.x() > 0 && y.y() > 0)
                    continue; // air inside the tank: no particle expected
                EXPECT_TRUE(occupied.count(k))
                    << "no particle at " << y.transpose() << " in the support of " << c.transpose();
                wall_neighbours += walls.count(k) ? 1 : 0;
            }
        EXPECT_GT(wall_neighbours, 0);
    }
    // In every direction out of the bottom-left corner particle there is a wall particle within
    // the support.
    const Vec2d c(0.05, 0.05);
    for (const Vec2d dir :
         {Vec2d(-1, 0), Vec2d(0, -1), Vec2d(-1, -1), Vec2d(-1, 1), Vec2d(1, -1)}) {
        bool found = false;
        for (Index i = 0; i < sc.particles.size() && !found; ++i) {
            const auto u = static_cast<std::size_t>(i);
            if (sc.particles.kind[u] != ParticleKind::Wall)
                continue;
            const Vec2d r = sc.particles.position[u] - c;
            found = r.norm() < R && r.normalized().dot(dir.normalized()) > 0.99;
        }
        EXPECT_TRUE(found) << "no wall particle towards " << dir.transpose();
    }
}

TEST(SceneBuilder, ExplicitLayersAndTopWall) {
    CaseSpec spec = dam_break();
    spec.walls.layers = 2;
    spec.walls.tank_sides = {"left", "right", "bottom", "top"};
    const Scene<2> sc = build_scene<2>(spec);
    EXPECT_EQ(sc.wall_layers, 2);
    EXPECT_EQ(sc.wall_count, 44 * 34 - 40 * 30);
    EXPECT_NEAR(sc.bounds.hi.y(), 3.15, 1e-12);
    EXPECT_EQ(sc.walls.size(), 4u);
    EXPECT_NEAR(sc.walls.signed_distance(Vec2d(2.0, 2.9)), 0.1, 1e-12);

    // Only the bottom: no particle left of x = 0 or right of x = 4.
    spec.walls.tank_sides = {"bottom"};
    const Scene<2> b = build_scene<2>(spec);
    EXPECT_EQ(b.wall_count, 40 * 2);
    for (Index i = b.fluid_count(); i < b.particles.size(); ++i) {
        const Vec2d x = b.particles.position[static_cast<std::size_t>(i)];
        EXPECT_TRUE(x.x() > 0 && x.x() < 4 && x.y() < 0);
    }
}

TEST(SceneBuilder, TrianglePolygonRegion) {
    CaseSpec spec = dam_break();
    spec.spacing = 0.02;
    const std::vector<std::array<double, 2>> tri{{0.0, 0.0}, {0.31, 0.97}, {1.23, 0.0}}; // cw
    spec.fluids[0].regions = {polygon_region(tri, "fluid[0].region[0]")};
    const Scene<2> sc = build_scene<2>(spec);
    const double area = 0.5 * 1.23 * 0.97;
    const double expected = area / (0.02 * 0.02);
    EXPECT_NEAR(sc.fluid_counts[0], expected, 0.03 * expected);
    // All points inside the triangle (barycentric signs).
    auto cross = [](const Vec2d& a, const Vec2d& b, const Vec2d& p) {
        return (b - a).x() * (p - a).y() - (b - a).y() * (p - a).x();
    };
    const Vec2d A(0.0, 0.0), B(1.23, 0.0), C(0.31, 0.97);
    for (Index i = 0; i < sc.fluid_counts[0]; ++i) {
        const Vec2d x = sc.particles.position[static_cast<std::size_t>(i)];
        EXPECT_GT(cross(A, B, x), 0.0);
        EXPECT_GT(cross(B, C, x), 0.0);
        EXPECT_GT(cross(C, A, x), 0.0);
    }
}

TEST(SceneBuilder, ConcavePolygonHasExactlyTheLatticePointsOfABruteForceScan) {
    // The builder scans a polygon row by row between its outermost edge crossings; a crossing
    // number test of every lattice point of the bounding box, at the same tie-break offset
    // (docs/geometry.md), must find the same points, in the same order.
    CaseSpec spec = dam_break();
    spec.walls.tank.reset();
    spec.spacing = 0.05;
    const std::vector<std::array<double, 2>> v{{0.0, 0.0},  {2.0, 0.0}, {2.0, 1.5}, {1.5, 1.5},
                                               {1.52, 0.4}, {0.5, 0.4}, {0.8, 1.5}, {0.1, 1.7}};
    spec.fluids[0].regions = {polygon_region(v, "fluid[0].region[0]")};
    const Scene<2> sc = build_scene<2>(spec);
    const double dx = spec.spacing;
    const Vec2d delta(1e-7 * dx, 1e-7 * dx * 0.6180339887498949);
    auto inside = [&](const Vec2d& p) {
        bool in = false;
        for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++)
            if ((v[i][1] > p.y()) != (v[j][1] > p.y()) &&
                p.x() < (v[j][0] - v[i][0]) * (p.y() - v[i][1]) / (v[j][1] - v[i][1]) + v[i][0])
                in = !in;
        return in;
    };
    std::vector<Vec2d> expected;
    for (int j = -2; j < 40; ++j)
        for (int i = -2; i < 45; ++i) {
            const Vec2d x((i + 0.5) * dx, (j + 0.5) * dx);
            if (inside(x + delta))
                expected.push_back(x);
        }
    ASSERT_EQ(sc.fluid_counts[0], static_cast<Index>(expected.size()));
    for (std::size_t k = 0; k < expected.size(); ++k)
        EXPECT_LT((sc.particles.position[k] - expected[k]).norm(), 1e-12 * dx) << k;
}

TEST(SceneBuilder, ThinSlantedPolygonCostsItsOwnPoints) {
    // A strip 0.03 m wide along the diagonal of a 300 m square: about 1.3e5 points in a bounding
    // box of 9e8 lattice points, which a scan of the box takes minutes over.
    CaseSpec spec = dam_break();
    spec.walls.tank.reset();
    spec.spacing = 0.01;
    spec.fluids[0].regions = {polygon_region(
        {{0.0, 0.0}, {0.03, 0.0}, {300.0, 299.97}, {300.0, 300.0}, {299.97, 300.0}, {0.0, 0.03}},
        "fluid[0].region[0]")};
    const Scene<2> sc = build_scene<2>(spec);
    const double area = 300.0 * 300.0 - 299.97 * 299.97; // the square less two triangles
    EXPECT_NEAR(sc.fluid_counts[0], area / 1e-4, 0.01 * area / 1e-4);
}

TEST(SceneBuilderErrors, HugeTankIsRefusedBeforeItsWallsAreListed) {
    CaseSpec spec = dam_break();
    spec.walls.tank = box_region({0, 0, 0}, {1e7, 3, 0}, "walls.tank", 20);
    const CaseError e = expect_case_error([&] { build_scene<2>(spec); });
    EXPECT_NE(std::string(e.what()).find("particles.spacing = 0.1: the case needs an estimated"),
              std::string::npos)
        << e.what();
    for (double far : {1e30, 1e300}) {
        spec.walls.tank = box_region({0, 0, 0}, {far, 3, 0}, "walls.tank", 20);
        const CaseError f = expect_case_error([&] { build_scene<2>(spec); });
        EXPECT_NE(std::string(f.what()).find("particles.spacing"), std::string::npos) << f.what();
    }
    spec = dam_break();
    spec.walls.layers = 2000000000;
    const CaseError g = expect_case_error([&] { build_scene<2>(spec); });
    EXPECT_NE(std::string(g.what()).find("particles.spacing"), std::string::npos) << g.what();
    spec = dam_break();
    spec.fluids[0].regions = {box_region({0, 0, 0}, {1, 1e30, 0}, "fluid[0].region[0]", 10)};
    spec.walls.tank = box_region({0, 0, 0}, {4, 3, 0}, "walls.tank", 20);
    expect_case_error([&] { build_scene<2>(spec); });
    spec.fluids[0].regions = {polygon_region({{0, 0}, {1, 0}, {0.5, 1e300}}, "fluid[0].region[0]")};
    expect_case_error([&] { build_scene<2>(spec); });
}

TEST(SceneBuilder, PolygonBoundaryThroughLatticePointsIsNotAmbiguous) {
    // The diagonal x + y = 1 passes through lattice points; the two triangles of the unit
    // square must share them out without overlap or gap.
    CaseSpec spec = dam_break();
    spec.fluids[0].regions = {
        polygon_region({{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}}, "fluid[0].region[0]")};
    spec.fluids.push_back(fluid(
        "oil", 900.0, polygon_region({{1.0, 0.0}, {1.0, 1.0}, {0.0, 1.0}}, "fluid[1].region[0]")));
    const Scene<2> sc = build_scene<2>(spec);
    EXPECT_EQ(sc.fluid_counts[0] + sc.fluid_counts[1], 100);
    EXPECT_NEAR(sc.fluid_counts[0], 50, 5);

    // Two regions of one fluid may overlap: the union is taken.
    CaseSpec u = dam_break();
    u.fluids[0].regions.push_back(box_region({0.5, 0, 0}, {1.5, 1, 0}, "fluid[0].region[1]"));
    const Scene<2> su = build_scene<2>(u);
    EXPECT_EQ(su.fluid_counts[0], 200 + 50);
}

TEST(SceneBuilder, ObstacleIsFilledWithWallParticles) {
    CaseSpec spec = dam_break();
    spec.walls.obstacles.push_back(box_region({2.0, 0.0, 0}, {2.4, 0.5, 0}, "walls.obstacle[0]"));
    spec.walls.obstacles.push_back(
        polygon_region({{3.0, 0.0}, {4.0, 0.0}, {4.0, 1.0}}, "walls.obstacle[1]"));
    // A fluid touching the box obstacle on a cell face is fine.
    spec.fluids[0].regions.push_back(box_region({1.5, 0, 0}, {2.0, 0.5, 0}, "fluid[0].region[1]"));
    const Scene<2> sc = build_scene<2>(spec);
    const Index tank_walls = 46 * 33 - 40 * 30;
    // Box: 4 x 5 points; triangle on and below the diagonal y = x - 3: 55 (the tie-break puts
    // the lattice points on the diagonal inside this triangle).
    EXPECT_EQ(sc.wall_count, tank_walls + 20 + 55);
    EXPECT_EQ(sc.walls.size(), 5u);
    EXPECT_NEAR(sc.walls.signed_distance(Vec2d(2.2, 0.6)), 0.1, 1e-12);
    EXPECT_NEAR(sc.walls.signed_distance(Vec2d(3.0, 1.0)), std::sqrt(0.5), 1e-12);
}

TEST(SceneBuilder, JitterMovesFluidParticlesWithinTheBallReproducibly) {
    CaseSpec spec = dam_break();
    const Scene<2> lattice = build_scene<2>(spec);
    spec.jitter = 0.3;
    spec.jitter_seed = 7;
    const Scene<2> a = build_scene<2>(spec);
    const Scene<2> b = build_scene<2>(spec);
    spec.jitter_seed = 8;
    const Scene<2> c = build_scene<2>(spec);
    ASSERT_EQ(a.particles.size(), lattice.particles.size());
    ASSERT_EQ(a.wall_count, lattice.wall_count);
    const Index nf = a.fluid_count();
    ASSERT_EQ(nf, 200);
    const double dx = spec.spacing;
    double max_shift = 0.0;
    Vec2d mean = Vec2d::Zero();
    Index differ_by_seed = 0;
    for (Index i = 0; i < a.particles.size(); ++i) {
        const auto iu = static_cast<std::size_t>(i);
        const Vec2d d = a.particles.position[iu] - lattice.particles.position[iu];
        EXPECT_EQ(a.particles.position[iu], b.particles.position[iu])
            << "same seed, particle " << i;
        if (i >= nf) {
            EXPECT_EQ(d.norm(), 0.0) << "wall particle " << i << " moved";
            continue;
        }
        EXPECT_LE(d.norm(), 0.3 * dx * (1 + 1e-12)) << "particle " << i;
        max_shift = std::max(max_shift, d.norm());
        mean += d / static_cast<double>(nf);
        differ_by_seed += a.particles.position[iu] != c.particles.position[iu];
        EXPECT_GT(a.walls.signed_distance(a.particles.position[iu]), (0.5 - 0.3) * dx * (1 - 1e-9));
    }
    // Uniform in the ball: P(|d| < 0.2 dx) = (0.2 / 0.3)^2 per particle, so all 200 below that
    // has probability 1e-70; the mean of 200 offsets has a standard deviation of
    // 0.3 dx / (2 sqrt(200)) = 0.011 dx per component (5 sigma below).
    EXPECT_GT(max_shift, 0.2 * dx);
    EXPECT_LT(mean.norm(), 0.055 * dx);
    EXPECT_EQ(differ_by_seed, nf);
    // Neighbours on the lattice are dx apart and each moves at most 0.3 dx.
    double closest = std::numeric_limits<double>::infinity();
    for (Index i = 0; i < nf; ++i)
        for (Index j = i + 1; j < nf; ++j)
            closest = std::min(closest, (a.particles.position[static_cast<std::size_t>(i)] -
                                         a.particles.position[static_cast<std::size_t>(j)])
                                            .norm());
    EXPECT_GE(closest, (1.0 - 2 * 0.3) * dx * (1 - 1e-12));
    EXPECT_LT(closest, 0.9 * dx);
}

TEST(SceneBuilder, JitterWrapsAPeriodicDirection) {
    CaseSpec spec = dam_break();
    spec.walls.tank = box_region({0, 0, 0}, {1, 3, 0}, "walls.tank", 20);
    RegionSpec box = box_region({0, 0, 0}, {1, 3, 0}, "domain");
    spec.domain.box = box;
    spec.domain.periodic = {true, false, false};
    spec.jitter = 0.45;
    const Scene<2> sc = build_scene<2>(spec);
    for (Index i = 0; i < sc.fluid_count(); ++i) {
        const double x = sc.particles.position[static_cast<std::size_t>(i)][0];
        EXPECT_GE(x, 0.0);
        EXPECT_LT(x, 1.0);
    }
}

TEST(SceneBuilder, Box3DInA3DTank) {
    CaseSpec spec;
    spec.source_file = "case3.toml";
    spec.dimension = 3;
    spec.spacing = 0.1;
    spec.gravity = {0, -9.81, 0};
    spec.walls.tank = box_region({0, 0, 0}, {1, 1, 1}, "walls.tank");
    spec.walls.tank_sides = {"left", "right", "bottom", "back", "front"};
    spec.fluids.push_back(fluid("water", 1000.0, box_region({0, 0, 0}, {0.5, 0.4, 1}, "r")));
    const Scene<3> sc = build_scene<3>(spec);
    EXPECT_EQ(sc.fluid_counts[0], 5 * 4 * 10);
    EXPECT_EQ(sc.wall_layers, 3);
    EXPECT_EQ(sc.wall_count, 16 * 13 * 16 - 10 * 10 * 10);
    EXPECT_EQ(sc.walls.size(), 5u);
    for (Index i = 0; i < 200; ++i) {
        EXPECT_NEAR(sc.particles.volume[static_cast<std::size_t>(i)], 1e-3, 1e-15);
        EXPECT_NEAR(sc.particles.mass[static_cast<std::size_t>(i)], 1.0, 1e-12);
    }
    EXPECT_NEAR(sc.bounds.lo.z(), -0.25, 1e-12);
    EXPECT_NEAR(sc.bounds.hi.z(), 1.25, 1e-12);
    EXPECT_NEAR(sc.bounds.hi.y(), 0.95, 1e-12);
    EXPECT_NEAR(sc.walls.signed_distance(Vec3d(0.5, 0.5, 0.95)), 0.05, 1e-12);
    const auto est = estimate_scene<3>(spec);
    EXPECT_NEAR(est.particles, 200 + sc.wall_count, 1e-6);
    EXPECT_NEAR(est.neighbours, 4.0 / 3.0 * std::numbers::pi * 2.6 * 2.6 * 2.6, 1e-9);
}

TEST(SceneBuilder, PeriodicChannelHasNoWallsInThePeriodicDirection) {
    CaseSpec spec = dam_break();
    spec.walls.tank = box_region({0, 0, 0}, {2, 1, 0}, "walls.tank");
    spec.walls.tank_sides = {"left", "right", "bottom", "top"};
    spec.domain.box = box_region({0, 0, 0}, {2, 1, 0}, "domain.box");
    spec.domain.periodic = {true, false, false};
    spec.fluids[0].regions = {box_region({0, 0, 0}, {2, 1, 0}, "fluid[0].region[0]")};
    const Scene<2> sc = build_scene<2>(spec);
    EXPECT_TRUE(sc.domain.periodic[0]);
    EXPECT_FALSE(sc.domain.periodic[1]);
    EXPECT_EQ(sc.domain.box.hi, Vec2d(2, 1));
    EXPECT_EQ(sc.fluid_counts[0], 200);
    EXPECT_EQ(sc.wall_count, 20 * 3 * 2);
    EXPECT_EQ(sc.walls.size(), 2u);
    for (const auto& x : sc.particles.position) {
        EXPECT_GT(x.x(), 0.0);
        EXPECT_LT(x.x(), 2.0);
    }
    // Near the seam the slabs still bound the fluid.
    EXPECT_NEAR(sc.walls.signed_distance(Vec2d(0.01, 0.05)), 0.05, 1e-12);
    EXPECT_NEAR(sc.walls.signed_distance(Vec2d(1.99, 0.95)), 0.05, 1e-12);

    // (d) a fluid point outside the periodic box.
    spec.fluids[0].regions = {box_region({0, 0, 0}, {2.5, 0.5, 0}, "fluid[0].region[0]")};
    const CaseError e = expect_case_error([&] { build_scene<2>(spec); });
    EXPECT_NE(std::string(e.what()).find("fluid outside every wall"), std::string::npos)
        << e.what();
    EXPECT_EQ(e.diagnostics().at(0).key, "fluid[0].region[0]");

    // A periodic length that is not a whole number of spacings is refused.
    spec.fluids[0].regions = {box_region({0, 0, 0}, {1, 0.5, 0}, "fluid[0].region[0]")};
    spec.domain.box = box_region({0, 0, 0}, {2.05, 1, 0}, "domain.box");
    const CaseError p = expect_case_error([&] { build_scene<2>(spec); });
    EXPECT_EQ(p.diagnostics().at(0).key, "domain.box");
}

TEST(SceneBuilderErrors, A_TooMuchMemoryNamesTheSpacing) {
    CaseSpec spec = dam_break();
    spec.max_memory_gib = 1e-4; // ~ 0.1 MB; the case needs ~ 0.5 MB
    const CaseError e = expect_case_error([&] { build_scene<2>(spec); });
    EXPECT_EQ(e.diagnostics().at(0).key, "particles.spacing");
    EXPECT_EQ(e.diagnostics().at(0).file, "case.toml");
    EXPECT_NE(std::string(e.what()).find("GiB"), std::string::npos) << e.what();
    spec.max_memory_gib = 1e-2;
    EXPECT_NO_THROW(build_scene<2>(spec));
    const auto est = estimate_scene<2>(spec);
    EXPECT_NEAR(est.particles, 200 + 46 * 33 - 40 * 30, 1e-6);
    EXPECT_NEAR(est.bytes_per_particle, 400 + 40 * std::numbers::pi * 2.6 * 2.6, 1e-9);
}

TEST(SceneBuilderErrors, B_TwoFluidsOnOnePointNameBothRegions) {
    CaseSpec spec = dam_break();
    spec.fluids.push_back(
        fluid("oil", 800.0, box_region({0.5, 1.5, 0}, {1.5, 2.5, 0}, "fluid[1].region[0]", 33)));
    const CaseError e = expect_case_error([&] { build_scene<2>(spec); });
    const std::string w = e.what();
    EXPECT_NE(w.find("fluid[0].region[0]"), std::string::npos) << w;
    EXPECT_NE(w.find("fluid[1].region[0]"), std::string::npos) << w;
    EXPECT_EQ(e.diagnostics().at(0).line, 33);
    EXPECT_EQ(w.rfind("case.toml:33: fluid[1].region[0]", 0), 0u) << w;
}

TEST(SceneBuilderErrors, C_FluidInsideAnObstacle) {
    CaseSpec spec = dam_break();
    spec.walls.obstacles.push_back(box_region({0.5, 0.0, 0}, {0.7, 0.5, 0}, "walls.obstacle[0]"));
    const CaseError e = expect_case_error([&] { build_scene<2>(spec); });
    EXPECT_EQ(e.diagnostics().at(0).key, "fluid[0].region[0]");
    EXPECT_NE(std::string(e.what()).find("overlaps a wall"), std::string::npos) << e.what();

    // Closer than dx/2 to a slanted obstacle surface also counts.
    CaseSpec s2 = dam_break();
    s2.walls.obstacles.push_back(
        polygon_region({{1.0, 0.0}, {2.0, 0.0}, {1.0, 1.2}}, "walls.obstacle[0]"));
    // (1.35, 0.85) is outside the obstacle but 0.045 < dx/2 from its slanted face.
    s2.fluids[0].regions = {box_region({1.3, 0.8, 0}, {1.8, 1.0, 0}, "fluid[0].region[0]")};
    const CaseError e2 = expect_case_error([&] { build_scene<2>(s2); });
    EXPECT_EQ(e2.diagnostics().at(0).key, "fluid[0].region[0]");
}

TEST(SceneBuilderErrors, D_FluidOutsideTheTank) {
    CaseSpec spec = dam_break();
    spec.fluids[0].regions = {box_region({-0.5, 0, 0}, {1, 2, 0}, "fluid[0].region[0]", 12)};
    const CaseError e = expect_case_error([&] { build_scene<2>(spec); });
    EXPECT_NE(std::string(e.what()).find("fluid outside every wall"), std::string::npos)
        << e.what();
    EXPECT_EQ(e.diagnostics().at(0).key, "fluid[0].region[0]");
    EXPECT_EQ(e.diagnostics().at(0).line, 12);

    // Above the open top is allowed (no wall in that direction).
    CaseSpec top = dam_break();
    top.fluids[0].regions = {box_region({1, 2.5, 0}, {2, 3.5, 0}, "fluid[0].region[0]")};
    EXPECT_EQ(build_scene<2>(top).fluid_counts[0], 100);
}

TEST(SceneBuilderErrors, E_RegionThinnerThanTheSpacing) {
    CaseSpec spec = dam_break();
    // [0, 0.05] in y holds no half-integer lattice point (0.05 is on its top boundary).
    spec.fluids[0].regions = {box_region({0, 0, 0}, {1, 0.05, 0}, "fluid[0].region[0]", 7)};
    const CaseError e = expect_case_error([&] { build_scene<2>(spec); });
    EXPECT_EQ(e.diagnostics().at(0).key, "fluid[0].region[0]");
    EXPECT_NE(std::string(e.what()).find("no lattice point"), std::string::npos) << e.what();

    CaseSpec none = dam_break();
    none.fluids[0].regions.clear();
    EXPECT_THROW(build_scene<2>(none), CaseError);
}

TEST(SceneBuilderErrors, OtherInputErrors) {
    CaseSpec spec = dam_break();
    spec.walls.tank_sides = {"left", "ceiling"};
    EXPECT_EQ(expect_case_error([&] { build_scene<2>(spec); }).diagnostics().at(0).key,
              "walls.sides");
    CaseSpec dim = dam_break();
    EXPECT_EQ(expect_case_error([&] { build_scene<3>(dim); }).diagnostics().at(0).key, "dimension");
    CaseSpec bad = dam_break();
    bad.fluids[0].regions = {
        polygon_region({{0.0, 0.0}, {1.0, 1.0}, {1.0, 0.0}, {0.0, 1.0}}, "fluid[0].region[0]")};
    EXPECT_EQ(expect_case_error([&] { build_scene<2>(bad); }).diagnostics().at(0).key,
              "fluid[0].region[0]");
}
