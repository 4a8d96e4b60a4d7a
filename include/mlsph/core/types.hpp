#pragma once
// Basic numeric types. The dimension is a compile-time constant everywhere (as in SPHinXsys):
// a 2D run never touches a third coordinate.
#include <Eigen/Core>
#include <cstdint>

namespace mlsph {

using Real = double;
using Index =
    std::int32_t; // particle and pair indices (2^31 pairs is ~70M particles at 30 neighbours)
using PairIndex = std::int64_t;
/// Storage of the solver's per-pair shape-function data, computed in double either way
/// (docs/performance.md measures both; MlsShapeFunctions itself defaults to double):
///  - KernelGradientStore: (dW/dr)/r, a 16-bit fixed point of the kernel's largest |(dW/dr)/r|
///    (absolute error at most 1/131070 of it, 2 bytes a pair) unless built with
///    MLSPH_PAIR_DOUBLE (CMake option). It enters only the pairwise viscosities, the density
///    diffusion and the shifting gradient, which stay exactly antisymmetric (a pair and its
///    transposed pair round the same double to the same code);
///  - KernelPairReal: W of each pair (particle shifting only), float unless built with
///    MLSPH_PAIR_DOUBLE;
///  - ShapeReal: N and grad N, double unless built with MLSPH_PAIR_FLOAT. In float, sum_j N_j = 1
///    holds only to about 2e-8 (a uniform stream moves at 1 + 2e-8 of its speed) and the
///    internal forces of (9) cancel only to about 1e-9 of their scale instead of double
///    round-off, so double is the default.
#ifdef MLSPH_PAIR_DOUBLE
using KernelPairReal = double;
using KernelGradientStore = double;
#else
using KernelPairReal = float;
using KernelGradientStore = std::uint16_t;
#endif
#ifdef MLSPH_PAIR_FLOAT
using ShapeReal = float;
#else
using ShapeReal = double;
#endif

template <int Dim>
using Vec = Eigen::Matrix<Real, Dim, 1>;
template <int Dim>
using Mat = Eigen::Matrix<Real, Dim, Dim>;

using Vec2d = Vec<2>;
using Vec3d = Vec<3>;
using Mat2d = Mat<2>;
using Mat3d = Mat<3>;

/// Axis-aligned box [lo, hi].
template <int Dim>
struct Box {
    Vec<Dim> lo = Vec<Dim>::Zero();
    Vec<Dim> hi = Vec<Dim>::Zero();
    Vec<Dim> extent() const { return hi - lo; }
    bool contains(const Vec<Dim>& x) const {
        return (x.array() >= lo.array()).all() && (x.array() <= hi.array()).all();
    }
};

} // namespace mlsph
