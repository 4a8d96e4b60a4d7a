#pragma once
// The rate passes of Simulation (included by simulation.hpp): two fused loops over the terms a
// scheme lists (schemes.hpp), each calling the terms' hooks in list order.
//  - Pass 1, every active row (fluid, and wall with fluid within reach): the velocity divergence
//    (and gradient, if a term needs it), then the stress of (11) from the terms' pressure and
//    deviator hooks.
//  - Pass 2, the fluid rows: momentum (9), mass (8) and whatever pairwise terms the scheme
//    holds (the motion (10) is in the MLS pass). Wall rows keep the zero rates mark_active()
//    gave them.
// Every loop gathers into the row it updates, in blocks of tally_block rows whose energy-budget
// sums are added in order: the same bits on any thread count.
#include "mlsph/solver/simulation.hpp"

namespace mlsph {

template <int Dim, class Kernel, class Walls>
template <class SchemeT>
void Simulation<Dim, Kernel, Walls>::rate_passes() {
    auto terms = SchemeT::make(s_);
    using View = PassView<Dim, Kernel, ShapeFunctions, Walls>;
    View v{ps_, fields(), fluids_, mls_, kernel_, domain_, walls_, s_, g_, c_max_, multi_fluid_,
           tally_};
    bool need_L = false, need_L_f = false, pairwise = false;
    term_hooks::each(terms, [&](auto& t) {
        if constexpr (requires { t.prepare(v); })
            t.prepare(v);
        if constexpr (requires { t.needs_velocity_gradient(); })
            need_L = need_L || t.needs_velocity_gradient();
        if constexpr (requires { t.needs_fluid_gradient(); })
            need_L_f = need_L_f || t.needs_fluid_gradient();
        if constexpr (requires { t.pairwise(); })
            pairwise = pairwise || t.pairwise();
    });
    const bool tally = tally_;
    // Pass 1: velocity divergence (and gradient), then the stress of every active particle.
    const Index na = static_cast<Index>(active_list_.size());
#pragma omp parallel for schedule(static)
    for (Index b = 0; b < tally_blocks(na); ++b) {
        Tally part{}; // the energy budget's sums over this block, in order
        // The block's own copies of the terms and the view: locals the compiler keeps in
        // registers (a shared copy would be reloaded after every store to a double array, which
        // can alias it, and the rounding of the fused multiply-adds would follow the reloads).
        auto terms_b = terms;
        const View vb = v;
        const Index k_end = std::min(na, (b + 1) * tally_block);
        for (Index k = b * tally_block; k < k_end; ++k) {
            const Index i = active_list_[static_cast<std::size_t>(k)];
            StressRow<Dim> row;
            row.i = i;
            row.fluid = ps_.kind[i] == ParticleKind::Fluid;
            const VecD vi = vel_kin_[i];
            Real div = 0.0, gsum = 0.0;
            MatD L = MatD::Zero(); // L_ab = dv_a / dx_b
            Real div_f = 0.0;
            MatD L_f = MatD::Zero();
            for (PairIndex p = table_.begin(i); p < table_.end(i); ++p) {
                if (mls_.dWr[p] == 0) // in the skin, beyond the support: grad N_j = 0
                    continue;
                const Index j = table_.neighbors[p];
                const VecD dv = vel_kin_[j] - vi; // sum_j grad N_j = 0: differences cut round-off
                div += dv.dot(grad_N(p));
                if (need_L)
                    L.noalias() += dv * grad_N(p).transpose();
                gsum += grad_N(p).norm();
                if (tally && !walls_.is_wall(ps_, j)) {
                    div_f += vel_kin_[j].dot(grad_N(p));
                    if (need_L_f)
                        L_f.noalias() += vel_kin_[j] * grad_N(p).transpose();
                }
                term_hooks::each(terms_b, [&](auto& t) {
                    if constexpr (requires { t.gradient_pair(vb, row, p, j); })
                        t.gradient_pair(vb, row, p, j);
                });
            }
            div_[i] = div;
            row.div = div;
            row.gsum = gsum;
            row.L = L;
            row.div_f = div_f;
            row.L_f = L_f;
            row.pq = ps_.pressure[i];
            row.p_clipped = row.pq;
            term_hooks::each(terms_b, [&](auto& t) {
                if constexpr (requires { t.pressure(vb, row); })
                    t.pressure(vb, row);
            });
            row.sigma = -row.pq * MatD::Identity();
            term_hooks::each(terms_b, [&](auto& t) {
                if constexpr (requires { t.deviator(vb, row); })
                    t.deviator(vb, row);
            });
            stress_[i] = row.sigma;
            if (tally) {
                // The compression work of (8) against the pressure work of (9) (zero where the
                // two are adjoint).
                const Real V = ps_.volume[i], p = ps_.pressure[i];
                if (row.fluid)
                    part[TallySlot::rate_pressure] += V * p * (div_f - div);
                else
                    part[TallySlot::rate_pressure] += V * p * div_f;
            }
            term_hooks::each(terms_b, [&](auto& t) {
                if constexpr (requires { t.stress_end(vb, row, part); })
                    t.stress_end(vb, row, part);
            });
        }
        tally_active_[static_cast<std::size_t>(b)] = part;
    }
    // Pass 2: the rates of the fluid rows.
    const Real eta2 = 0.01 * s_.h * s_.h;
    const Index nf = static_cast<Index>(fluid_list_.size());
#pragma omp parallel for schedule(static)
    for (Index b = 0; b < tally_blocks(nf); ++b) {
        Tally part{}; // the energy budget's sums over this block, in order
        auto terms_b = terms; // the block's own copies (see pass 1)
        const View vb = v;
        const Index k_end = std::min(nf, (b + 1) * tally_block);
        for (Index k = b * tally_block; k < k_end; ++k) {
            const Index i = fluid_list_[static_cast<std::size_t>(k)];
            if (k + 1 < nf) // the next row's, while this one is summed
                prefetch_transposed_grad_N(fluid_list_[static_cast<std::size_t>(k) + 1]);
            RateRow<Dim> row;
            row.i = i;
            row.fi = ps_.fluid[i];
            row.eos = &fluids_[row.fi].eos;
            row.rho_i = ps_.density[i];
            row.c2 = row.eos->sound_speed() * row.eos->sound_speed();
            const Real rho_i = row.rho_i;
            term_hooks::each(terms_b, [&](auto& t) {
                if constexpr (requires { t.row_begin(vb, row); })
                    t.row_begin(vb, row);
            });
            for (PairIndex p = table_.begin(i); p < table_.end(i); ++p) {
                if (mls_.dWr[p] == 0) // in the skin: N, grad N and grad W all vanish
                    continue;
                const Index j = table_.neighbors[p];
                // m_i dv_i/dt = -sum_j V_j sigma_j grad N_i(x_j): grad N_i(x_j) is in row j.
                const VecD gn_ij = grad_N(table_.transposed(p, j));
                term_hooks::each(terms_b, [&](auto& t) {
                    if constexpr (requires { t.nodal_pair(vb, row, j, gn_ij); })
                        t.nodal_pair(vb, row, j, gn_ij);
                });
                if (j == i || !pairwise)
                    continue;
                // The pairwise terms share one displacement and the kernel gradient (and, for
                // the shifting, the kernel value) of the MLS pass.
                PairGeometry<Dim> pg;
                pg.j = j;
                pg.p = p;
                pg.r = domain_.displacement(ps_.position[i], ps_.position[j]);
                pg.r2 = pg.r.squaredNorm();
                if (!(pg.r2 > 0.0)) // coincident particles: no direction
                    continue;
                pg.dwr = mls_.kernel_gradient(p);
                pg.gw = pg.dwr * pg.r; // grad_i W_ij
                pg.wall = walls_.is_wall(ps_, j);
                const Real rho_sum = rho_i + walls_.density_seen(ps_, j, pg.wall, rho_i);
                pg.inv_r2_rho = 1.0 / ((pg.r2 + eta2) * rho_sum);
                pg.inv_r2 = rho_sum * pg.inv_r2_rho;
                term_hooks::each(terms_b, [&](auto& t) {
                    if constexpr (requires { t.pair(vb, row, pg); })
                        t.pair(vb, row, pg);
                });
            }
            acc_[i] = row.f / ps_.mass[i] + g_; // momentum (9): every term's force on the row
            term_hooks::each(terms_b, [&](auto& t) {
                if constexpr (requires { t.row_end(vb, row, part); })
                    t.row_end(vb, row, part);
            });
        }
        tally_fluid_[static_cast<std::size_t>(b)] = part;
    }
}

} // namespace mlsph
