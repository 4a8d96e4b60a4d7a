#pragma once
// The solver's per-particle arrays (beside the ParticleSet's own), in one registry: the cell sort,
// the memory account and the checkpoint iterate its table of fields, so a field added here is
// never forgotten by any of them (as ParticleSet::for_each_field does for the particle arrays).
#include "mlsph/core/particle_set.hpp"
#include "mlsph/core/types.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <tuple>
#include <vector>

namespace mlsph {

/// Who a solver array belongs to, as the memory account reports it.
enum class FieldOwner { Solver, Integrator };

/// What happens to a solver array when the particles are reordered (the cell sort at the start
/// of a step) or restored from a checkpoint:
///  - Carried: it describes the particle beyond this step (e.g. a wall normal): permuted with
///    the particles, and rebuilt from the restored particles (SolverState holds only those);
///  - Scratch: written before it is read in every evaluation or step (the start-of-step copies,
///    the passes' block sums): neither permuted nor saved;
///  - Rate: the rates of the last evaluation, scratch with the midpoint rule, carried into the
///    next step by PEC (permuted with the particles then, and saved as SolverState::carried).
enum class FieldLifetime { Carried, Scratch, Rate };

template <int Dim>
struct SolverFields {
    using VecD = Vec<Dim>;
    using MatD = Mat<Dim>;
    /// The energy budget's sums of one block of rows (docs/formulation.md, "Energy budget").
    using Tally = std::array<Real, 6>;

    std::vector<VecD> acc_, xdot_, vel_kin_;
    std::vector<VecD> wall_normal_; ///< the wall model's: outward normal at each wall particle
    std::vector<std::uint8_t> active_;
    std::vector<Real> drho_, div_, mu_;
    // In float: bounds for the step need no more digits, and the memory budget per particle is
    // tight (MemoryAccount.BytesPerParticleAndPairFromTheLayout).
    std::vector<float> stiff_;            ///< per row: V eta sum_k |grad N_k| of the nested terms
    std::vector<float> dissipation_rate_; ///< per fluid particle: bound of the dissipative rates
    std::vector<Real> moment_; ///< second moment of the kernel gradient (MorrisNormalised)
    std::vector<VecD> grad_c_; ///< gradient of the kernel sum for the shifting
    std::vector<MatD> stress_;
    std::vector<MatD> grad_v_; ///< MLS velocity gradient, kept for the reconstructed viscosity
    std::vector<VecD> x0_, v0_;
    std::vector<Real> rho0_;
    std::vector<std::uint8_t> reorder_done_; ///< the cell sort's in-place permutation marks
    std::vector<Real> reinit_ratio_; // reinit_density's buffer, kept so the step does not allocate
    std::vector<Tally> tally_active_, tally_fluid_; ///< block sums of pass 1 / of the fluid rows

    /// One row of the registry: the array, its name, owner and lifetime.
    template <class T>
    struct Field {
        std::vector<T> SolverFields::*array;
        const char* name;
        FieldOwner owner;
        FieldLifetime lifetime;
    };

    /// Applies f(array, field) to every registered array.
    template <class F>
    void for_each_field(F&& f) {
        std::apply([&](const auto&... e) { (f(this->*e.array, e), ...); }, fields());
    }
    template <class F>
    void for_each_field(F&& f) const {
        std::apply([&](const auto&... e) { (f(this->*e.array, e), ...); }, fields());
    }

    /// Bytes held (capacities) by the arrays of one owner.
    std::size_t memory_bytes(FieldOwner owner) const {
        std::size_t b = 0;
        for_each_field([&](const auto& v, const auto& e) {
            if (e.owner == owner)
                b += v.capacity() * sizeof(v[0]);
        });
        return b;
    }

    /// The new particle order of ParticleSet::reorder_in_place (k of the result is perm[k] of
    /// the old order), applied to the carried arrays (and the rates, if they are carried); in
    /// place, with the kept marks.
    void permute_carried(std::span<const Index> perm, bool rates_carried) {
        for_each_field([&](auto& v, const auto& e) {
            const bool carried = e.lifetime == FieldLifetime::Carried ||
                                 (rates_carried && e.lifetime == FieldLifetime::Rate);
            if (carried && !v.empty())
                ParticleSet<Dim>::permute_in_place(v, perm, reorder_done_);
        });
    }

private:
    static constexpr auto fields() {
        using S = SolverFields;
        constexpr auto solver = FieldOwner::Solver, integrator = FieldOwner::Integrator;
        constexpr auto carried = FieldLifetime::Carried, scratch = FieldLifetime::Scratch,
                       rate = FieldLifetime::Rate;
        return std::make_tuple(
            Field<VecD>{&S::acc_, "acceleration", solver, rate},
            Field<VecD>{&S::xdot_, "particle velocity", solver, rate},
            Field<VecD>{&S::vel_kin_, "kinematic velocity", solver, scratch},
            Field<VecD>{&S::wall_normal_, "wall normal", solver, carried},
            Field<std::uint8_t>{&S::active_, "active rows", solver, scratch},
            Field<Real>{&S::drho_, "density rate", solver, rate},
            Field<Real>{&S::div_, "velocity divergence", solver, scratch},
            Field<Real>{&S::mu_, "viscosity", solver, scratch},
            Field<MatD>{&S::stress_, "stress", solver, scratch},
            Field<MatD>{&S::grad_v_, "velocity gradient", solver, scratch},
            Field<std::uint8_t>{&S::reorder_done_, "reorder marks", solver, scratch},
            Field<float>{&S::stiff_, "row stiffness", solver, scratch},
            Field<float>{&S::dissipation_rate_, "dissipation rate", solver, rate},
            Field<Real>{&S::reinit_ratio_, "reinit ratio", solver, scratch},
            Field<Real>{&S::moment_, "viscous moment", solver, scratch},
            Field<VecD>{&S::grad_c_, "shifting gradient", solver, scratch},
            Field<Tally>{&S::tally_active_, "pass 1 block sums", solver, scratch},
            Field<Tally>{&S::tally_fluid_, "fluid block sums", solver, scratch},
            Field<VecD>{&S::x0_, "start-of-step position", integrator, scratch},
            Field<VecD>{&S::v0_, "start-of-step velocity", integrator, scratch},
            Field<Real>{&S::rho0_, "start-of-step density", integrator, scratch});
    }
};

} // namespace mlsph
