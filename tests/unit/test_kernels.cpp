// Typed tests over every smoothing kernel in 2D and 3D: normalisation on a fine lattice,
// zero gradient sum, positivity, compact support, and dW/dr against finite differences.
#include "mlsph/kernels/kernels.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace mlsph;

template <class K>
class KernelTest : public ::testing::Test {};

using AllKernels = ::testing::Types<CubicSpline<2>, WendlandC2<2>, QuinticSpline<2>, CubicSpline<3>,
                                    WendlandC2<3>, QuinticSpline<3>>;
TYPED_TEST_SUITE(KernelTest, AllKernels);

template <class K>
constexpr int dim_of = 0;
template <template <int> class K, int D>
constexpr int dim_of<K<D>> = D;

// Sums W over a lattice of spacing s centred at an offset point; the sum times s^D is the
// midpoint-rule integral, exact to O(s^2) for these smooth kernels.
template <class K>
void lattice_sums(const K& k, double s, const Vec<dim_of<K>>& centre, double& sum_w,
                  Vec<dim_of<K>>& sum_grad) {
    constexpr int D = dim_of<K>;
    const double R = k.support_radius();
    const int m = static_cast<int>(std::ceil(R / s)) + 1;
    sum_w = 0.0;
    sum_grad.setZero();
    std::array<int, 3> idx{-m, -m, -m};
    const int zmax = D == 3 ? m : -m;
    for (idx[2] = -m; idx[2] <= zmax; ++idx[2])
        for (idx[1] = -m; idx[1] <= m; ++idx[1])
            for (idx[0] = -m; idx[0] <= m; ++idx[0]) {
                Vec<D> x;
                for (int d = 0; d < D; ++d)
                    x[d] = idx[d] * s;
                const Vec<D> r = centre - x;
                sum_w += k.value(r.norm());
                sum_grad += k.gradient(r);
            }
    sum_w *= std::pow(s, D);
    sum_grad *= std::pow(s, D);
}

TYPED_TEST(KernelTest, NormalisedOnAFineLattice) {
    constexpr int D = dim_of<TypeParam>;
    const double h = 0.37;
    const TypeParam k(h);
    Vec<D> c = Vec<D>::Constant(0.0123);
    double sw = 0.0;
    Vec<D> sg;
    lattice_sums(k, h / 40.0, c, sw, sg);
    // Midpoint rule on a lattice 40 points per h: error far below 1e-4 for C2 kernels.
    EXPECT_NEAR(sw, 1.0, 1e-4);
    const double gscale = 1.0 / h; // |grad W| integrates to O(1/h)
    EXPECT_LT(sg.norm(), 1e-4 * gscale);
}

TYPED_TEST(KernelTest, PositiveInsideZeroOutside) {
    const double h = 0.5;
    const TypeParam k(h);
    const double R = k.support_radius();
    for (int s = 0; s < 1000; ++s) {
        const double r = R * s / 1000.0;
        EXPECT_GT(k.value(r), 0.0) << "r = " << r;
        EXPECT_LE(k.derivative(r), 0.0) << "r = " << r;
    }
    EXPECT_EQ(k.value(R), 0.0);
    EXPECT_EQ(k.value(1.5 * R), 0.0);
    EXPECT_EQ(k.derivative(R * 1.0001), 0.0);
    EXPECT_EQ(k.gradient(Vec<dim_of<TypeParam>>::Constant(R)).norm(), 0.0);
    EXPECT_EQ(k.gradient(Vec<dim_of<TypeParam>>::Zero()).norm(), 0.0);
}

TYPED_TEST(KernelTest, DerivativeMatchesFiniteDifference) {
    const double h = 0.8;
    const TypeParam k(h);
    const double R = k.support_radius();
    const double eps = 1e-6 * h;
    for (int s = 1; s < 200; ++s) {
        const double r = R * (s + 0.37) / 200.0; // avoid the spline knots
        if (r + eps >= R)
            continue;
        const double fd = (k.value(r + eps) - k.value(r - eps)) / (2 * eps);
        EXPECT_NEAR(k.derivative(r), fd, 1e-7 * std::abs(k.value(0.0)) / h) << "r = " << r;
    }
}

TYPED_TEST(KernelTest, GradientIsOddAndRadial) {
    constexpr int D = dim_of<TypeParam>;
    const TypeParam k(1.0);
    Vec<D> r = Vec<D>::Zero();
    r[0] = 0.3;
    r[1] = -0.4;
    const Vec<D> g = k.gradient(r);
    EXPECT_NEAR((g + k.gradient(-r)).norm(), 0.0, 1e-15);
    EXPECT_NEAR(g.dot(r) / r.norm(), k.derivative(r.norm()), 1e-14);
}

TEST(KernelDispatch, SupportFactors) {
    EXPECT_EQ(kernel_support_factor(KernelType::WendlandC2), 2.0);
    EXPECT_EQ(kernel_support_factor(KernelType::CubicSpline), 2.0);
    EXPECT_EQ(kernel_support_factor(KernelType::QuinticSpline), 3.0);
    const double r = with_kernel<2>(KernelType::QuinticSpline, 0.1,
                                    [](const auto& k) { return k.support_radius(); });
    EXPECT_DOUBLE_EQ(r, 0.3);
}

// sample() is the one evaluation the pair loops (and value(), derivative()) use: its
// dw_over_r must be the derivative of its w over r (central differences), tend to the limit of
// derivative(r)/r at r = 0, and be exactly zero at and beyond the support (the pair loops use
// dw_over_r == 0 to skip skin pairs).
TYPED_TEST(KernelTest, SampleAgreesWithValueAndDerivative) {
    const double h = 0.7;
    const TypeParam k(h);
    const double R = k.support_radius();
    const double scale = std::abs(k.derivative(0.5 * h) / (0.5 * h));
    for (int s = 1; s < 400; ++s) {
        const double r = R * s / 400.0;
        const KernelSample ks = k.sample(r);
        const double eps = 1e-6 * h;
        if (r + eps < R) {
            const double fd = (k.sample(r + eps).w - k.sample(r - eps).w) / (2 * eps);
            EXPECT_NEAR(ks.dw_over_r, fd / r, 1e-6 * scale) << "r = " << r;
        }
        EXPECT_LT(ks.dw_over_r, 0.0) << "W decreases inside the support, r = " << r;
    }
    const double tiny = 1e-7 * h;
    EXPECT_NEAR(k.sample(0.0).dw_over_r, k.derivative(tiny) / tiny, 1e-6 * scale);
    EXPECT_EQ(k.sample(0.0).w, k.value(0.0));
    for (double r : {R, R * (1 + 1e-12), 1.5 * R}) {
        EXPECT_EQ(k.sample(r).w, 0.0);
        EXPECT_EQ(k.sample(r).dw_over_r, 0.0);
    }
}
