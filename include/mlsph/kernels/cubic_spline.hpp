#pragma once
// Cubic B-spline kernel (Monaghan & Lattanzio 1985), support 2h:
// W = sigma (1 - 3/2 q^2 + 3/4 q^3) for q < 1, sigma/4 (2 - q)^3 for 1 <= q < 2;
// sigma = 10/(7 pi h^2) in 2D, 1/(pi h^3) in 3D.
#include "mlsph/kernels/kernel_common.hpp"

#include <cmath>

namespace mlsph {

template <int Dim>
class CubicSpline {
    static_assert(Dim == 2 || Dim == 3, "the cubic spline is defined here for 2D and 3D");

public:
    static constexpr Real support_factor = 2.0;
    static constexpr const char* name = "cubic_spline";

    explicit CubicSpline(Real h) : h_(h), inv_h_(1.0 / h) {
        constexpr Real pi = std::numbers::pi;
        sigma_ = Dim == 2 ? 10.0 / (7.0 * pi * h * h) : 1.0 / (pi * h * h * h);
    }
    Real h() const { return h_; }
    Real support_radius() const { return support_; }

    // value and derivative come from sample(), the one place each polynomial is written.
    Real value(Real r) const { return sample(r).w; }
    Real derivative(Real r) const { return sample(r).dw_over_r * r; }
    KernelSample sample(Real r) const {
        const Real q = r * inv_h_;
        if (r >= support_) // r, not q: the same test as the neighbour search
            return {};
        if (q < 1.0)
            return {sigma_ * (1.0 - 1.5 * q * q + 0.75 * q * q * q),
                    sigma_ * (-3.0 + 2.25 * q) * inv_h_ * inv_h_};
        const Real t = 2.0 - q; // q >= 1: r > 0
        return {sigma_ * 0.25 * t * t * t, -0.75 * sigma_ * t * t * inv_h_ / r};
    }
    Vec<Dim> gradient(const Vec<Dim>& rv) const { return detail::radial_gradient<Dim>(*this, rv); }

private:
    Real h_, inv_h_, sigma_, support_ = support_factor * h_;
};

} // namespace mlsph
