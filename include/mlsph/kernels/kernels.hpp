#pragma once
// All smoothing kernels, and the run-time-to-compile-time dispatch on KernelType.
#include "mlsph/case/case_spec.hpp"
#include "mlsph/kernels/cubic_spline.hpp"
#include "mlsph/kernels/quintic_spline.hpp"
#include "mlsph/kernels/wendland_c2.hpp"

#include <stdexcept>

namespace mlsph {

/// Support factor (support radius / h) of a kernel chosen at run time.
inline Real kernel_support_factor(KernelType t) {
    switch (t) {
    case KernelType::CubicSpline:
        return CubicSpline<2>::support_factor;
    case KernelType::WendlandC2:
        return WendlandC2<2>::support_factor;
    case KernelType::QuinticSpline:
        return QuinticSpline<2>::support_factor;
    }
    throw std::invalid_argument("unknown kernel type");
}

/// Calls f(kernel) with the kernel object of type t (a compile-time type inside f).
template <int Dim, class F>
decltype(auto) with_kernel(KernelType t, Real h, F&& f) {
    switch (t) {
    case KernelType::CubicSpline:
        return f(CubicSpline<Dim>(h));
    case KernelType::WendlandC2:
        return f(WendlandC2<Dim>(h));
    case KernelType::QuinticSpline:
        return f(QuinticSpline<Dim>(h));
    }
    throw std::invalid_argument("unknown kernel type");
}

} // namespace mlsph
