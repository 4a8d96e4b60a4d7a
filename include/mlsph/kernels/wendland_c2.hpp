#pragma once
// Wendland C2 kernel (Wendland 1995; Dehnen & Aly 2012, table 1), support 2h:
// W = sigma (1 - q/2)^4 (2q + 1), q = r/h; sigma = 7/(4 pi h^2) in 2D, 21/(16 pi h^3) in 3D.
#include "mlsph/kernels/kernel_common.hpp"

#include <algorithm>
#include <cmath>

namespace mlsph {

template <int Dim>
class WendlandC2 {
    static_assert(Dim == 2 || Dim == 3, "Wendland C2 is defined here for 2D and 3D");

public:
    static constexpr Real support_factor = 2.0;
    static constexpr const char* name = "wendland_c2";

    explicit WendlandC2(Real h) : h_(h), inv_h_(1.0 / h) {
        constexpr Real pi = std::numbers::pi;
        sigma_ = Dim == 2 ? 7.0 / (4.0 * pi * h * h) : 21.0 / (16.0 * pi * h * h * h);
    }
    Real h() const { return h_; }
    Real support_radius() const { return support_; }

    // value and derivative come from sample(), the one place each polynomial is written.
    Real value(Real r) const { return sample(r).w; }
    Real derivative(Real r) const { return sample(r).dw_over_r * r; }
    /// (dW/dr)/r = -5 sigma (1 - q/2)^3 / h^2.
    /// Without a branch, so that the MLS pass vectorises across the pairs of a row: the
    /// polynomial is evaluated at min(r, support) either way and multiplied by 1 inside the
    /// support (the same bits as the plain expression) or by 0 from the support radius on
    /// (exactly +0: both factors are finite there, and + 0.0 turns a -0 into +0).
    KernelSample sample(Real r) const {
        const Real inside = r < support_ ? 1.0 : 0.0; // r: the same test as the neighbour search
        const Real q = std::min(r, support_) * inv_h_;
        const Real t = 1.0 - 0.5 * q;
        const Real t3 = t * t * t;
        return {sigma_ * t3 * t * (2.0 * q + 1.0) * inside,
                -5.0 * sigma_ * t3 * inv_h_ * inv_h_ * inside + 0.0};
    }
    Vec<Dim> gradient(const Vec<Dim>& rv) const { return detail::radial_gradient<Dim>(*this, rv); }

private:
    Real h_, inv_h_, sigma_, support_ = support_factor * h_;
};

} // namespace mlsph
