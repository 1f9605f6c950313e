// Cross-level merging (format-spec/lsvdag-format.md §12.2): a stored subtree
// equal to the top of a subtree of a greater height is not stored; its
// references go to that node instead, read truncated to their own height.
//
// The truncation of a node X of height g to height a < g, T(X, a), is X's
// subtree at 2^(g-a) times the voxel size: a coarse voxel is set where any
// voxel of its block is. At the leaf height a brick's byte o is the
// occupancy of X's child o (its child mask; for a leaf, which of its eight
// bytes are non-zero).
#pragma once

#include <vector>

#include "format/compact/symmetry.h"
#include "lsvdag/dag.h"

namespace lsvdag::detail::compact {

/// `dag` as a RefDag whose references all carry the identity: the input of
/// the compact variant's cross-level merge.
RefDag refDagOf(const Dag& dag);
/// The same, taking `dag` over: each height is freed once copied.
RefDag refDagOf(Dag&& dag);

/// Merges `r` (a RefDag from reduceSymmetric() with `transforms`, from
/// refDagOf() without) across heights, in canonical form (§12.2): top-down,
/// a node A of height a, reached from the nodes kept at height a + 1 and
/// referenced u times by all of height a + 1 (kept or not), is removed when the truncation to
/// height a of a node kept at a greater height equals it (up to a symmetry with `transforms`, else
/// exactly) and u + 2 is less than A's weight (8 for a leaf, 2 + 2 per child
/// for an interior node; with `everyMatch`, always). The references to it go
/// to the smallest such height, then the smallest such node, as cross-level
/// references (Ref::level) carrying the smallest transform that gives the
/// subtree. Nodes no longer reached are dropped and each height renumbered
/// in its order. The voxel set is unchanged. The result does not depend on
/// `threads`.
void mergeAcrossLevels(RefDag& r, bool transforms, int threads, bool everyMatch = false);

/// The same for the compact-cross variant on a Dag (exact matches), whose
/// references stay ids: a child with kCrossBit set is the cross-level
/// reference cross[h][child & ~kCrossBit] of its height h (`cross` is
/// resized to levels + 1). Every height must have fewer than 2^31 nodes.
void mergeAcrossLevels(Dag& dag, std::vector<std::vector<Ref>>& cross, int threads,
                       bool everyMatch = false);
constexpr uint32_t kCrossBit = 0x80000000u;

/// The occupancy of a leaf word as a child mask: bit b set where byte b is
/// not zero.
inline uint8_t leafOccupancy(uint64_t w) {
  uint8_t m = 0;
  for (int b = 0; b < 8; ++b) {
    if ((w >> (8 * b) & 0xFF) != 0) m = static_cast<uint8_t>(m | 1u << b);
  }
  return m;
}

}  // namespace lsvdag::detail::compact
