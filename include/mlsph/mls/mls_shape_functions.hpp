#pragma once
// MLS shape functions with the shifted, h-scaled linear basis p(x_j - x) = (1, (x_j - x)/h)
// of Cueto-Felgueroso et al. (2004), equations (1)-(7):
//   N_j(x) = p(0)^T M(x)^{-1} p(x_j - x) w_j(x),   M(x) = sum_j w_j(x) p(x_j - x) p(x_j - x)^T,
// with w_j = W(x - x_j) (classical, eq. (6)) or W(x - x_j) V_j (volume-weighted, eq. (5)).
// Gradients (docs/formulation.md, section "MLS gradient"): with a = M^{-1} e_1,
//   full:    dN_j/dx_k = w_j g_k . p_j + (dw_j/dx_k) a . p_j,
//            g_k = M^{-1} e_{k+1} / h - M^{-1} (dM/dx_k) a,
//   diffuse: dN_j/dx_k = w_j (M^{-1} e_{k+1} / h) . p_j   (derivative of the fit only).
// Both satisfy sum_j dN_j = 0 and sum_j x_j (x) grad N_j = I exactly (up to round-off).
//
// Fallback (documented in docs/formulation.md): when M is singular or its 1-norm condition
// number exceeds MlsSettings::max_condition, the point drops to order 0 (Shepard),
// N_j = w_j / S, grad N_j = grad w_j / S - w_j grad S / S^2 with S = sum_l w_l, for either
// derivative variant; fallback[i] = 1 and fallback_count counts such points.
#include "mlsph/case/case_spec.hpp"
#include "mlsph/core/domain.hpp"
#include "mlsph/core/types.hpp"
#include "mlsph/kernels/kernel_common.hpp"
#include "mlsph/neighbors/neighbor_table.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <type_traits>
#include <vector>

namespace mlsph {

struct MlsSettings {
    MlsWeighting weighting = MlsWeighting::Classical;
    MlsDerivative derivative = MlsDerivative::Full;
    Real max_condition = 1e2; ///< 1-norm condition number of M above which order 0 is used
    /// Fewer nodes than this (with non-zero weight, the point itself included) also fall back
    /// to order 0: a linear fit through a handful of splash particles is determined but its
    /// gradients are wild. 0 = 2 (Dim + 1).
    int min_nodes = 0;
};

/// Per-pair storage: N, grad N, (dW/dr)/r and W are computed in double and stored as Store (N),
/// GradStore (grad N), DwStore ((dW/dr)/r) and WStore (W); double by default, the solver picks
/// ShapeReal, KernelGradientStore and KernelPairReal (core/types.hpp). An integral DwStore is a
/// fixed point of the kernel's largest |(dW/dr)/r| (kernel_gradient() decodes it).
template <int Dim, class Store = double, class GradStore = Store, class DwStore = Store,
          class WStore = DwStore>
class MlsShapeFunctions {
public:
    static constexpr int basis_size = Dim + 1;
    static constexpr int nsym = basis_size * (basis_size + 1) / 2; ///< distinct entries of M
    using VecD = Vec<Dim>;
    using VecB = Eigen::Matrix<Real, basis_size, 1>;
    using MatB = Eigen::Matrix<Real, basis_size, basis_size>;
    using Scalar = Store;
    using VecS = Eigen::Matrix<GradStore, Dim, 1>;

    /// L = 4 doubles as one GCC/Clang vector (lowered to AVX, or to SSE2 pairs).
    static constexpr int L = 4;
    using Lanes = Real __attribute__((vector_size(L * sizeof(Real))));
    /// Through an out-parameter: a vector returned by value draws GCC's -Wpsabi warning (the
    /// ABI of a 32-byte vector return differs with and without AVX) in builds without AVX.
    static void load_lanes(Lanes& v, const Real* p) { __builtin_memcpy(&v, p, sizeof v); }

    /// N_j(x_i) for pair p = (i, j), kept only with keep_values (empty otherwise: the solver
    /// needs N only in the interpolation of eq. (10), which it takes in the same pass).
    std::vector<Store> N;
    bool keep_values = true;
    std::vector<VecS> dN;               ///< grad N_j(x_i) for pair p = (i, j)
    /// (dW/dr)/r of the kernel (unweighted) for pair p, 0 exactly for a pair in the skin (and
    /// only there): the solver's pairwise terms reuse it instead of evaluating the kernel again.
    /// Read it through kernel_gradient(p).
    std::vector<DwStore> dWr;
    /// W of the kernel (unweighted) for pair p, kept only with keep_kernel_values (empty
    /// otherwise: 4 or 8 bytes a pair that only the solver's particle shifting reads).
    std::vector<WStore> W;
    bool keep_kernel_values = false;
    std::vector<std::uint8_t> fallback; ///< per point: 1 if the order-0 fallback was used
    Index fallback_count = 0;

private:
    Real dwr_inv_unit_ = 0.0;

public:
    /// Bytes held (capacities) by the arrays.
    std::size_t memory_bytes() const {
        return N.capacity() * sizeof(Store) + dN.capacity() * sizeof(VecS) +
               dWr.capacity() * sizeof(DwStore) + W.capacity() * sizeof(WStore) +
               fallback.capacity();
    }

    static constexpr bool fixed_point_gradient = std::is_integral_v<DwStore>;
    /// The fixed point's unit: the largest |(dW/dr)/r| of the kernel over its support, sampled
    /// at the first compute, over the largest code (a code is at least 1 inside the support, so
    /// that 0 still means the skin). Zero for a floating-point DwStore.
    Real dwr_unit = 0.0;
    /// (dW/dr)/r of pair p in double.
    Real kernel_gradient(PairIndex p) const {
        const DwStore v = dWr[static_cast<std::size_t>(p)];
        if constexpr (fixed_point_gradient)
            return -static_cast<Real>(v) * dwr_unit;
        else
            return static_cast<Real>(v);
    }

    /// No interpolation in the pass (the default of compute and compute_rows).
    struct NoInterpolation {};

    /// An MLS interpolation summed in the pass that computes N, so that N need not be kept
    /// (docs/performance.md, "Memory"): for every row i with at(i), value[i] = sum_j N_j(x_i) u[j],
    /// with N rounded to Store first (as evaluate_point sums it). Rows with !at(i) are left as
    /// they were.
    template <class Rows>
    struct Interpolation {
        const std::vector<VecD>& u;
        std::vector<VecD>& value;
        Rows at;
    };

    /// Evaluates N and grad N at every particle position x_i for every pair of the table.
    /// With `active`, rows i with active[i] == 0 are skipped (left as they were): work that a
    /// scene does not need, e.g. wall particles with no fluid within reach.
    template <class Kernel>
    void compute(const Kernel& kernel, const std::vector<VecD>& x, const std::vector<Real>& volume,
                 const NeighborTable& table, const MlsSettings& settings,
                 const Domain<Dim>& domain = {},
                 const std::vector<std::uint8_t>* active = nullptr) {
        const Index n = table.num_particles();
        size_for(table);
        set_gradient_unit(kernel);
        Index count = 0;
#pragma omp parallel for schedule(static) reduction(+ : count)
        for (Index i = 0; i < n; ++i)
            if (!active || (*active)[static_cast<std::size_t>(i)])
                count += compute_row(kernel, x, volume, table, settings, domain, i) ? 0 : 1;
        fallback_count = count;
    }

    /// The same for the listed rows only (the others are left as they were). A list, not a
    /// mask, so that the threads share the rows that cost work evenly: with a mask a static
    /// split of all particles gives one thread the cheap rows of idle walls
    /// (docs/performance.md, optimisation log).
    template <class Kernel, class Interp = NoInterpolation>
    void compute_rows(const Kernel& kernel, const std::vector<VecD>& x,
                      const std::vector<Real>& volume, const NeighborTable& table,
                      const MlsSettings& settings, const Domain<Dim>& domain,
                      const std::vector<Index>& rows, const Interp& interp = {}) {
        size_for(table);
        set_gradient_unit(kernel);
        const Index m = static_cast<Index>(rows.size());
        Index count = 0;
#pragma omp parallel for schedule(static) reduction(+ : count)
        for (Index k = 0; k < m; ++k)
            count += compute_row(kernel, x, volume, table, settings, domain,
                                 rows[static_cast<std::size_t>(k)], interp)
                         ? 0
                         : 1;
        fallback_count = count;
    }

    /// The fixed point's unit of (dW/dr)/r (once: the kernel does not change). The kernel must
    /// be monotone, dW/dr <= 0, which the sampling checks.
    template <class Kernel>
    void set_gradient_unit(const Kernel& kernel) {
        if constexpr (fixed_point_gradient) {
            if (dwr_unit > 0.0)
                return;
            constexpr int samples = 4096;
            Real largest = 0.0;
            for (int k = 0; k <= samples; ++k) {
                const Real dwr = kernel.sample(kernel.support_radius() * k / samples).dw_over_r;
                if (dwr > 0.0)
                    throw std::logic_error("MlsShapeFunctions: the fixed-point (dW/dr)/r needs "
                                           "a kernel with dW/dr <= 0");
                largest = std::max(largest, -dwr);
            }
            // 0.1 % above the sampled largest: the maximum may lie between two samples
            dwr_unit = 1.001 * largest / static_cast<Real>(std::numeric_limits<DwStore>::max());
            dwr_inv_unit_ = 1.0 / dwr_unit;
        }
    }

    /// Pair arrays sized for the table (capacity kept, room for 4 % more pairs: no allocation
    /// once the run is going);
    /// no row flagged as a fallback yet.
    void size_for(const NeighborTable& table) {
        const auto pairs = static_cast<std::size_t>(table.num_pairs());
        if (keep_values)
            resize_pairs(N, pairs);
        resize_pairs(dN, pairs);
        resize_pairs(dWr, pairs);
        if (keep_kernel_values)
            resize_pairs(W, pairs);
        fallback.assign(static_cast<std::size_t>(table.num_particles()), 0);
    }

    /// One particle's row: N_j(x_i), grad N_j(x_i) for the pairs of row i. False on fallback.
    template <class Kernel, class Interp = NoInterpolation>
    bool compute_row(const Kernel& kernel, const std::vector<VecD>& x,
                     const std::vector<Real>& volume, const NeighborTable& table,
                     const MlsSettings& settings, const Domain<Dim>& domain, Index i,
                     const Interp& interp = {}) {
        const PairIndex b = table.begin(i);
        const Index* nb = table.neighbors.data() + b;
        auto r_of = [&](Index k) { return domain.displacement(x[i], x[nb[k]]); };
        auto v_of = [&](Index k) { return volume[nb[k]]; };
        Store* N_out = keep_values ? N.data() + b : nullptr;
        DwStore* dwr_out = dWr.data() + b;
        WStore* w_out = keep_kernel_values ? W.data() + b : nullptr;
        bool interpolated = false, ok = false;
        if constexpr (!std::is_same_v<Interp, NoInterpolation>) {
            // The plain-kernel baseline moves a particle with its own value (SPH's dx/dt = v):
            // its kernel sum is no interpolation (it does not reproduce a constant).
            if (interp.at(i) && settings.derivative == MlsDerivative::Kernel) {
                interp.value[static_cast<std::size_t>(i)] = interp.u[static_cast<std::size_t>(i)];
            } else if (interp.at(i)) {
                const std::vector<VecD>& u = interp.u;
                ok = evaluate_point(
                    kernel, settings, table.row_size(i), r_of, v_of, N_out, dN.data() + b, dwr_out,
                    w_out, [&](Index k) -> const VecD& { return u[nb[k]]; },
                    &interp.value[static_cast<std::size_t>(i)], dwr_inv_unit_);
                interpolated = true;
            }
        }
        if (!interpolated)
            ok = evaluate_point(kernel, settings, table.row_size(i), r_of, v_of, N_out,
                                dN.data() + b, dwr_out, w_out, nullptr, nullptr, dwr_inv_unit_);
        fallback[static_cast<std::size_t>(i)] = ok ? 0 : 1;
        return ok;
    }

    /// The fixed-point code of (dW/dr)/r: -dwr * inv_unit rounded half up (truncation of
    /// c + 0.5 >= 0), at least 1 inside the support (dwr < 0 for a monotone kernel), 0 in the
    /// skin (dwr = +0); selects, no branch (the skin pairs are scattered through a row).
    template <class DWT>
    static DWT encode_dwr(Real dwr, Real inv_unit) {
        constexpr Real top = std::numeric_limits<DWT>::max();
        const Real c = std::min(top, std::max(1.0, -dwr * inv_unit + 0.5));
        return static_cast<DWT>(static_cast<std::int32_t>(dwr < 0.0 ? c : 0.0));
    }

    /// The plain-kernel baseline (MlsDerivative::Kernel; not MLS, and whatever the weighting):
    /// N_k(x) = V_k W(|x - x_k|), grad N_k(x) = V_k grad W, the SPH approximation whose gradient
    /// the solver uses in the symmetric SPH form (docs/formulation.md, "The plain-kernel
    /// baseline"). Neither sum_k N_k = 1 nor sum_k grad N_k = 0 holds where the support is not
    /// full; there is no fit, so no fallback (always true). The outputs as evaluate_point's.
    template <class Kernel, class DisplacementFn, class VolumeFn, class NT, class DNT, class DWT,
              class WT, class FieldFn>
    static bool evaluate_kernel_point(const Kernel& kernel, Index count, DisplacementFn&& r_of,
                                      VolumeFn&& v_of, NT* N_out, DNT* dN_out, DWT* dwr_out,
                                      WT* w_out, FieldFn&& u_of, VecD* u_out, Real dwr_inv_unit) {
        constexpr bool interpolate = !std::is_same_v<std::decay_t<FieldFn>, std::nullptr_t>;
        // In blocks, as evaluate_point: the displacements gathered, then |r| four at a time
        // (detail::sqrt_lanes) and the kernel element-wise, so that the loops vectorise.
        constexpr Index cached = 256; // a multiple of L
        alignas(64) Real rs[Dim][cached + L];
        alignas(64) Real ds[cached + L];
        VecD u = VecD::Zero();
        for (Index b0 = 0; b0 < count; b0 += cached) {
            const Index m = std::min(cached, count - b0);
            const Index mp = (m + L - 1) / L * L;
            for (Index k = 0; k < m; ++k) {
                const VecD r = r_of(b0 + k); // x - x_k
                Real r2 = 0.0;
                for (int d = 0; d < Dim; ++d) {
                    rs[d][k] = r[d];
                    r2 += r[d] * r[d];
                }
                ds[k] = r2;
            }
            for (Index k = m; k < mp; ++k)
                ds[k] = 0.0;
            detail::sqrt_lanes(ds, ds, mp);
            for (Index k = 0; k < m; ++k) {
                const KernelSample ks = kernel.sample(ds[k]);
                const Real V = v_of(b0 + k);
                const Real n = static_cast<Real>(static_cast<NT>(V * ks.w));
                if (N_out)
                    N_out[b0 + k] = static_cast<NT>(n);
                for (int d = 0; d < Dim; ++d)
                    dN_out[b0 + k][d] = static_cast<std::decay_t<decltype(dN_out[0][0])>>(
                        V * ks.dw_over_r * rs[d][k]);
                if (dwr_out) {
                    if constexpr (std::is_integral_v<DWT>) {
                        dwr_out[b0 + k] = encode_dwr<DWT>(ks.dw_over_r, dwr_inv_unit);
                    } else {
                        dwr_out[b0 + k] = static_cast<DWT>(ks.dw_over_r);
                    }
                }
                if (w_out)
                    w_out[b0 + k] = static_cast<WT>(ks.w);
                if constexpr (interpolate)
                    u += n * u_of(b0 + k);
            }
        }
        if constexpr (interpolate)
            *u_out = u;
        return true;
    }

    /// Shape functions at an arbitrary point x of `count` nodes: r(k) = x - x_node(k) and
    /// v(k) = V_node(k). Writes N_k(x) to N_out[k] (unless N_out is null) and grad N_k(x) to
    /// dN_out[k]; returns false if the order-0 fallback was used. The nodes must include every
    /// node whose support covers x (else the reproducing identities do not hold). With dwr_out,
    /// (dW/dr)/r of the unweighted kernel is written there too, with w_out W of the unweighted
    /// kernel. With u_of, *u_out = sum_k N_k(x) u_of(k), N rounded to NT first, summed in the
    /// order of the nodes. The outputs may be float or double (computed in double either way);
    /// an integral DWT stores -(dW/dr)/r times dwr_inv_unit, rounded, at least 1 inside the
    /// support.
    template <class Kernel, class DisplacementFn, class VolumeFn, class NT, class DNT,
              class DWT = Real, class WT = DWT, class FieldFn = std::nullptr_t>
    static bool evaluate_point(const Kernel& kernel, const MlsSettings& settings, Index count,
                               DisplacementFn&& r_of, VolumeFn&& v_of, NT* N_out, DNT* dN_out,
                               DWT* dwr_out = nullptr, WT* w_out = nullptr,
                               FieldFn&& u_of = nullptr, VecD* u_out = nullptr,
                               Real dwr_inv_unit = 0.0) {
        constexpr bool interpolate = !std::is_same_v<std::decay_t<FieldFn>, std::nullptr_t>;
        if (settings.derivative == MlsDerivative::Kernel)
            return evaluate_kernel_point(kernel, count, r_of, v_of, N_out, dN_out, dwr_out, w_out,
                                         u_of, u_out, dwr_inv_unit);
        const Real inv_h = 1.0 / kernel.h();
        const bool full = settings.derivative == MlsDerivative::Full;
        const bool vol = settings.weighting == MlsWeighting::VolumeWeighted;

        // Structure of arrays across the pairs of the row, in blocks of `cached` pairs. fill()
        // puts one block in the buffers: (a) the displacements and volumes are gathered, (b)
        // |r|, kernel, weight w, weight gradient grad w and the products u of every pair,
        // element-wise (vectorised; the square roots through detail::sqrt_lanes). M and dM/dx_d
        // are symmetric: only the nsym distinct products u = p_a p_b (a <= b) of
        // p = (1, -r / h) are summed.
        // Pass 1 (c): the moment sums, in L lanes, pair k adding to lane k % L (vectorised
        // without reassociating any one sum; the lanes are added in a fixed order at the end,
        // so the result does not depend on the thread count). The blocks go from the last to
        // the first, so that the buffers end up holding the first block for pass 2, which
        // refills only the blocks after it (rows of more than `cached` pairs).
        constexpr Index cached = 256; // a multiple of L
        constexpr int nu = nsym - 1;  // products u_1.. (u_0 = 1)
        constexpr Index room = cached + L; // the padding after the last pair of a block
        alignas(64) Real rs[Dim][room];
        alignas(64) Real vs[room];
        alignas(64) Real ws[room];
        alignas(64) Real gs[Dim][room];
        alignas(64) Real dws[room];
        alignas(64) Real kws[room]; // W unweighted (ws is W V with volume weighting)
        alignas(64) Real us[nu][room]; // u_1.., row by row of M: p_1.., then p_a p_b
        Lanes lane[Dim + 1][nsym]; // set by the last block, the first one summed
        int nodes = 0;
        const Index nblocks = (count + cached - 1) / cached;
        // Fills the buffers with the block starting at pair b0; returns its pair count m. The
        // pairs m..m+L-1 are padding with zero volume, so zero weight.
        auto fill = [&](Index b0) __attribute__((always_inline)) {
            const Index m = std::min(cached, count - b0);
            const Index mp = (m + L - 1) / L * L;
            for (Index k = 0; k < m; ++k) { // (a)
                const VecD r = r_of(b0 + k); // x - x_j
                for (int d = 0; d < Dim; ++d)
                    rs[d][k] = r[d];
                vs[k] = vol ? v_of(b0 + k) : 1.0;
            }
            for (int l = 0; l < L; ++l) { // fixed-size stores, not a memset of 0 to 3 pairs
                for (int d = 0; d < Dim; ++d)
                    rs[d][m + l] = 0.0;
                vs[m + l] = 0.0;
            }
            for (Index k = 0; k < mp; ++k) { // (b)
                Real r2 = 0.0;
                for (int d = 0; d < Dim; ++d)
                    r2 += rs[d][k] * rs[d][k];
                ws[k] = r2;
            }
            detail::sqrt_lanes(ws, dws, mp); // |r|, parked in dws
            for (Index k = 0; k < mp; ++k) {
                const KernelSample ks = kernel.sample(dws[k]);
                dws[k] = ks.dw_over_r;
                kws[k] = ks.w;
                ws[k] = ks.w * vs[k];
                const Real dwv = ks.dw_over_r * vs[k];
                Real pv[Dim];
                for (int d = 0; d < Dim; ++d) {
                    gs[d][k] = dwv * rs[d][k];
                    pv[d] = rs[d][k] * (-inv_h);
                    us[d][k] = pv[d];
                }
                int c = Dim;
                for (int ra = 0; ra < Dim; ++ra)
                    for (int cb = ra; cb < Dim; ++cb, ++c)
                        us[c][k] = pv[ra] * pv[cb];
            }
            return m;
        };
        for (Index blk = nblocks - 1; blk >= 0; --blk) {
            const Index b0 = blk * cached;
            const Index m = fill(b0);
            const Index mp = (m + L - 1) / L * L;
            if (dwr_out) {
                if constexpr (std::is_integral_v<DWT>) {
                    for (Index k = 0; k < m; ++k)
                        dwr_out[b0 + k] = encode_dwr<DWT>(dws[k], dwr_inv_unit);
                } else {
                    for (Index k = 0; k < m; ++k)
                        dwr_out[b0 + k] = static_cast<DWT>(dws[k]);
                }
            }
            if (w_out)
                for (Index k = 0; k < m; ++k)
                    w_out[b0 + k] = static_cast<WT>(kws[k]);
            // A pair in the skin (beyond the support) has w = grad w = 0 and adds exact zeros:
            // no branch, which the skin pairs, scattered through the row, would mispredict.
            for (Index k = 0; k < m; ++k)
                nodes += ws[k] != 0.0 ? 1 : 0;
            // (c) one weight row q at a time (row 0: w, giving M; row 1 + d: d w / d x_d,
            // giving dM/dx_d), in L lanes: pair k0 + l adds to lane l of a vector of L doubles
            // (a GCC/Clang vector type: element-wise IEEE operations, no reassociation). One
            // row's nsym sums stay in registers; the loop over k0 is not left to the
            // auto-vectoriser, which turned it into shuffles and scalar in-order sums.
            const bool start = blk == nblocks - 1;
            const int rows_q = full ? Dim + 1 : 1;
            for (int q = 0; q < rows_q; ++q) {
                const Real* wq = q == 0 ? ws : gs[q - 1];
                Lanes sum[nsym];
                for (int e = 0; e < nsym; ++e)
                    sum[e] = start ? Lanes{} : lane[q][e];
                for (Index k0 = 0; k0 < mp; k0 += L) {
                    Lanes wv, uv;
                    load_lanes(wv, wq + k0);
                    sum[0] += wv;
                    for (int e = 1; e < nsym; ++e) {
                        load_lanes(uv, us[e - 1] + k0);
                        sum[e] += uv * wv;
                    }
                }
                for (int e = 0; e < nsym; ++e)
                    lane[q][e] = sum[e];
            }
            if (!full)
                for (int d = 0; d < Dim; ++d) {
                    Lanes sum = start ? Lanes{} : lane[1 + d][0];
                    for (Index k0 = 0; k0 < mp; k0 += L) {
                        Lanes gv;
                        load_lanes(gv, gs[d] + k0);
                        sum += gv; // grad S, for the order-0 fallback
                    }
                    lane[1 + d][0] = sum;
                }
        }
        Real acc[Dim + 1][nsym];
        for (int q = 0; q < Dim + 1; ++q)
            for (int e = 0; e < (full || q == 0 ? nsym : 1); ++e) {
                Real sum = lane[q][e][0];
                for (int l = 1; l < L; ++l)
                    sum += lane[q][e][l];
                acc[q][e] = sum;
            }
        const Real S = acc[0][0];
        VecD dS;
        for (int d = 0; d < Dim; ++d)
            dS[d] = acc[1 + d][0];
        // Entry (ra, cb) of M (col 0) or dM/dx_d (col 1 + d) in acc: the symmetric index.
        auto sym = [](int ra, int cb) {
            const int lo = ra < cb ? ra : cb, hi = ra < cb ? cb : ra;
            return lo * basis_size - lo * (lo - 1) / 2 + (hi - lo);
        };
        MatB M;
        for (int ra = 0; ra < basis_size; ++ra)
            for (int cb = 0; cb < basis_size; ++cb)
                M(ra, cb) = acc[0][sym(ra, cb)];

        MatB Minv;
        const bool weighted = S > 0.0 && std::isfinite(S);
        const int min_nodes = settings.min_nodes > 0 ? settings.min_nodes : 2 * (Dim + 1);
        bool ok = weighted && nodes >= min_nodes;
        if (ok) {
            Real det = 0.0;
            bool invertible = false;
            M.computeInverseAndDetWithCheck(Minv, det, invertible, 0.0);
            ok = invertible && std::isfinite(det) && det != 0.0;
            if (ok) {
                // 1-norm condition number (max column sum of |.|), in plain loops; a NaN or
                // infinite entry of M^{-1} makes it non-finite.
                Real norm_M = 0.0, norm_Minv = 0.0;
                bool finite = true;
                for (int cb = 0; cb < basis_size; ++cb) {
                    Real cm = 0.0, ci = 0.0;
                    for (int ra = 0; ra < basis_size; ++ra) {
                        cm += std::abs(M(ra, cb));
                        ci += std::abs(Minv(ra, cb));
                    }
                    finite = finite && std::isfinite(ci);
                    norm_M = std::max(norm_M, cm);
                    norm_Minv = std::max(norm_Minv, ci);
                }
                const Real cond = norm_M * norm_Minv;
                ok = finite && std::isfinite(cond) && cond <= settings.max_condition;
            }
        }

        if (!ok && !weighted) { // no weight at all: cannot happen with the self pair and V > 0
            for (Index k = 0; k < count; ++k) {
                if (N_out)
                    N_out[k] = 0;
                dN_out[k].setZero();
            }
            if constexpr (interpolate)
                u_out->setZero();
            return false;
        }
        // Pass 2, the outputs, block by block from the buffers (the first block is there from
        // pass 1). Order 1: N_j = w_j a . p_j, grad N_j = w_j g . p_j (+ grad w_j a . p_j for
        // the full derivative); order 0 (the fallback): N_j = w_j / S,
        // grad N_j = grad w_j / S - w_j grad S / S^2.
        // a and g in plain scalars: Eigen temporaries here were built on the stack with narrow
        // stores and read back with wide loads, and the failed store forwarding stalled the
        // loop (measured: a fifth of the MLS time on one instruction).
        Real a[basis_size] = {};
        Real G[Dim][basis_size] = {}; // row d: g_d^T
        alignas(64) Real ns[room];    // N of the block
        VecD u_sum = VecD::Zero();
        const Real inv_S = 1.0 / S;
        if (ok) {
            for (int c = 0; c < basis_size; ++c)
                a[c] = Minv(c, 0);
            // g_d = M^{-1} e_{d+1} / h - M^{-1} (dM/dx_d a)
            for (int d = 0; d < Dim; ++d) {
                Real t[basis_size] = {};
                if (full)
                    for (int ra = 0; ra < basis_size; ++ra)
                        for (int cb = 0; cb < basis_size; ++cb)
                            t[ra] += acc[1 + d][sym(ra, cb)] * a[cb];
                for (int ra = 0; ra < basis_size; ++ra) {
                    Real g = Minv(ra, d + 1) * inv_h;
                    for (int cb = 0; cb < basis_size; ++cb)
                        g -= Minv(ra, cb) * t[cb];
                    G[d][ra] = g;
                }
            }
        }
        for (Index blk = 0; blk < nblocks; ++blk) {
            const Index b0 = blk * cached;
            const Index m = blk == 0 ? std::min(cached, count) : fill(b0);
            DNT* dNb = dN_out + b0;
            if (!ok) {
                for (Index k = 0; k < m; ++k) {
                    const Real w = ws[k];
                    ns[k] = w * inv_S;
                    for (int d = 0; d < Dim; ++d)
                        dNb[k][d] = static_cast<typename DNT::Scalar>(
                            gs[d][k] * inv_S - (w * inv_S * inv_S) * dS[d]);
                }
            } else {
                for (Index k = 0; k < m; ++k) { // element-wise: vectorised
                    const Real w = ws[k];
                    Real ap = a[0];
                    for (int d = 0; d < Dim; ++d)
                        ap += a[1 + d] * us[d][k]; // us[d] = p_{1+d} = -r_d / h
                    for (int e = 0; e < Dim; ++e) {
                        Real gp = G[e][0];
                        for (int d = 0; d < Dim; ++d)
                            gp += G[e][1 + d] * us[d][k];
                        dNb[k][e] = static_cast<typename DNT::Scalar>(full ? w * gp + ap * gs[e][k]
                                                                           : w * gp);
                    }
                    ns[k] = w * ap;
                }
            }
            if (N_out)
                for (Index k = 0; k < m; ++k)
                    N_out[b0 + k] = static_cast<NT>(ns[k]);
            if constexpr (interpolate)
                for (Index k = 0; k < m; ++k) // in the order of the nodes
                    u_sum += Real(static_cast<NT>(ns[k])) * u_of(b0 + k);
        }
        if constexpr (interpolate)
            *u_out = u_sum;
        return ok;
    }
};

} // namespace mlsph
