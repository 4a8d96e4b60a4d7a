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
    /// Applies `f(mine, theirs)` to every per-particle array of this set and `other`.
    template <class F>
    void for_each_field_with(ParticleSet& other, F&& f) {
        std::apply([&](auto... m) { (f(this->*m, other.*m), ...); }, fields());
    }
};

} // namespace mlsph
