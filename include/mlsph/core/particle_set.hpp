#pragma once
// Structure-of-arrays particle storage. Every per-particle field lives in its own contiguous
// array so that the pair loops stream through memory; reordering (sorting by cell for locality)
// moves all fields together through for_each_field, so a field added here is never forgotten.
#include "mlsph/core/types.hpp"

#include <cassert>
#include <cstdint>
#include <numeric>
#include <span>
#include <stdexcept>
#include <tuple>
#include <vector>

namespace mlsph {

enum class ParticleKind : std::uint8_t { Fluid = 0, Wall = 1 };

template <int Dim>
class ParticleSet {
public:
    static constexpr int dim = Dim;
    using VecD = Vec<Dim>;

    std::vector<VecD> position;
    std::vector<VecD> velocity;
    std::vector<Real> density;
    std::vector<Real> mass;
    std::vector<Real> volume;
    std::vector<Real> pressure;
    std::vector<std::int32_t>
        fluid; ///< index into the scene's fluid table (walls: the wall material)
    std::vector<ParticleKind> kind;
    std::vector<std::int64_t> id; ///< stable identity that survives reordering

    Index size() const { return static_cast<Index>(position.size()); }
    bool empty() const { return position.empty(); }

    void resize(Index n) {
        for_each_field([n](auto& f) { f.resize(static_cast<std::size_t>(n)); });
    }
    void reserve(Index n) {
        for_each_field([n](auto& f) { f.reserve(static_cast<std::size_t>(n)); });
    }
    void clear() {
        for_each_field([](auto& f) { f.clear(); });
    }

    /// Appends one particle; volume and mass are given, density = mass / volume.
    Index add(const VecD& x, const VecD& v, Real mass_, Real volume_, std::int32_t fluid_id,
              ParticleKind k) {
        const Index i = size();
        position.push_back(x);
        velocity.push_back(v);
        mass.push_back(mass_);
        volume.push_back(volume_);
        density.push_back(mass_ / volume_);
        pressure.push_back(0.0);
        fluid.push_back(fluid_id);
        kind.push_back(k);
        id.push_back(i);
        return i;
    }

    Index count(ParticleKind k) const {
        Index c = 0;
        for (auto q : kind)
            c += (q == k);
        return c;
    }

    /// New order: particle k of the result is particle perm[k] of the old set.
    void reorder(std::span<const Index> perm) {
        ParticleSet scratch;
        reorder(perm, scratch);
    }
    /// The same with the caller's scratch set, which takes the old arrays: reusing it makes a
    /// reorder allocation-free after the first.
    void reorder(std::span<const Index> perm, ParticleSet& scratch) {
        if (static_cast<Index>(perm.size()) != size())
            throw std::invalid_argument("ParticleSet::reorder: permutation size mismatch");
        for_each_field_with(scratch,
                            [&perm](auto& f, auto& tmp) { apply_permutation(f, perm, tmp); });
    }

    /// Gathers v[perm[k]] into position k (v is reused as the destination).
    template <class T, class A>
    static void apply_permutation(std::vector<T, A>& v, std::span<const Index> perm) {
        std::vector<T, A> tmp;
        apply_permutation(v, perm, tmp);
    }
    /// The same through tmp, which ends up holding the old order (and keeps its capacity).
    template <class T, class A>
    static void apply_permutation(std::vector<T, A>& v, std::span<const Index> perm,
                                  std::vector<T, A>& tmp) {
        tmp.resize(v.size());
        for (std::size_t k = 0; k < perm.size(); ++k)
            tmp[k] = v[static_cast<std::size_t>(perm[k])];
        v.swap(tmp);
    }

    /// The same in place, without a second copy of the arrays: each field is permuted along
    /// the cycles of perm, with `done` (one byte a particle, kept by the caller so that a
    /// reorder is allocation-free after the first) marking the positions already filled.
    void reorder_in_place(std::span<const Index> perm, std::vector<std::uint8_t>& done) {
        if (static_cast<Index>(perm.size()) != size())
            throw std::invalid_argument("ParticleSet::reorder: permutation size mismatch");
        for_each_field([&](auto& f) { permute_in_place(f, perm, done); });
    }

    /// v[k] = old v[perm[k]] for every k, in place (perm must be a permutation).
    template <class T, class A>
    static void permute_in_place(std::vector<T, A>& v, std::span<const Index> perm,
                                 std::vector<std::uint8_t>& done) {
        const std::size_t n = perm.size();
        done.assign(n, 0);
        for (std::size_t start = 0; start < n; ++start) {
            if (done[start])
                continue;
            // Follow the cycle start <- perm[start] <- perm[perm[start]] ... back to start.
            T first = v[start];
            std::size_t k = start;
            for (;;) {
                done[k] = 1;
                const auto src = static_cast<std::size_t>(perm[k]);
                if (src == start) {
                    v[k] = first;
                    break;
                }
                v[k] = v[src];
                k = src;
            }
        }
    }

private:
    // The member pointers of every per-particle array: the single list of fields, from which
    // for_each_field and for_each_field_with are made.
    static constexpr auto fields() {
        return std::make_tuple(&ParticleSet::position, &ParticleSet::velocity,
                               &ParticleSet::density, &ParticleSet::mass, &ParticleSet::volume,
                               &ParticleSet::pressure, &ParticleSet::fluid, &ParticleSet::kind,
                               &ParticleSet::id);
    }

public:
    /// Applies `f` to every per-particle array.
    template <class F>
    void for_each_field(F&& f) {
        std::apply([&](auto... m) { (f(this->*m), ...); }, fields());
    }
    template <class F>
    void for_each_field(F&& f) const {
        std::apply([&](auto... m) { (f(this->*m), ...); }, fields());
    }
    /// Bytes held (capacities) by the per-particle arrays.
    std::size_t memory_bytes() const {
        std::size_t b = 0;
        for_each_field([&b](const auto& v) { b += v.capacity() * sizeof(v[0]); });
        return b;
    }
    /// Applies `f(mine, theirs)` to every per-particle array of this set and `other`.
    template <class F>
    void for_each_field_with(ParticleSet& other, F&& f) {
        std::apply([&](auto... m) { (f(this->*m, other.*m), ...); }, fields());
    }
};

} // namespace mlsph
