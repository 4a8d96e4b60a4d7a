// MLS shape functions (Cueto-Felgueroso et al., eqs. (1)-(7)) on disordered particle sets with
// truncated supports (box edges act as free surfaces and corners, plus a set with wall layers):
// reproduction of constant and linear fields, the identities sum N = 1, sum grad N = 0,
// sum x_j (x) grad N_j = I for both derivative variants and both weightings, the full
// derivative against finite differences, convergence orders, and the singular-matrix fallback.
#include "mlsph/kernels/kernels.hpp"
#include "mlsph/mls/mls_shape_functions.hpp"
#include "mlsph/neighbors/neighbor_search.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

using namespace mlsph;

namespace {

template <int Dim>
struct PointSet {
    std::vector<Vec<Dim>> x;
    std::vector<Real> volume;
    Real dx = 0.0;
};

// A lattice of m^Dim nodes on [0, 1]^Dim, each moved by a uniform jitter in [-j, j] dx per
// direction; volumes dx^Dim times a random factor in [0.8, 1.2] so that W and W_V differ.
// With walls, `wall_layers` regular layers are added below y = 0.
template <int Dim>
PointSet<Dim> jittered_lattice(int m, Real jitter, unsigned seed, int wall_layers = 0) {
    PointSet<Dim> s;
    s.dx = 1.0 / m;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<Real> u(-1.0, 1.0);
    std::uniform_real_distribution<Real> v(0.8, 1.2);
    const int mz = Dim == 3 ? m : 1;
    for (int k = 0; k < mz; ++k)
        for (int j = -wall_layers; j < m; ++j)
            for (int i = 0; i < m; ++i) {
                Vec<Dim> p;
                p[0] = (i + 0.5) * s.dx;
                p[1] = (j + 0.5) * s.dx;
                if constexpr (Dim == 3)
                    p[2] = (k + 0.5) * s.dx;
                if (j >= 0)
                    for (int d = 0; d < Dim; ++d)
                        p[d] += jitter * s.dx * u(rng);
                s.x.push_back(p);
                s.volume.push_back(std::pow(s.dx, Dim) * v(rng));
            }
    return s;
}

// The neighbour table of a point set for a kernel, with the solver's skin of a tenth of the
// support (so that the table holds skin pairs, as the solver's does).
template <int Dim, class Kernel>
NeighborTable table_with_skin(const PointSet<Dim>& s, const Kernel& kernel) {
    NeighborSearch<Dim> search(kernel.support_radius(), {}, 0.1 * kernel.support_radius());
    NeighborTable t;
    search.build(s.x, t);
    return t;
}

template <int Dim>
Real linear_field(const Vec<Dim>& x) {
    Real u = 3.0 + 2.0 * x[0] - 5.0 * x[1];
    if constexpr (Dim == 3)
        u += 0.7 * x[2];
    return u;
}
template <int Dim>
Vec<Dim> linear_gradient() {
    Vec<Dim> g;
    g[0] = 2.0;
    g[1] = -5.0;
    if constexpr (Dim == 3)
        g[2] = 0.7;
    return g;
}

template <int Dim>
Real smooth_field(const Vec<Dim>& x) {
    Real u = std::sin(2.0 * x[0] + 1.0) * std::cos(3.0 * x[1]);
    if constexpr (Dim == 3)
        u *= std::cos(1.5 * x[2] + 0.3);
    return u;
}
template <int Dim>
Vec<Dim> smooth_gradient(const Vec<Dim>& x) {
    Vec<Dim> g;
    g[0] = 2.0 * std::cos(2.0 * x[0] + 1.0) * std::cos(3.0 * x[1]);
    g[1] = -3.0 * std::sin(2.0 * x[0] + 1.0) * std::sin(3.0 * x[1]);
    if constexpr (Dim == 3) {
        const Real c = std::cos(1.5 * x[2] + 0.3);
        g[0] *= c;
        g[1] *= c;
        g[2] =
            -1.5 * std::sin(2.0 * x[0] + 1.0) * std::cos(3.0 * x[1]) * std::sin(1.5 * x[2] + 0.3);
    }
    return g;
}

const MlsSettings all_settings[] = {
    {MlsWeighting::Classical, MlsDerivative::Full, 1e6},
    {MlsWeighting::Classical, MlsDerivative::Diffuse, 1e6},
    {MlsWeighting::VolumeWeighted, MlsDerivative::Full, 1e6},
    {MlsWeighting::VolumeWeighted, MlsDerivative::Diffuse, 1e6},
};

std::string describe(const MlsSettings& s) {
    return std::string(s.weighting == MlsWeighting::Classical ? "W" : "W_V") + "/" +
           (s.derivative == MlsDerivative::Full ? "full" : "diffuse");
}

template <int Dim, class Kernel>
void check_identities(const PointSet<Dim>& s, const Kernel& kernel, const MlsSettings& set) {
    NeighborSearch<Dim> search(kernel.support_radius());
    NeighborTable t;
    search.build(s.x, t);
    MlsShapeFunctions<Dim, double, double> mls;
    mls.compute(kernel, s.x, s.volume, t, set);
    SCOPED_TRACE(describe(set) + " " + Kernel::name);
    // Corners and edges of a jittered lattice are well conditioned: the default threshold
    // must not trigger there (it is meant for splashes and lone particles).
    EXPECT_EQ(mls.fallback_count, 0);
    const Real h = kernel.h();
    const Vec<Dim> g_exact = linear_gradient<Dim>();
    for (Index i = 0; i < t.num_particles(); ++i) {
        Real sN = 0.0, u = 0.0;
        Vec<Dim> sdN = Vec<Dim>::Zero(), du = Vec<Dim>::Zero();
        Mat<Dim> xdN = Mat<Dim>::Zero();
        for (PairIndex p = t.begin(i); p < t.end(i); ++p) {
            const Index j = t.neighbors[p];
            sN += mls.N[p];
            sdN += mls.dN[p];
            xdN += s.x[j] * mls.dN[p].transpose();
            u += mls.N[p] * linear_field<Dim>(s.x[j]);
            du += linear_field<Dim>(s.x[j]) * mls.dN[p];
        }
        ASSERT_NEAR(sN, 1.0, 1e-12) << "particle " << i;
        ASSERT_LT(sdN.norm() * h, 1e-10) << "particle " << i;
        ASSERT_LT((xdN - Mat<Dim>::Identity()).norm(), 1e-10) << "particle " << i;
        const Real u_exact = linear_field<Dim>(s.x[i]);
        ASSERT_LT(std::abs(u - u_exact), 1e-12 * std::abs(u_exact)) << "particle " << i;
        ASSERT_LT((du - g_exact).norm(), 1e-10 * g_exact.norm()) << "particle " << i;
    }
}

} // namespace

template <class T>
class MlsTest : public ::testing::Test {};
using Dims = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
TYPED_TEST_SUITE(MlsTest, Dims);

TYPED_TEST(MlsTest, ReproducesLinearFieldsOnDisorderedSetsWithTruncatedSupports) {
    constexpr int D = TypeParam::value;
    const auto s = jittered_lattice<D>(D == 2 ? 16 : 7, 0.3, 11);
    for (const auto& set : all_settings) {
        check_identities<D>(s, WendlandC2<D>(1.3 * s.dx), set);
        check_identities<D>(s, CubicSpline<D>(1.2 * s.dx), set);
        check_identities<D>(s, QuinticSpline<D>(1.0 * s.dx), set);
    }
}

TYPED_TEST(MlsTest, ReproducesLinearFieldsNextToWallLayers) {
    constexpr int D = TypeParam::value;
    const auto s = jittered_lattice<D>(D == 2 ? 14 : 6, 0.25, 12, 3);
    for (const auto& set : all_settings)
        check_identities<D>(s, WendlandC2<D>(1.3 * s.dx), set);
}

// Rows of more than one block of the MLS pass's buffers (256 pairs; pass 2 refills the blocks
// after the first): a wide support, from about 80 pairs at a corner to over 600 inside.
TYPED_TEST(MlsTest, ReproducesLinearFieldsOnRowsLongerThanOneBlock) {
    constexpr int D = TypeParam::value;
    const auto s = jittered_lattice<D>(D == 2 ? 40 : 12, 0.3, 14);
    const WendlandC2<D> kernel((D == 2 ? 7.0 : 2.6) * s.dx);
    NeighborSearch<D> search(kernel.support_radius());
    NeighborTable t;
    search.build(s.x, t);
    Index longest = 0;
    for (Index i = 0; i < t.num_particles(); ++i)
        longest = std::max(longest, t.row_size(i));
    ASSERT_GT(longest, 512); // three blocks
    for (const auto& set : all_settings)
        check_identities<D>(s, kernel, set);
}

TYPED_TEST(MlsTest, FullDerivativeMatchesFiniteDifferences) {
    constexpr int D = TypeParam::value;
    const auto s = jittered_lattice<D>(D == 2 ? 12 : 6, 0.3, 13);
    const WendlandC2<D> kernel(1.3 * s.dx);
    const Real eps = 1e-5 * kernel.h();
    NeighborSearch<D> search(kernel.support_radius(), {}, 4 * eps); // nodes near the edge too
    NeighborTable t;
    search.build(s.x, t);
    for (auto weighting : {MlsWeighting::Classical, MlsWeighting::VolumeWeighted}) {
        const MlsSettings set{weighting, MlsDerivative::Full, 1e6};
        Real worst = 0.0;
        for (Index i = 0; i < t.num_particles(); ++i) {
            const Index n = t.row_size(i);
            const Index* nb = t.neighbors.data() + t.begin(i);
            auto at = [&](const Vec<D>& xe, std::vector<Real>& N, std::vector<Vec<D>>& dN) {
                N.resize(n);
                dN.resize(n);
                return MlsShapeFunctions<D>::evaluate_point(
                    kernel, set, n, [&](Index k) { return Vec<D>(xe - s.x[nb[k]]); },
                    [&](Index k) { return s.volume[nb[k]]; }, N.data(), dN.data());
            };
            std::vector<Real> N0, Np, Nm;
            std::vector<Vec<D>> dN0, dNp, dNm;
            ASSERT_TRUE(at(s.x[i], N0, dN0));
            Real scale = 0.0;
            for (const auto& g : dN0)
                scale = std::max(scale, g.norm());
            for (int d = 0; d < D; ++d) {
                Vec<D> e = Vec<D>::Zero();
                e[d] = eps;
                ASSERT_TRUE(at(s.x[i] + e, Np, dNp));
                ASSERT_TRUE(at(s.x[i] - e, Nm, dNm));
                for (Index k = 0; k < n; ++k) {
                    const Real fd = (Np[k] - Nm[k]) / (2 * eps);
                    worst = std::max(worst, std::abs(fd - dN0[k][d]) / scale);
                }
            }
        }
        EXPECT_LT(worst, 1e-6) << (weighting == MlsWeighting::Classical ? "W" : "W_V");
    }
}

TYPED_TEST(MlsTest, DiffuseAndFullDerivativesDifferOnDisorderedSets) {
    // The diffuse derivative drops the derivative of M^{-1} and of the weights: on a jittered
    // set the two must differ (else one of them is not what it claims to be).
    constexpr int D = TypeParam::value;
    const auto s = jittered_lattice<D>(D == 2 ? 12 : 6, 0.3, 14);
    const WendlandC2<D> kernel(1.3 * s.dx);
    NeighborSearch<D> search(kernel.support_radius());
    NeighborTable t;
    search.build(s.x, t);
    MlsShapeFunctions<D, double, double> full, diffuse;
    full.compute(kernel, s.x, s.volume, t, {MlsWeighting::Classical, MlsDerivative::Full, 1e6});
    diffuse.compute(kernel, s.x, s.volume, t,
                    {MlsWeighting::Classical, MlsDerivative::Diffuse, 1e6});
    Real diff = 0.0, scale = 0.0;
    for (PairIndex p = 0; p < t.num_pairs(); ++p) {
        diff = std::max(diff, (full.dN[p] - diffuse.dN[p]).norm());
        scale = std::max(scale, full.dN[p].norm());
        ASSERT_EQ(full.N[p], diffuse.N[p]);
    }
    EXPECT_GT(diff, 1e-2 * scale);
}

// Interpolation of a smooth field at second order and its gradient at first order (at least)
// as dx halves with h/dx fixed; the error is the RMS over all particles, boundaries included.
TYPED_TEST(MlsTest, ConvergenceOrders) {
    constexpr int D = TypeParam::value;
    const int m0 = D == 2 ? 32 : 12;
    for (const auto& set : all_settings) {
        Real e_u[3], e_g[3];
        for (int level = 0; level < 3; ++level) {
            const auto s = jittered_lattice<D>(m0 << level, 0.2, 21 + level);
            const WendlandC2<D> kernel(1.3 * s.dx);
            NeighborSearch<D> search(kernel.support_radius());
            NeighborTable t;
            search.build(s.x, t);
            MlsShapeFunctions<D, double, double> mls;
            mls.compute(kernel, s.x, s.volume, t, set);
            Real su = 0.0, sg = 0.0;
            for (Index i = 0; i < t.num_particles(); ++i) {
                Real u = 0.0;
                Vec<D> g = Vec<D>::Zero();
                for (PairIndex p = t.begin(i); p < t.end(i); ++p) {
                    const Real uj = smooth_field<D>(s.x[t.neighbors[p]]);
                    u += mls.N[p] * uj;
                    g += uj * mls.dN[p];
                }
                su += std::pow(u - smooth_field<D>(s.x[i]), 2);
                sg += (g - smooth_gradient<D>(s.x[i])).squaredNorm();
            }
            e_u[level] = std::sqrt(su / t.num_particles());
            e_g[level] = std::sqrt(sg / t.num_particles());
        }
        // Observed orders between consecutive resolutions (dx halves each level).
        const Real u_coarse = std::log2(e_u[0] / e_u[1]), u_fine = std::log2(e_u[1] / e_u[2]);
        const Real g_coarse = std::log2(e_g[0] / e_g[1]), g_fine = std::log2(e_g[1] / e_g[2]);
        std::printf("[ orders ] D=%d %-12s interpolation %.3f %.3f (RMS %.2e %.2e %.2e)  "
                    "gradient %.3f %.3f\n",
                    D, describe(set).c_str(), u_coarse, u_fine, e_u[0], e_u[1], e_u[2], g_coarse,
                    g_fine);
        // Theory: O(h^2) for the linear-basis fit, O(h) for its gradient. Measured, the
        // interpolation order approaches 2 from below as dx falls (3D: 1.81 at 12->24 nodes per
        // unit, 1.92 at 24->48; 2D: 1.94, 1.97 at 32->64->128), so the finest pair must be within
        // 0.1 of 2 and the order must not fall with resolution.
        EXPECT_GT(u_fine, 1.9);
        EXPECT_GT(u_fine, u_coarse - 0.02);
        EXPECT_GT(g_coarse, 0.9);
        EXPECT_GT(g_fine, 0.9);
    }
}

TEST(MlsFallback, LoneParticleTwoParticlesAndCollinearPointsGiveFiniteCountedFallbacks) {
    const Real dx = 0.1;
    const WendlandC2<2> kernel(1.3 * dx);
    std::vector<Vec2d> x;
    x.push_back(Vec2d(5.0, 5.0)); // lone particle in a splash
    x.push_back(Vec2d(8.0, 8.0)); // a pair: fewer than Dim+1 nodes
    x.push_back(Vec2d(8.0 + 0.7 * dx, 8.0));
    for (int k = 0; k < 5; ++k) // five collinear nodes
        x.push_back(Vec2d(1.0 + k * 0.5 * dx, 1.0 + k * 0.5 * dx));
    for (int k = 0; k < 4; ++k) // nearly collinear (1e-9 dx off)
        x.push_back(Vec2d(3.0 + k * 0.5 * dx, 3.0 + (k == 2 ? 1e-9 * dx : 0.0)));
    std::vector<Real> vol(x.size(), dx * dx);
    NeighborSearch<2> search(kernel.support_radius());
    NeighborTable t;
    search.build(x, t);
    for (const auto& set : all_settings) {
        MlsShapeFunctions<2, double, double> mls;
        mls.compute(kernel, x, vol, t, set);
        EXPECT_EQ(mls.fallback_count, static_cast<Index>(x.size())) << describe(set);
        for (Index i = 0; i < t.num_particles(); ++i) {
            EXPECT_EQ(mls.fallback[i], 1);
            Real sN = 0.0;
            Vec2d sdN = Vec2d::Zero();
            for (PairIndex p = t.begin(i); p < t.end(i); ++p) {
                ASSERT_TRUE(std::isfinite(mls.N[p]));
                ASSERT_TRUE(mls.dN[p].allFinite());
                sN += mls.N[p];
                sdN += mls.dN[p];
            }
            // Order 0 still gives a partition of unity and a zero gradient sum.
            EXPECT_NEAR(sN, 1.0, 1e-14);
            EXPECT_LT(sdN.norm() * kernel.h(), 1e-12);
        }
        EXPECT_EQ(mls.N[t.begin(0)], 1.0); // the lone particle is its own interpolant
        EXPECT_EQ(mls.dN[t.begin(0)].norm(), 0.0);
    }
}

// The order-0 fallback on rows of more than one block: 600 collinear nodes (M singular).
TEST(MlsFallback, CollinearRowsLongerThanOneBlock) {
    const Real dx = 0.01;
    const WendlandC2<2> kernel(200.0 * dx);
    std::vector<Vec2d> x;
    for (int k = 0; k < 600; ++k)
        x.push_back(Vec2d(k * dx, 0.5 * k * dx));
    std::vector<Real> vol(x.size(), dx * dx);
    NeighborSearch<2> search(kernel.support_radius());
    NeighborTable t;
    search.build(x, t);
    ASSERT_GT(t.row_size(300), 512);
    for (const auto& set : all_settings) {
        MlsShapeFunctions<2, double, double> mls;
        mls.compute(kernel, x, vol, t, set);
        EXPECT_EQ(mls.fallback_count, static_cast<Index>(x.size())) << describe(set);
        for (Index i = 0; i < t.num_particles(); ++i) {
            Real sN = 0.0, wsum = 0.0;
            Vec2d sdN = Vec2d::Zero();
            for (PairIndex p = t.begin(i); p < t.end(i); ++p) {
                const Index j = t.neighbors[p];
                const Real w = kernel.value((x[i] - x[j]).norm()) *
                               (set.weighting == MlsWeighting::VolumeWeighted ? vol[j] : 1.0);
                wsum += w;
                ASSERT_TRUE(std::isfinite(mls.N[p]));
                ASSERT_TRUE(mls.dN[p].allFinite());
                sN += mls.N[p];
                sdN += mls.dN[p];
            }
            EXPECT_NEAR(sN, 1.0, 1e-12) << "particle " << i;
            EXPECT_LT(sdN.norm() * kernel.h(), 1e-11) << "particle " << i;
            // N_j = w_j / S, pair by pair, in every block.
            for (PairIndex p = t.begin(i); p < t.end(i); ++p) {
                const Index j = t.neighbors[p];
                const Real w = kernel.value((x[i] - x[j]).norm()) *
                               (set.weighting == MlsWeighting::VolumeWeighted ? vol[j] : 1.0);
                ASSERT_NEAR(mls.N[p], w / wsum, 1e-14) << "particle " << i << " pair " << p;
            }
        }
    }
}

TEST(MlsFallback, CoplanarPointsIn3D) {
    const Real dx = 0.1;
    const WendlandC2<3> kernel(1.3 * dx);
    std::vector<Vec3d> x;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            x.push_back(Vec3d(i * 0.5 * dx, j * 0.5 * dx, 0.0));
    std::vector<Real> vol(x.size(), dx * dx * dx);
    NeighborSearch<3> search(kernel.support_radius());
    NeighborTable t;
    search.build(x, t);
    MlsShapeFunctions<3, double, double> mls;
    mls.compute(kernel, x, vol, t, MlsSettings{});
    EXPECT_EQ(mls.fallback_count, static_cast<Index>(x.size()));
    for (PairIndex p = 0; p < t.num_pairs(); ++p)
        ASSERT_TRUE(std::isfinite(mls.N[p]) && mls.dN[p].allFinite());
}

// The solver may store the per-pair data in float (MLSPH_PAIR_FLOAT; (dW/dr)/r always): computed in
// double and rounded once when stored, so the float arrays are exactly the double ones rounded,
// for both derivatives and both weightings, including order-0 fallback rows (a sparse corner).
TYPED_TEST(MlsTest, FloatStorageIsTheDoubleResultRounded) {
    constexpr int D = TypeParam::value;
    auto s = jittered_lattice<D>(D == 2 ? 12 : 6, 0.3, 15);
    s.x.push_back(Vec<D>::Constant(3.0)); // a lone particle: the fallback path
    s.volume.push_back(s.volume.back());
    const WendlandC2<D> kernel(1.3 * s.dx);
    const NeighborTable t = table_with_skin(s, kernel);
    for (auto weighting : {MlsWeighting::Classical, MlsWeighting::VolumeWeighted})
        for (auto derivative : {MlsDerivative::Full, MlsDerivative::Diffuse}) {
            const MlsSettings set{weighting, derivative, 1e6};
            MlsShapeFunctions<D, double, double> dbl;
            MlsShapeFunctions<D, float, float, float> flt;
            dbl.keep_kernel_values = flt.keep_kernel_values = true;
            dbl.compute(kernel, s.x, s.volume, t, set);
            flt.compute(kernel, s.x, s.volume, t, set);
            ASSERT_EQ(dbl.fallback, flt.fallback);
            ASSERT_GT(flt.fallback_count, 0);
            for (PairIndex p = 0; p < t.num_pairs(); ++p) {
                ASSERT_EQ(flt.N[p], static_cast<float>(dbl.N[p])) << describe(set);
                ASSERT_EQ(flt.dWr[p], static_cast<float>(dbl.dWr[p]));
                ASSERT_EQ((dbl.dWr[p] == 0.0), (flt.dWr[p] == 0.0f)); // the skin test survives
                ASSERT_EQ(flt.W[p], static_cast<float>(dbl.W[p]));
                for (int d = 0; d < D; ++d)
                    ASSERT_EQ(flt.dN[p][d], static_cast<float>(dbl.dN[p][d]));
            }
        }
}

// The plain-kernel baseline (MlsDerivative::Kernel) is no fit: N_j = V_j W, grad N_j = V_j grad W
// for every pair, whatever the weighting, and no row falls back.
TYPED_TEST(MlsTest, PlainKernelIsTheVolumeTimesTheKernel) {
    constexpr int D = TypeParam::value;
    const auto s = jittered_lattice<D>(D == 2 ? 12 : 6, 0.3, 19);
    const WendlandC2<D> kernel(1.3 * s.dx);
    const NeighborTable t = table_with_skin(s, kernel);
    for (auto weighting : {MlsWeighting::Classical, MlsWeighting::VolumeWeighted}) {
        MlsShapeFunctions<D, double, double> mls;
        mls.compute(kernel, s.x, s.volume, t, MlsSettings{weighting, MlsDerivative::Kernel, 1e2});
        EXPECT_EQ(mls.fallback_count, 0);
        Index checked = 0;
        for (Index i = 0; i < t.num_particles(); ++i)
            for (PairIndex p = t.begin(i); p < t.end(i); ++p) {
                const Index j = t.neighbors[p];
                const Vec<D> r = s.x[i] - s.x[j];
                const Real V = s.volume[j];
                const Real n = V * kernel.value(r.norm()); // |r| may differ by an ulp
                ASSERT_NEAR(mls.N[p], n, 1e-13 * V * kernel.value(0.0));
                const Vec<D> g = V * kernel.gradient(r);
                for (int d = 0; d < D; ++d)
                    ASSERT_NEAR(mls.dN[p][d], g[d], 1e-12 * (g.norm() + 1.0 / s.dx));
                checked += mls.N[p] != 0.0;
            }
        EXPECT_GT(checked, t.num_particles()); // pairs inside the support were compared
    }
}

// W of every pair, on request only (the solver's particle shifting reads it): the unweighted
// kernel at the pair's distance, whatever the weighting, 0 in the skin.
TYPED_TEST(MlsTest, KernelValuesOnRequest) {
    constexpr int D = TypeParam::value;
    const auto s = jittered_lattice<D>(D == 2 ? 12 : 6, 0.3, 16);
    const WendlandC2<D> kernel(1.3 * s.dx);
    const NeighborTable t = table_with_skin(s, kernel);
    for (auto weighting : {MlsWeighting::Classical, MlsWeighting::VolumeWeighted}) {
        const MlsSettings set{weighting, MlsDerivative::Full, 1e6};
        MlsShapeFunctions<D, double, double> mls;
        mls.compute(kernel, s.x, s.volume, t, set);
        EXPECT_EQ(mls.W.capacity(), 0u);
        mls.keep_kernel_values = true;
        mls.compute(kernel, s.x, s.volume, t, set);
        ASSERT_EQ(mls.W.size(), mls.dWr.size());
        Index skin = 0;
        for (Index i = 0; i < t.num_particles(); ++i)
            for (PairIndex p = t.begin(i); p < t.end(i); ++p) {
                const Real w = kernel.value((s.x[i] - s.x[t.neighbors[p]]).norm());
                ASSERT_NEAR(mls.W[p], w, 1e-14 * kernel.value(0.0)) << describe(set);
                ASSERT_EQ(mls.W[p] == 0.0, mls.dWr[p] == 0.0);
                skin += mls.W[p] == 0.0 ? 1 : 0;
            }
        EXPECT_GT(skin, 0);
    }
}

// (dW/dr)/r in the solver's 16-bit fixed point (KernelGradientStore): within half a unit of the
// double value for every pair and every kernel (one unit at the support's edge, code 1), 0
// exactly in the skin and only there, and the
// same code for a pair and its transposed pair (the pairwise terms stay antisymmetric).
TYPED_TEST(MlsTest, FixedPointKernelGradient) {
    constexpr int D = TypeParam::value;
    const auto s = jittered_lattice<D>(D == 2 ? 12 : 6, 0.3, 17);
    auto check = [&](const auto& kernel) {
        const NeighborTable t = table_with_skin(s, kernel);
        const MlsSettings set{MlsWeighting::Classical, MlsDerivative::Full, 1e6};
        MlsShapeFunctions<D, double, double> dbl;
        MlsShapeFunctions<D, double, double, std::uint16_t, float> q16;
        dbl.compute(kernel, s.x, s.volume, t, set);
        q16.compute(kernel, s.x, s.volume, t, set);
        const Real largest = -kernel.sample(0.0).dw_over_r; // these kernels: at r = 0
        ASSERT_GT(q16.dwr_unit, largest / 65535.0);
        ASSERT_LT(q16.dwr_unit, 1.002 * largest / 65535.0);
        Index skin = 0;
        for (Index i = 0; i < t.num_particles(); ++i)
            for (PairIndex p = t.begin(i); p < t.end(i); ++p) {
                ASSERT_EQ(dbl.dWr[p] == 0.0, q16.dWr[p] == 0) << "pair " << p;
                // half a unit from rounding; up to one unit for code 1, which also holds the
                // values below half a unit (at the support's edge) so that 0 stays the skin
                const Real bound = (q16.dWr[p] == 1 ? 1.0 : 0.5) * q16.dwr_unit * (1.0 + 1e-9);
                ASSERT_LE(std::abs(q16.kernel_gradient(p) - dbl.dWr[p]), bound)
                    << "pair " << p << ": " << dbl.dWr[p] << ", code " << q16.dWr[p];
                ASSERT_EQ(q16.dWr[p], q16.dWr[t.transposed(p)]);
                skin += q16.dWr[p] == 0 ? 1 : 0;
            }
        EXPECT_GT(skin, 0);
        // The shape functions do not depend on how (dW/dr)/r is stored: the same arithmetic,
        // to round-off (the two instantiations may contract a * b + c differently).
        Real scale = 0.0;
        for (PairIndex p = 0; p < t.num_pairs(); ++p)
            scale = std::max(scale, dbl.dN[p].norm());
        for (PairIndex p = 0; p < t.num_pairs(); ++p)
            ASSERT_LE((dbl.dN[p] - q16.dN[p]).norm(), 1e-13 * scale) << "pair " << p;
    };
    check(WendlandC2<D>(1.3 * s.dx));
    check(CubicSpline<D>(1.3 * s.dx));
    check(QuinticSpline<D>(1.0 * s.dx));
}

// The interpolation summed in the MLS pass equals sum_j N_j u_j over the kept N, with N not
// kept: the particle velocity of (10) without 8 bytes a pair. Rows the predicate leaves out are
// not written.
TYPED_TEST(MlsTest, InterpolationInThePassWithoutKeepingN) {
    constexpr int D = TypeParam::value;
    const auto s = jittered_lattice<D>(D == 2 ? 12 : 6, 0.3, 18);
    const WendlandC2<D> kernel(1.3 * s.dx);
    const NeighborTable t = table_with_skin(s, kernel);
    const Index n = t.num_particles();
    std::vector<Vec<D>> u(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i)
        for (int d = 0; d < D; ++d)
            u[i][d] = linear_field<D>(s.x[i]) * (d + 1) + std::sin(7.0 * s.x[i][d]);
    std::vector<Index> rows(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i)
        rows[i] = i;
    for (auto weighting : {MlsWeighting::Classical, MlsWeighting::VolumeWeighted}) {
        const MlsSettings set{weighting, MlsDerivative::Full, 1e6};
        using Mls = MlsShapeFunctions<D, double, double>;
        Mls kept, lean;
        kept.compute(kernel, s.x, s.volume, t, set);
        lean.keep_values = false;
        const Vec<D> untouched = Vec<D>::Constant(-7.0);
        std::vector<Vec<D>> value(static_cast<std::size_t>(n), untouched);
        auto even = [](Index i) { return i % 2 == 0; };
        lean.compute_rows(kernel, s.x, s.volume, t, set, Domain<D>{}, rows,
                          typename Mls::template Interpolation<decltype(even)>{u, value, even});
        EXPECT_EQ(lean.N.capacity(), 0u);
        for (Index i = 0; i < n; ++i) {
            if (!even(i)) {
                ASSERT_EQ(value[i], untouched);
                continue;
            }
            Vec<D> sum = Vec<D>::Zero();
            for (PairIndex p = t.begin(i); p < t.end(i); ++p)
                sum += kept.N[p] * u[t.neighbors[p]];
            ASSERT_LE((value[i] - sum).norm(), 1e-14 * sum.norm()) << describe(set) << " row " << i;
        }
        for (PairIndex p = 0; p < t.num_pairs(); ++p)
            ASSERT_EQ(kept.dN[p], lean.dN[p]);
    }
}
