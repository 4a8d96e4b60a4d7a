// WallGeometry: exact signed distances of boxes and polygons, outward normals, the union, and the
// push-out (to exactly `margin`, untouched when far, corners where two slabs meet).
#include "mlsph/geometry/wall_geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace mlsph;

namespace {

constexpr double tol = 1e-12;

WallGeometry<2> unit_square() {
    WallGeometry<2> g;
    g.add_box(Vec2d(0, 0), Vec2d(1, 1));
    return g;
}

WallGeometry<2> triangle(bool clockwise) {
    WallGeometry<2> g;
    if (clockwise)
        g.add_polygon({Vec2d(0, 0), Vec2d(0, 2), Vec2d(2, 0)});
    else
        g.add_polygon({Vec2d(0, 0), Vec2d(2, 0), Vec2d(0, 2)});
    return g;
}

void expect_vec_near(const Vec2d& a, const Vec2d& b, double t = tol) {
    EXPECT_NEAR(a.x(), b.x(), t);
    EXPECT_NEAR(a.y(), b.y(), t);
}

} // namespace

TEST(WallGeometry, EmptyIsFarAndNeverPushes) {
    WallGeometry<2> g;
    EXPECT_TRUE(g.empty());
    EXPECT_TRUE(std::isinf(g.signed_distance(Vec2d(0, 0))));
    Vec2d x(0.3, 0.4);
    EXPECT_FALSE(g.push_out(x, 0.1));
    EXPECT_EQ(x, Vec2d(0.3, 0.4));
    EXPECT_EQ(g.outward_normal(x), Vec2d::Zero());
}

TEST(WallGeometry, BoxSignedDistanceIsExact) {
    const auto g = unit_square();
    EXPECT_FALSE(g.empty());
    EXPECT_NEAR(g.signed_distance(Vec2d(0.5, 0.5)), -0.5, tol);
    EXPECT_NEAR(g.signed_distance(Vec2d(0.2, 0.5)), -0.2, tol);
    EXPECT_NEAR(g.signed_distance(Vec2d(0.5, 0.9)), -0.1, tol);
    EXPECT_NEAR(g.signed_distance(Vec2d(2.0, 0.5)), 1.0, tol);
    EXPECT_NEAR(g.signed_distance(Vec2d(0.5, -0.25)), 0.25, tol);
    EXPECT_NEAR(g.signed_distance(Vec2d(2.0, 2.0)), std::sqrt(2.0), tol);
    EXPECT_NEAR(g.signed_distance(Vec2d(-3.0, -4.0)), 5.0, tol);
    EXPECT_NEAR(g.signed_distance(Vec2d(1.0, 0.5)), 0.0, tol);
}

TEST(WallGeometry, BoxNormalsPointIntoTheFluid) {
    const auto g = unit_square();
    expect_vec_near(g.outward_normal(Vec2d(2.0, 0.5)), Vec2d(1, 0));
    expect_vec_near(g.outward_normal(Vec2d(0.5, -1.0)), Vec2d(0, -1));
    expect_vec_near(g.outward_normal(Vec2d(0.2, 0.5)), Vec2d(-1, 0)); // inside, nearest face x=0
    expect_vec_near(g.outward_normal(Vec2d(0.5, 0.95)), Vec2d(0, 1));
    expect_vec_near(g.outward_normal(Vec2d(2.0, 2.0)), Vec2d(1, 1) / std::sqrt(2.0));
    Vec2d n;
    EXPECT_NEAR(g.distance_and_normal(Vec2d(-0.5, 0.5), n), 0.5, tol);
    expect_vec_near(n, Vec2d(-1, 0));
}

TEST(WallGeometry, Box3D) {
    WallGeometry<3> g;
    g.add_box(Vec3d(0, 0, 0), Vec3d(1, 2, 3));
    EXPECT_NEAR(g.signed_distance(Vec3d(0.5, 1.0, 0.1)), -0.1, tol);
    EXPECT_NEAR(g.signed_distance(Vec3d(2.0, 3.0, 5.0)), std::sqrt(1.0 + 1.0 + 4.0), tol);
    EXPECT_NEAR(g.signed_distance(Vec3d(0.5, 1.0, 3.5)), 0.5, tol);
    const Vec3d n = g.outward_normal(Vec3d(0.5, 1.0, 0.1));
    EXPECT_NEAR(n.z(), -1.0, tol);
    EXPECT_NEAR(n.head<2>().norm(), 0.0, tol);
    Vec3d x(0.5, 1.9, 1.5);
    EXPECT_TRUE(g.push_out(x, 0.05));
    EXPECT_NEAR(x.y(), 2.05, tol);
    EXPECT_NEAR(g.signed_distance(x), 0.05, tol);
}

TEST(WallGeometry, PolygonSignedDistanceIsExactInEitherOrientation) {
    for (bool cw : {false, true}) {
        const auto g = triangle(cw);
        EXPECT_NEAR(g.signed_distance(Vec2d(0.5, 0.5)), -0.5, tol);
        EXPECT_NEAR(g.signed_distance(Vec2d(0.1, 1.0)), -0.1, tol);
        EXPECT_NEAR(g.signed_distance(Vec2d(0.9, 0.9)), -(2.0 - 1.8) / std::sqrt(2.0), tol);
        EXPECT_NEAR(g.signed_distance(Vec2d(1.5, 1.5)), 1.0 / std::sqrt(2.0), tol);
        EXPECT_NEAR(g.signed_distance(Vec2d(3.0, 0.0)), 1.0, tol); // nearest: vertex (2,0)
        EXPECT_NEAR(g.signed_distance(Vec2d(-1.0, -1.0)), std::sqrt(2.0), tol);
        EXPECT_NEAR(g.signed_distance(Vec2d(1.0, -0.5)), 0.5, tol);
        expect_vec_near(g.outward_normal(Vec2d(1.5, 1.5)), Vec2d(1, 1) / std::sqrt(2.0));
        expect_vec_near(g.outward_normal(Vec2d(0.4, 0.5)), Vec2d(-1, 0));
        expect_vec_near(g.outward_normal(Vec2d(1.0, 0.2)), Vec2d(0, -1));
        expect_vec_near(g.outward_normal(Vec2d(1.0, 1.0)), Vec2d(1, 1) / std::sqrt(2.0)); // on
        expect_vec_near(g.outward_normal(Vec2d(3.0, -1.0)), Vec2d(1, -1) / std::sqrt(2.0));
    }
}

TEST(WallGeometry, NonConvexPolygonUsesTheCrossingNumber) {
    // An L: the notch [1,2]x[1,2] is outside.
    WallGeometry<2> g;
    g.add_polygon({Vec2d(0, 0), Vec2d(2, 0), Vec2d(2, 1), Vec2d(1, 1), Vec2d(1, 2), Vec2d(0, 2)});
    EXPECT_NEAR(g.signed_distance(Vec2d(1.6, 1.5)), 0.5, tol);
    EXPECT_NEAR(g.signed_distance(Vec2d(1.5, 1.6)), 0.5, tol);
    EXPECT_NEAR(g.signed_distance(Vec2d(0.5, 1.5)), -0.5, tol);
    EXPECT_NEAR(g.signed_distance(Vec2d(1.5, 0.5)), -0.5, tol);
    EXPECT_NEAR(g.signed_distance(Vec2d(1.0, 1.0)), 0.0, tol);
    EXPECT_NEAR(g.signed_distance(Vec2d(1.5, 1.0)), 0.0, tol); // the horizontal edge's y level
    EXPECT_NEAR(g.signed_distance(Vec2d(1.2, 1.3)), 0.2, tol);
    EXPECT_NEAR(g.signed_distance(Vec2d(0.9, 0.9)), -std::sqrt(0.02), tol); // reentrant corner
    EXPECT_NEAR(g.signed_distance(Vec2d(1.5, 0.9)), -0.1, tol);
}

TEST(WallGeometry, UnionIsTheMinimum) {
    WallGeometry<2> g;
    g.add_box(Vec2d(0, 0), Vec2d(1, 1));
    g.add_box(Vec2d(3, 0), Vec2d(4, 1));
    g.add_polygon({Vec2d(0, 3), Vec2d(1, 3), Vec2d(0.5, 4)});
    EXPECT_EQ(g.size(), 3u);
    EXPECT_NEAR(g.signed_distance(Vec2d(2.0, 0.5)), 1.0, tol);
    EXPECT_NEAR(g.signed_distance(Vec2d(2.5, 0.5)), 0.5, tol);
    expect_vec_near(g.outward_normal(Vec2d(2.5, 0.5)), Vec2d(-1, 0));
    EXPECT_NEAR(g.signed_distance(Vec2d(0.5, 2.5)), 0.5, tol);
    expect_vec_near(g.outward_normal(Vec2d(0.5, 2.5)), Vec2d(0, -1));
    const Box<2> b = g.bounding_box();
    expect_vec_near(b.lo, Vec2d(0, 0));
    expect_vec_near(b.hi, Vec2d(4, 4));
}

TEST(WallGeometry, PushOutMovesToExactlyTheMargin) {
    const auto g = unit_square();
    const double m = 0.05;
    Vec2d x(0.9, 0.5); // inside, nearest face x = 1
    EXPECT_TRUE(g.push_out(x, m));
    expect_vec_near(x, Vec2d(1.05, 0.5));
    EXPECT_NEAR(g.signed_distance(x), m, tol);

    Vec2d y(0.5, 1.01); // outside but closer than the margin
    EXPECT_TRUE(g.push_out(y, m));
    expect_vec_near(y, Vec2d(0.5, 1.05));

    Vec2d c(1.01, 1.02); // near the corner: radially away from it
    EXPECT_TRUE(g.push_out(c, m));
    EXPECT_NEAR((c - Vec2d(1, 1)).norm(), m, tol);
    expect_vec_near((c - Vec2d(1, 1)).normalized(), Vec2d(1, 2).normalized());

    Vec2d far(1.5, 0.5);
    EXPECT_FALSE(g.push_out(far, m));
    EXPECT_EQ(far, Vec2d(1.5, 0.5));
    Vec2d at_margin(1.05, 0.5);
    EXPECT_FALSE(g.push_out(at_margin, m));
}

TEST(WallGeometry, PushOutOfAPolygon) {
    const auto g = triangle(false);
    const double m = 0.01;
    Vec2d x(0.9, 0.9); // inside, nearest: the hypotenuse
    EXPECT_TRUE(g.push_out(x, m));
    EXPECT_NEAR(g.signed_distance(x), m, tol);
    expect_vec_near(x, Vec2d(1, 1) + m * Vec2d(1, 1) / std::sqrt(2.0));
    Vec2d v(2.0, -0.005); // just below the vertex (2,0)
    EXPECT_TRUE(g.push_out(v, m));
    EXPECT_NEAR(g.signed_distance(v), m, tol);
}

TEST(WallGeometry, PushOutOfACornerWhereTwoSlabsMeet) {
    // A tank's left and bottom wall slabs overlapping in the corner square.
    WallGeometry<2> g;
    g.add_box(Vec2d(-0.3, -0.3), Vec2d(0.0, 2.0)); // left
    g.add_box(Vec2d(-0.3, -0.3), Vec2d(3.0, 0.0)); // bottom
    const double m = 0.05;
    for (const Vec2d start : {Vec2d(-0.01, -0.02), Vec2d(-0.02, -0.01), Vec2d(0.01, 0.02),
                              Vec2d(-0.05, 0.01), Vec2d(0.01, -0.04)}) {
        Vec2d x = start;
        EXPECT_TRUE(g.push_out(x, m));
        EXPECT_GE(g.signed_distance(x), m * (1 - 1e-9)) << start.transpose();
        expect_vec_near(x, Vec2d(m, m));
    }
    // Into one slab only, far from the corner: only that coordinate changes.
    Vec2d y(-0.02, 1.0);
    EXPECT_TRUE(g.push_out(y, m));
    expect_vec_near(y, Vec2d(m, 1.0));
}
