#pragma once
// Tait-type equation of state, eq. (12) of Cueto-Felgueroso et al. (2004), in gauge form:
//   p = B ((rho/rho0)^gamma - 1) + p_b,   B = (k + 1) p0,   c0^2 = gamma B / rho0,
// i.e. eq. (12) minus the atmosphere, so that a free surface is traction-free without an
// extra term (docs/formulation.md, "Equation of state"). p_b is an optional background.
#include "mlsph/core/types.hpp"

#include <cmath>

namespace mlsph {

class TaitEos {
public:
    TaitEos() = default;
    TaitEos(Real rest_density, Real bulk_modulus, Real gamma, Real background = 0.0)
        : rho0_(rest_density), B_(bulk_modulus), gamma_(gamma), pb_(background),
          c0_(std::sqrt(gamma * bulk_modulus / rest_density)), int_gamma_(whole_exponent(gamma)) {}

    Real rest_density() const { return rho0_; }
    Real bulk_modulus() const { return B_; }
    Real gamma() const { return gamma_; }
    Real background() const { return pb_; }
    /// Sound speed at rest, c0 = sqrt(gamma B / rho0).
    Real sound_speed() const { return c0_; } // kept: the pair loops ask for it per pair
    /// Local sound speed c(rho) = sqrt(dp/drho).
    Real sound_speed(Real rho) const {
        return std::sqrt(gamma_ * B_ / rho0_ * std::pow(rho / rho0_, gamma_ - 1.0));
    }

    Real pressure(Real rho) const { return B_ * (compression_power(rho / rho0_) - 1.0) + pb_; }
    /// Inverse: the density at which the pressure is p (p > p_b - B).
    Real density(Real p) const { return rho0_ * std::pow((p - pb_) / B_ + 1.0, 1.0 / gamma_); }

    /// Specific internal (compression) energy e(rho) = int_{rho0}^{rho} p / rho'^2 drho', so that
    /// de/dt = (p / rho^2) drho/dt; zero at the rest density (a minimum there when p_b = 0).
    Real internal_energy(Real rho) const {
        const Real g1 = gamma_ - 1.0;
        const Real pb = pb_ - B_;
        const Real term = std::abs(g1) < 1e-12 ? std::log(rho / rho0_) / rho0_
                                               : (std::pow(rho / rho0_, g1) - 1.0) / (g1 * rho0_);
        return B_ * term + pb * (1.0 / rho0_ - 1.0 / rho);
    }

private:
    // x^gamma. A whole gamma (7 in every shipped case) by repeated squaring: std::pow was 2 % of
    // a step, once per fluid particle and evaluation. Within a few ulps of pow, not its bits.
    Real compression_power(Real x) const {
        if (int_gamma_ == 0)
            return std::pow(x, gamma_);
        Real y = 1.0;
        for (int n = int_gamma_;; x *= x) {
            if (n & 1)
                y *= x;
            if ((n >>= 1) == 0)
                return y;
        }
    }
    /// gamma if it is a whole number from 1 to 64, else 0 (std::pow).
    static int whole_exponent(Real gamma) {
        return gamma >= 1.0 && gamma <= 64.0 && gamma == std::floor(gamma) ? static_cast<int>(gamma)
                                                                             : 0;
    }

    Real rho0_ = 1000.0, B_ = 1.0, gamma_ = 7.0, pb_ = 0.0;
    Real c0_ = std::sqrt(7.0 / 1000.0);
    int int_gamma_ = 7;
};

} // namespace mlsph
