// The lossless reduction with references redirected on the way, and the
// exact comparison of a Dag with its redirected self (for the lossy pass).
#pragma once

#include <cstdint>
#include <vector>

#include "lsvdag/dag.h"
#include "lsvdag/diff.h"

namespace lsvdag::detail {

/// Rewire maps: every reference to node c of height h means rewire[h][c];
/// rewire[h] may be empty (no change at that height) and the vector may be
/// shorter than levels + 1. The root is never redirected.
using Rewire = std::vector<std::vector<uint32_t>>;

/// reduce(dag) with `rewire` applied to every reference first. Saves the
/// copy of the Dag that rewiring would otherwise need.
Dag reduceRewired(const Dag& dag, const Rewire& rewire);

/// The same, consuming `dag` and `rewire`: each input height and its map are
/// freed once merged, so the input and the result are never held whole at once.
Dag reduceRewired(Dag&& dag, Rewire&& rewire);

/// diffVoxels(dag, reduceRewired(dag, rewire)) without building the result:
/// a memoised walk of `dag` against itself with `rewire` applied on one side.
/// Pairs of a node with itself whose subtree holds no redirected reference
/// are equal and are not walked. `dag` must be well formed.
VoxelDiff diffRewired(const Dag& dag, const Rewire& rewire);

/// voxelCount() of a Dag already known to be well formed (checkStructure()),
/// without checking it again and holding two heights' counts at a time.
uint64_t voxelCountOfWellFormed(const Dag& dag);

}  // namespace lsvdag::detail
