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
/// Storage of the per-pair shape-function data, computed in double either way
/// (docs/performance.md measures both):
///  - PairReal: N and (dW/dr)/r, float unless built with MLSPH_PAIR_DOUBLE (CMake option). They
///    enter the motion equation (10) and the pairwise viscosity and diffusion, which stay
///    exactly antisymmetric in float (the same double rounds to the same float);
///  - GradReal: grad N, double unless built with MLSPH_GRAD_FLOAT. In float, the internal
///    forces of (9) no longer sum to zero to double round-off (about 1e-9 of their scale on
///    the free blob of tests/unit/test_solver.cpp instead of 1e-16), so double is the default.
#ifdef MLSPH_PAIR_DOUBLE
using PairReal = double;
#else
using PairReal = float;
#endif
#ifdef MLSPH_GRAD_FLOAT
using GradReal = float;
#else
using GradReal = double;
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
