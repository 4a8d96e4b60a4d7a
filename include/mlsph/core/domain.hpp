#pragma once
// The geometric domain seen by the pair loops: optional periodicity per direction. Every pair
// displacement goes through displacement(), so periodic images are handled in one place
// (minimum-image convention; a periodic length must be at least twice the search radius).
#include "mlsph/core/types.hpp"

#include <array>
#include <cmath>

namespace mlsph {

template <int Dim>
struct Domain {
    Box<Dim> box;                     ///< used only in periodic directions
    std::array<bool, Dim> periodic{}; ///< all false: open space

    bool any_periodic() const {
        for (bool p : periodic)
            if (p)
                return true;
        return false;
    }

    /// a - b, wrapped to the nearest periodic image.
    Vec<Dim> displacement(const Vec<Dim>& a, const Vec<Dim>& b) const {
        Vec<Dim> d = a - b;
        for (int k = 0; k < Dim; ++k) {
            if (periodic[k]) {
                const Real L = box.hi[k] - box.lo[k];
                d[k] -= L * std::nearbyint(d[k] / L);
            }
        }
        return d;
    }

    /// Maps x into the periodic box (no change in open directions).
    Vec<Dim> wrap(Vec<Dim> x) const {
        for (int k = 0; k < Dim; ++k) {
            if (periodic[k]) {
                const Real L = box.hi[k] - box.lo[k];
                x[k] -= L * std::floor((x[k] - box.lo[k]) / L);
                if (x[k] >= box.hi[k]) // round-off of the floor above
                    x[k] = box.lo[k];
            }
        }
        return x;
    }
};

} // namespace mlsph
