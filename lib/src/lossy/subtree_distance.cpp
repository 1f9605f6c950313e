#include "lossy/subtree_distance.h"

#include "core/bits.h"
#include "lossy/topology_hash.h"

namespace lsvdag::detail {

namespace {

// Adds the distance below (a, b) to `acc`; false when the topology differs.
// Returns early (true) as soon as acc > limit.
bool descend(const Dag& dag, int h, uint32_t a, uint32_t b, uint64_t limit, uint64_t& acc) {
  if (a == b) return true;
  if (h == kLeafHeight) {
    const uint64_t wa = dag.leaves[a], wb = dag.leaves[b];
    if (blockMask(wa) != blockMask(wb)) return false;
    acc += static_cast<uint64_t>(popcount64(wa ^ wb));
    return true;
  }
  const InteriorLevel& l = dag.level(h);
  if (l.masks[a] != l.masks[b]) return false;
  const uint32_t fa = l.firstChild[a], fb = l.firstChild[b];
  const uint32_t k = l.firstChild[a + 1] - fa;
  for (uint32_t i = 0; i < k; ++i) {
    if (!descend(dag, h - 1, l.children[fa + i], l.children[fb + i], limit, acc)) return false;
    if (acc > limit) return true;
  }
  return true;
}

}  // namespace

uint64_t subtreeDistance(const Dag& dag, int h, uint32_t a, uint32_t b, uint64_t limit) {
  uint64_t acc = 0;
  if (!descend(dag, h, a, b, limit, acc)) return kTopologyDiffers;
  return acc;
}

}  // namespace lsvdag::detail
