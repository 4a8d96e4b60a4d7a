#pragma once
// The pair table in compressed rows: row i lists every j (i itself included) with
// |x_i - x_j| <= radius, sorted by j. Because one radius serves all particles the relation is
// symmetric, and transpose[p] is the pair index of (j, i) for p = (i, j): equation (9) needs
// grad N_i(x_j), which lives in row j, and finds it in O(1).
#include "mlsph/core/types.hpp"

#include <vector>

namespace mlsph {

struct NeighborTable {
    std::vector<PairIndex> offsets{0}; ///< row i is [offsets[i], offsets[i+1])
    std::vector<Index> neighbors;      ///< j of each pair
    std::vector<PairIndex> transpose;  ///< pair index of (j, i)
    Real radius = 0.0;                 ///< the radius the table was built with (support + skin)

    Index num_particles() const { return static_cast<Index>(offsets.size()) - 1; }
    PairIndex num_pairs() const { return static_cast<PairIndex>(neighbors.size()); }
    PairIndex begin(Index i) const { return offsets[static_cast<std::size_t>(i)]; }
    PairIndex end(Index i) const { return offsets[static_cast<std::size_t>(i) + 1]; }
    Index row_size(Index i) const { return static_cast<Index>(end(i) - begin(i)); }
};

} // namespace mlsph
