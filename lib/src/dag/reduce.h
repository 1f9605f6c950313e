// reduce() with references redirected on the way (for the lossy pass).
#pragma once

#include <cstdint>
#include <vector>

#include "lsvdag/dag.h"

namespace lsvdag::detail {

/// reduce(dag) where every reference to node c of height h is first replaced
/// by rewire[h][c]; rewire[h] may be empty (no change at that height) and
/// `rewire` may be shorter than levels + 1. The root is never redirected.
/// Saves the copy of the Dag that rewiring would otherwise need.
Dag reduceRewired(const Dag& dag, const std::vector<std::vector<uint32_t>>& rewire);

}  // namespace lsvdag::detail
