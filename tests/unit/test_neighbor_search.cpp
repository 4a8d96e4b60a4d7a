// The cell-list pair table against brute force (all pairs), in 2D and 3D, open and periodic,
// on random, clustered and lattice sets (particles exactly on cell faces and exactly at the
// radius), one particle and sets with many empty cells; transposed pairs; the skin criterion.
#include "mlsph/core/particle_set.hpp"
#include "mlsph/neighbors/neighbor_search.hpp"

#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <numeric>
#include <random>

using namespace mlsph;

namespace {

template <int Dim>
std::vector<std::vector<Index>> brute_force(const std::vector<Vec<Dim>>& x, Real R,
                                            const Domain<Dim>& dom) {
    std::vector<std::vector<Index>> rows(x.size());
    for (std::size_t i = 0; i < x.size(); ++i)
        for (std::size_t j = 0; j < x.size(); ++j)
            if (dom.displacement(x[i], x[j]).squaredNorm() <= R * R)
                rows[i].push_back(static_cast<Index>(j));
    return rows;
}

template <int Dim>
void expect_matches_brute_force(const std::vector<Vec<Dim>>& x, Real R, const Domain<Dim>& dom) {
    NeighborSearch<Dim> search(R, dom);
    NeighborTable t;
    search.build(x, t);
    const auto ref = brute_force<Dim>(x, R, dom);
    ASSERT_EQ(t.num_particles(), static_cast<Index>(x.size()));
    for (Index i = 0; i < t.num_particles(); ++i) {
        std::vector<Index> row(t.neighbors.begin() + t.begin(i), t.neighbors.begin() + t.end(i));
        ASSERT_EQ(row, ref[static_cast<std::size_t>(i)]) << "row " << i;
        for (PairIndex p = t.begin(i); p < t.end(i); ++p) {
            const Index j = t.neighbors[p];
            const PairIndex q = t.transposed(p);
            ASSERT_GE(q, t.begin(j));
            ASSERT_LT(q, t.end(j));
            ASSERT_EQ(t.neighbors[q], i);
            ASSERT_EQ(t.transposed(q), p);
        }
    }
}

template <int Dim>
std::vector<Vec<Dim>> random_set(int n, Real L, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<Real> u(0.0, L);
    std::vector<Vec<Dim>> x(static_cast<std::size_t>(n));
    for (auto& p : x)
        for (int d = 0; d < Dim; ++d)
            p[d] = u(rng);
    return x;
}

template <int Dim>
std::vector<Vec<Dim>> clustered_set(int n, unsigned seed) {
    // Three tight clusters far apart: most cells of the grid are empty.
    std::mt19937_64 rng(seed);
    std::normal_distribution<Real> g(0.0, 0.05);
    std::vector<Vec<Dim>> x;
    const Real centres[3] = {0.1, 2.0, 7.5};
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < n / 3; ++k) {
            Vec<Dim> p;
            for (int d = 0; d < Dim; ++d)
                p[d] = centres[(c + d) % 3] + g(rng);
            x.push_back(p);
        }
    return x;
}

template <int Dim>
std::vector<Vec<Dim>> lattice(int m, Real s) {
    std::vector<Vec<Dim>> x;
    const int mz = Dim == 3 ? m : 1;
    for (int k = 0; k < mz; ++k)
        for (int j = 0; j < m; ++j)
            for (int i = 0; i < m; ++i) {
                Vec<Dim> p;
                p[0] = i * s;
                p[1] = j * s;
                if constexpr (Dim == 3)
                    p[2] = k * s;
                x.push_back(p);
            }
    return x;
}

template <int Dim>
Domain<Dim> periodic_box(Real L) {
    Domain<Dim> d;
    d.box.lo = Vec<Dim>::Zero();
    d.box.hi = Vec<Dim>::Constant(L);
    d.periodic.fill(true);
    return d;
}

} // namespace

template <class T>
class NeighborSearchTest : public ::testing::Test {};
using Dims = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
TYPED_TEST_SUITE(NeighborSearchTest, Dims);

TYPED_TEST(NeighborSearchTest, RandomOpen) {
    constexpr int D = TypeParam::value;
    expect_matches_brute_force<D>(random_set<D>(D == 2 ? 800 : 600, 1.0, 1), 0.09, {});
}

TYPED_TEST(NeighborSearchTest, RandomPeriodic) {
    constexpr int D = TypeParam::value;
    expect_matches_brute_force<D>(random_set<D>(D == 2 ? 800 : 600, 1.0, 2), 0.11,
                                  periodic_box<D>(1.0));
}

TYPED_TEST(NeighborSearchTest, PeriodicInOneDirectionOnly) {
    constexpr int D = TypeParam::value;
    Domain<D> dom = periodic_box<D>(1.0);
    dom.periodic.fill(false);
    dom.periodic[0] = true;
    expect_matches_brute_force<D>(random_set<D>(500, 1.0, 3), 0.12, dom);
}

TYPED_TEST(NeighborSearchTest, PeriodicWithFewerThanThreeCells) {
    constexpr int D = TypeParam::value;
    // L = 2.2 R: two cells per direction, the stencil would visit cells twice.
    expect_matches_brute_force<D>(random_set<D>(300, 1.0, 4), 1.0 / 2.2, periodic_box<D>(1.0));
}

TYPED_TEST(NeighborSearchTest, ClusteredWithEmptyCells) {
    constexpr int D = TypeParam::value;
    expect_matches_brute_force<D>(clustered_set<D>(600, 5), 0.04, {});
}

TYPED_TEST(NeighborSearchTest, LatticeOnCellFacesAndAtTheRadius) {
    constexpr int D = TypeParam::value;
    // Spacing equal to the radius: every particle sits on a cell face and its lattice
    // neighbours are exactly at distance R (included, since the test is <=).
    const Real s = 0.25;
    const auto x = lattice<D>(D == 2 ? 12 : 6, s);
    expect_matches_brute_force<D>(x, s, {});
    NeighborSearch<D> search(s);
    NeighborTable t;
    search.build(x, t);
    const Index centre = D == 2 ? 6 + 6 * 12 : 3 + 3 * 6 + 3 * 36; // an interior node
    EXPECT_EQ(t.row_size(centre), 2 * D + 1);                      // self plus one on each face
    expect_matches_brute_force<D>(x, s, periodic_box<D>(s * (D == 2 ? 12 : 6)));
}

TYPED_TEST(NeighborSearchTest, OneParticleAndEmpty) {
    constexpr int D = TypeParam::value;
    std::vector<Vec<D>> one{Vec<D>::Constant(0.3)};
    NeighborSearch<D> search(0.1);
    NeighborTable t;
    search.build(one, t);
    ASSERT_EQ(t.num_pairs(), 1);
    EXPECT_EQ(t.neighbors[0], 0);
    EXPECT_EQ(t.transposed(0), 0);
    std::vector<Vec<D>> none;
    search.build(none, t);
    EXPECT_EQ(t.num_particles(), 0);
    EXPECT_EQ(t.num_pairs(), 0);
}

TYPED_TEST(NeighborSearchTest, CellOrderIsAPermutationSortedByCell) {
    constexpr int D = TypeParam::value;
    auto x = random_set<D>(400, 1.0, 6);
    NeighborSearch<D> search(0.1);
    const auto perm = search.cell_order(x);
    std::vector<Index> sorted = perm;
    std::sort(sorted.begin(), sorted.end());
    for (Index k = 0; k < static_cast<Index>(sorted.size()); ++k)
        ASSERT_EQ(sorted[k], k);
    // After reordering, consecutive particles are close: the mean distance between neighbours
    // in memory is far below that of the random order (a loose check that could fail).
    auto mean_step = [](const std::vector<Vec<D>>& y) {
        Real s = 0.0;
        for (std::size_t k = 1; k < y.size(); ++k)
            s += (y[k] - y[k - 1]).norm();
        return s / static_cast<Real>(y.size() - 1);
    };
    std::vector<Vec<D>> y(x.size());
    for (std::size_t k = 0; k < x.size(); ++k)
        y[k] = x[static_cast<std::size_t>(perm[k])];
    EXPECT_LT(mean_step(y), 0.5 * mean_step(x));
    expect_matches_brute_force<D>(y, 0.1, {});
}

TYPED_TEST(NeighborSearchTest, SkinKeepsTheTableValidUntilHalfTheSkin) {
    constexpr int D = TypeParam::value;
    const Real R = 0.1, skin = 0.02;
    auto x = random_set<D>(500, 1.0, 7);
    const auto x_build = x;
    NeighborSearch<D> search(R, {}, skin);
    NeighborTable t;
    search.build(x, t);
    EXPECT_FALSE(search.needs_rebuild(x));
    std::mt19937_64 rng(8);
    std::uniform_real_distribution<Real> u(-1.0, 1.0);
    // Move every particle by less than skin/2: the table still holds every pair within R.
    for (auto& p : x) {
        Vec<D> d;
        for (int k = 0; k < D; ++k)
            d[k] = u(rng);
        p += d.normalized() * (0.49 * skin / 2);
    }
    EXPECT_FALSE(search.needs_rebuild(x));
    const auto ref = brute_force<D>(x, R, {});
    for (Index i = 0; i < t.num_particles(); ++i)
        for (Index j : ref[static_cast<std::size_t>(i)])
            ASSERT_TRUE(std::binary_search(t.neighbors.begin() + t.begin(i),
                                           t.neighbors.begin() + t.end(i), j));
    x[3] = x_build[3];
    x[3][0] += 0.51 * skin;
    EXPECT_TRUE(search.needs_rebuild(x));
    EXPECT_EQ(search.builds(), 1);
}

// Rows found by the second thread are copied after the first thread's, which are built in the
// table's own array: the table must not depend on the thread count, nor on the table's old
// content (one search object building into a table that held another set's pairs).
TYPED_TEST(NeighborSearchTest, SameTableOnOneAndTwoThreadsAndOnReuse) {
    constexpr int D = TypeParam::value;
    const auto x = random_set<D>(D == 2 ? 3000 : 2000, 1.0, 11u);
    const auto y = random_set<D>(D == 2 ? 1500 : 1000, 1.0, 12u);
    const Real R = D == 2 ? 0.04 : 0.1;
    const int saved = omp_get_max_threads();
    NeighborSearch<D> search(R);
    NeighborTable t1, t2;
    omp_set_num_threads(1);
    search.build(x, t1);
    omp_set_num_threads(2);
    search.build(y, t2); // t2 first holds another set's pairs
    search.build(x, t2); // another particle count: through the per-thread buffers
    auto same = [](const NeighborTable& a, const NeighborTable& b) {
        EXPECT_EQ(a.offsets, b.offsets);
        EXPECT_EQ(a.neighbors, b.neighbors);
        EXPECT_EQ(a.transpose_slot, b.transpose_slot);
    };
    same(t1, t2);
    search.build(x, t2); // in place, in the room the last build measured
    same(t1, t2);
    // Compressed by 15 %: about 40 % more pairs, more than the room, so buffers again; then in
    // place once more, at 2 and at 1 thread.
    std::vector<Vec<D>> xc = x;
    for (auto& p : xc)
        p *= 0.85;
    NeighborSearch<D> fresh(R);
    NeighborTable tc;
    omp_set_num_threads(1);
    fresh.build(xc, tc);
    omp_set_num_threads(2);
    search.build(xc, t2);
    same(tc, t2);
    search.build(xc, t2);
    same(tc, t2);
    omp_set_num_threads(1);
    search.build(xc, t2);
    same(tc, t2);
    omp_set_num_threads(saved);
    expect_matches_brute_force<D>(x, R, {});
    expect_matches_brute_force<D>(xc, R, {});
}

// The solver's cell sort permutes the particle arrays in place along the permutation's cycles:
// the same result as the gather into a second copy, on the cell order of a random set and on a
// random permutation (long cycles), including fixed points.
TEST(ParticleSet, ReorderInPlaceEqualsGather) {
    const auto x = random_set<2>(2000, 1.0, 21u);
    NeighborSearch<2> search(0.05);
    std::vector<Index> shuffled(x.size());
    std::iota(shuffled.begin(), shuffled.end(), 0);
    std::shuffle(shuffled.begin() + 10, shuffled.end(), std::mt19937(5u));
    for (const std::vector<Index>& perm : {search.cell_order(x), shuffled}) {
        ParticleSet<2> a;
        for (std::size_t k = 0; k < x.size(); ++k)
            a.add(x[k], -x[k], 1.0 + k, 0.5 + k, static_cast<std::int32_t>(k % 3),
                  k % 2 ? ParticleKind::Wall : ParticleKind::Fluid);
        ParticleSet<2> b = a;
        std::vector<std::uint8_t> done;
        a.reorder(perm);
        b.reorder_in_place(perm, done);
        EXPECT_EQ(a.position, b.position);
        EXPECT_EQ(a.velocity, b.velocity);
        EXPECT_EQ(a.density, b.density);
        EXPECT_EQ(a.mass, b.mass);
        EXPECT_EQ(a.volume, b.volume);
        EXPECT_EQ(a.fluid, b.fluid);
        EXPECT_EQ(a.kind, b.kind);
        EXPECT_EQ(a.id, b.id);
    }
}

TEST(NeighborSearch, RejectsBadInput) {
    EXPECT_THROW(NeighborSearch<2>(-1.0), std::invalid_argument);
    EXPECT_THROW(NeighborSearch<2>(0.0), std::invalid_argument);
    EXPECT_THROW(NeighborSearch<2>(0.5, periodic_box<2>(0.9)), std::invalid_argument);
    NeighborSearch<2> s(0.1);
    NeighborTable t;
    std::vector<Vec2d> x{Vec2d(0, 0), Vec2d(std::nan(""), 0)};
    EXPECT_THROW(s.build(x, t), std::domain_error);
}
