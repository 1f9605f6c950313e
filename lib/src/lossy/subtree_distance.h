// Voxel difference of two subtrees of equal topology (docs/lossy-pass.md §7), by
// simultaneous descent with early abort.
#pragma once

#include <cstdint>

#include "lsvdag/dag.h"

namespace lsvdag::detail {

/// Returned when the two subtrees differ above their 2³ bricks.
constexpr uint64_t kTopologyDiffers = UINT64_MAX;

/// Hamming distance between the voxel sets of nodes a and b of height h.
/// Returns kTopologyDiffers when their child masks (or, at leaves, their
/// block masks) differ anywhere. Stops early and returns some value > limit
/// once the distance is known to exceed `limit`. Identical children are
/// skipped without descending.
///
/// `freedom` lets the structure of the lowest heights differ (the
/// rate-distortion method's looseTopology, docs/lossy-pass.md §16.2): 1,
/// leaves' block masks; 2, also height-3 child masks (a leaf present in one
/// only counts all its voxels). 0 is the paper's rule above.
uint64_t subtreeDistance(const Dag& dag, int h, uint32_t a, uint32_t b,
                         uint64_t limit = UINT64_MAX - 1, int freedom = 0);

}  // namespace lsvdag::detail
