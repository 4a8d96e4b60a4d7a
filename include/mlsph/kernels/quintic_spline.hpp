#pragma once
// Quintic spline kernel (Morris, Fox & Zhu 1997, eq. (6)), support 3h:
// W = sigma [(3-q)^5 - 6 (2-q)^5 + 15 (1-q)^5] with each term present only while its bracket
// is positive; sigma = 7/(478 pi h^2) in 2D, 1/(120 pi h^3) in 3D (the 3D value is
// the exact integral; the 3/(359 pi) often quoted is 0.3% off).
#include "mlsph/kernels/kernel_common.hpp"

#include <cmath>

namespace mlsph {

template <int Dim>
class QuinticSpline {
    static_assert(Dim == 2 || Dim == 3, "the quintic spline is defined here for 2D and 3D");

public:
    static constexpr Real support_factor = 3.0;
    static constexpr const char* name = "quintic_spline";

    explicit QuinticSpline(Real h) : h_(h), inv_h_(1.0 / h) {
        constexpr Real pi = std::numbers::pi;
        sigma_ = Dim == 2 ? 7.0 / (478.0 * pi * h * h) : 1.0 / (120.0 * pi * h * h * h);
    }
    Real h() const { return h_; }
    Real support_radius() const { return support_; }

    // value and derivative come from sample(), the one place each polynomial is written.
    Real value(Real r) const { return sample(r).w; }
    Real derivative(Real r) const { return sample(r).dw_over_r * r; }
    /// At r = 0 dw_over_r is its limit W''(0) = -120 sigma / h^2.
    KernelSample sample(Real r) const {
        const Real q = r * inv_h_;
        if (r >= support_) // r, not q: the same test as the neighbour search
            return {};
        const Real q0 = q > 0.0 ? q : 1.0;
        const Real a = 3.0 - q;
        Real w = pow5(a), d = -5.0 * pow4(a);
        if (q < 2.0) {
            const Real b = 2.0 - q;
            w -= 6.0 * pow5(b);
            d += 30.0 * pow4(b);
        }
        if (q < 1.0) {
            const Real c = 1.0 - q;
            w += 15.0 * pow5(c);
            d -= 75.0 * pow4(c);
        }
        const Real dr = q > 0.0 ? sigma_ * d / (q0 * h_ * h_) : -120.0 * sigma_ * inv_h_ * inv_h_;
        return {sigma_ * w, dr};
    }
    Vec<Dim> gradient(const Vec<Dim>& rv) const { return detail::radial_gradient<Dim>(*this, rv); }

private:
    static Real pow4(Real t) {
        const Real t2 = t * t;
        return t2 * t2;
    }
    static Real pow5(Real t) { return pow4(t) * t; }
    Real h_, inv_h_, sigma_, support_ = support_factor * h_;
};

} // namespace mlsph
