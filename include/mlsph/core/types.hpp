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
