#pragma once
// The pair table in compressed rows: row i lists every j (i itself included) with
// |x_i - x_j| <= radius, sorted by j. Because one radius serves all particles the relation is
// symmetric, and the transposed pair (j, i) of p = (i, j) is found in O(1): equation (9) needs
// grad N_i(x_j), which lives in row j. It is stored as its slot within row j (2 bytes a pair
// instead of an 8-byte pair index): transposed(p) = begin(j) + transpose_slot[p].
#include "mlsph/core/types.hpp"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace mlsph {

struct NeighborTable {
    using Slot = std::uint16_t;
    /// The longest row a table can hold (the slot type's range); the search throws beyond it.
    static constexpr Index max_row_size = std::numeric_limits<Slot>::max();

    std::vector<PairIndex> offsets{0}; ///< row i is [offsets[i], offsets[i+1])
    std::vector<Index> neighbors;      ///< j of each pair
    std::vector<Slot> transpose_slot;  ///< position of (j, i) within row j
    Real radius = 0.0;                 ///< the radius the table was built with (support + skin)

    Index num_particles() const { return static_cast<Index>(offsets.size()) - 1; }
    PairIndex num_pairs() const { return static_cast<PairIndex>(neighbors.size()); }
    PairIndex begin(Index i) const { return offsets[static_cast<std::size_t>(i)]; }
    PairIndex end(Index i) const { return offsets[static_cast<std::size_t>(i) + 1]; }
    Index row_size(Index i) const { return static_cast<Index>(end(i) - begin(i)); }
    /// The pair index of (j, i) for p = (i, j).
    PairIndex transposed(PairIndex p) const {
        return transposed(p, neighbors[static_cast<std::size_t>(p)]);
    }
    /// The same when j = neighbors[p] is at hand.
    PairIndex transposed(PairIndex p, Index j) const {
        return begin(j) + transpose_slot[static_cast<std::size_t>(p)];
    }
    /// Bytes held (capacities) by the table's arrays.
    std::size_t memory_bytes() const {
        return offsets.capacity() * sizeof(PairIndex) + neighbors.capacity() * sizeof(Index) +
               transpose_slot.capacity() * sizeof(Slot);
    }
};

/// Room for n pairs: n plus 4 % and 256. A pair array that must grow gets this much, so that the
/// small growth of the pair count from one build to the next (a compression) does not reallocate
/// at every build, and it never gets std::vector's doubling, which would hold twice the pairs'
/// bytes for the rest of the run (docs/performance.md, "Memory").
inline std::size_t pair_room(std::size_t n) {
    return n + n / 25 + 256;
}

/// v.resize(n), growing to pair_room(n) when it must grow.
template <class T>
void resize_pairs(std::vector<T>& v, std::size_t n) {
    if (n > v.capacity())
        v.reserve(pair_room(n));
    v.resize(n);
}

} // namespace mlsph
