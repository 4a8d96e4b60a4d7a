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
#include <cmath>
#include <cstdint>
#include <vector>

namespace mlsph {

struct MlsSettings {
    MlsWeighting weighting = MlsWeighting::Classical;
    MlsDerivative derivative = MlsDerivative::Full;
    Real max_condition = 1e6; ///< 1-norm condition number of M above which order 0 is used
};

template <int Dim>
class MlsShapeFunctions {
public:
    static constexpr int basis_size = Dim + 1;
    using VecD = Vec<Dim>;
    using VecB = Eigen::Matrix<Real, basis_size, 1>;
    using MatB = Eigen::Matrix<Real, basis_size, basis_size>;

    std::vector<Real> N;                ///< N_j(x_i) for pair p = (i, j)
    std::vector<VecD> dN;               ///< grad N_j(x_i) for pair p = (i, j)
    std::vector<std::uint8_t> fallback; ///< per point: 1 if the order-0 fallback was used
    Index fallback_count = 0;

    /// Evaluates N and grad N at every particle position x_i for every pair of the table.
    /// Only rows with active[i] != 0 are computed when `active` is given (others are left
    /// untouched; used to skip work a scene does not need).
    template <class Kernel>
    void compute(const Kernel& kernel, const std::vector<VecD>& x, const std::vector<Real>& volume,
                 const NeighborTable& table, const MlsSettings& settings,
                 const Domain<Dim>& domain = {}) {
        const Index n = table.num_particles();
        N.resize(static_cast<std::size_t>(table.num_pairs()));
        dN.resize(static_cast<std::size_t>(table.num_pairs()));
        fallback.assign(static_cast<std::size_t>(n), 0);
        Index count = 0;
#pragma omp parallel for schedule(static) reduction(+ : count)
        for (Index i = 0; i < n; ++i)
            count += compute_row(kernel, x, volume, table, settings, domain, i) ? 0 : 1;
        fallback_count = count;
    }

    /// One point: returns false if it fell back to order 0.
    template <class Kernel>
    bool compute_row(const Kernel& kernel, const std::vector<VecD>& x,
                     const std::vector<Real>& volume, const NeighborTable& table,
                     const MlsSettings& settings, const Domain<Dim>& domain, Index i) {
        const Real inv_h = 1.0 / kernel.h();
        const bool full = settings.derivative == MlsDerivative::Full;
        const bool vol = settings.weighting == MlsWeighting::VolumeWeighted;
        const PairIndex b = table.begin(i), e = table.end(i);

        // Pass 1: weights, their gradients and the moments. w and grad w are parked in N and
        // dN and turned into shape functions in pass 2.
        MatB M = MatB::Zero();
        std::array<MatB, Dim> dM;
        for (auto& m : dM)
            m.setZero();
        Real S = 0.0;
        VecD dS = VecD::Zero();
        for (PairIndex p = b; p < e; ++p) {
            const Index j = table.neighbors[p];
            const VecD r = domain.displacement(x[i], x[j]); // x_i - x_j
            const Real vj = vol ? volume[j] : 1.0;
            const Real w = kernel.value(r.norm()) * vj;
            const VecD dw = kernel.gradient(r) * vj;
            N[p] = w;
            dN[p] = dw;
            VecB pj;
            pj[0] = 1.0;
            pj.template tail<Dim>() = -r * inv_h;
            M.noalias() += w * pj * pj.transpose();
            if (full) {
                const MatB ppT = pj * pj.transpose();
                for (int k = 0; k < Dim; ++k)
                    dM[k].noalias() += dw[k] * ppT;
            }
            S += w;
            dS += dw;
        }

        MatB Minv;
        bool ok = S > 0.0 && std::isfinite(S);
        if (ok) {
            Real det = 0.0;
            bool invertible = false;
            M.computeInverseAndDetWithCheck(Minv, det, invertible, 0.0);
            ok = invertible && std::isfinite(det) && det != 0.0 && Minv.allFinite();
            if (ok) {
                const Real cond = M.cwiseAbs().colwise().sum().maxCoeff() *
                                  Minv.cwiseAbs().colwise().sum().maxCoeff();
                ok = std::isfinite(cond) && cond <= settings.max_condition;
            }
        }

        if (!ok) {
            fallback[static_cast<std::size_t>(i)] = 1;
            if (!(S > 0.0) || !std::isfinite(S)) {
                // No weight at all (cannot happen with the self pair and V > 0): N = 0.
                for (PairIndex p = b; p < e; ++p) {
                    N[p] = 0.0;
                    dN[p].setZero();
                }
                return false;
            }
            const Real inv_S = 1.0 / S;
            for (PairIndex p = b; p < e; ++p) {
                const Real w = N[p];
                N[p] = w * inv_S;
                dN[p] = dN[p] * inv_S - (w * inv_S * inv_S) * dS;
            }
            return false;
        }

        const VecB a = Minv.col(0);
        Eigen::Matrix<Real, Dim, basis_size> G; // row k: g_k^T
        for (int k = 0; k < Dim; ++k) {
            VecB g = Minv.col(k + 1) * inv_h;
            if (full)
                g.noalias() -= Minv * (dM[k] * a);
            G.row(k) = g.transpose();
        }

        for (PairIndex p = b; p < e; ++p) {
            const Index j = table.neighbors[p];
            const VecD r = domain.displacement(x[i], x[j]);
            VecB pj;
            pj[0] = 1.0;
            pj.template tail<Dim>() = -r * inv_h;
            const Real w = N[p];
            const Real ap = a.dot(pj);
            VecD grad = w * (G * pj);
            if (full)
                grad += ap * dN[p];
            N[p] = w * ap;
            dN[p] = grad;
        }
        return true;
    }
};

} // namespace mlsph
