#pragma once
// Shared pieces of the smoothing kernels. A kernel K<Dim> is built from the smoothing length h
// and provides value(r), derivative(r) = dW/dr, gradient(r_vec) = grad_x W(|x - x_j|) with
// r_vec = x - x_j, and support_radius() = support_factor * h.
#include "mlsph/core/types.hpp"

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include <cmath>
#include <concepts>
#include <numbers>

namespace mlsph {

/// W(r) and (dW/dr)/r from one evaluation: the pair loops need both, and the ratio in closed
/// form avoids a division per pair. dw_over_r is finite at r = 0 (its limit) and exactly 0
/// beyond the support, so it also tells a pair in the neighbour skin from one in the support.
struct KernelSample {
    Real w = 0.0;
    Real dw_over_r = 0.0;
};

template <class K, int Dim>
concept SmoothingKernel = requires(const K& k, Real r, const Vec<Dim>& rv) {
    { k.value(r) } -> std::convertible_to<Real>;
    { k.derivative(r) } -> std::convertible_to<Real>;
    { k.gradient(rv) } -> std::convertible_to<Vec<Dim>>;
    { k.support_radius() } -> std::convertible_to<Real>;
    { k.sample(r) } -> std::convertible_to<KernelSample>;
    { k.h() } -> std::convertible_to<Real>;
};

namespace detail {
/// out[k] = sqrt(in[k]) for k < n, n a multiple of 4, both arrays 32-byte aligned. The same
/// correctly rounded square root as std::sqrt, 4 (AVX) or 2 (SSE2) at a time: GCC does not
/// vectorise std::sqrt in a loop unless -fno-math-errno is given (errno on a negative
/// argument), and the MLS pass is bound by one square root per pair.
inline void sqrt_lanes(const Real* in, Real* out, Index n) {
#if defined(__AVX__)
    for (Index k = 0; k < n; k += 4)
        _mm256_store_pd(out + k, _mm256_sqrt_pd(_mm256_load_pd(in + k)));
#elif defined(__SSE2__)
    for (Index k = 0; k < n; k += 2)
        _mm_store_pd(out + k, _mm_sqrt_pd(_mm_load_pd(in + k)));
#else
    for (Index k = 0; k < n; ++k)
        out[k] = std::sqrt(in[k]);
#endif
}

/// grad W = dW/dr r_vec / r; zero at r = 0 (every kernel here has dW/dr(0) = 0).
template <int Dim, class K>
inline Vec<Dim> radial_gradient(const K& k, const Vec<Dim>& rv) {
    const Real r2 = rv.squaredNorm();
    if (r2 <= 0.0)
        return Vec<Dim>::Zero();
    const Real r = std::sqrt(r2);
    return (k.derivative(r) / r) * rv;
}
} // namespace detail

} // namespace mlsph
