#include "lossy/subtree_distance.h"

#include "core/bits.h"
#include "lossy/topology_hash.h"

namespace lsvdag::detail {

namespace {

// Adds the distance below (a, b) to `acc`; false when the structure
// differs above what `freedom` allows. Returns early (true) as soon as
// acc > limit.
bool descend(const Dag& dag, int h, uint32_t a, uint32_t b, uint64_t limit, int freedom,
             uint64_t& acc) {
  if (a == b) return true;
  if (h == kLeafHeight) {
    const uint64_t wa = dag.leaves[a], wb = dag.leaves[b];
    if (freedom < 1 && blockMask(wa) != blockMask(wb)) return false;
    acc += static_cast<uint64_t>(popcount64(wa ^ wb));
    return true;
  }
  const InteriorLevel& l = dag.level(h);
  const uint8_t ma = l.masks[a], mb = l.masks[b];
  uint32_t ca = l.firstChild[a], cb = l.firstChild[b];
  if (ma == mb) {
    const uint32_t k = l.firstChild[a + 1] - ca;
    for (uint32_t i = 0; i < k; ++i) {
      if (!descend(dag, h - 1, l.children[ca + i], l.children[cb + i], limit, freedom, acc))
        return false;
      if (acc > limit) return true;
    }
    return true;
  }
  if (h != 3 || freedom < 2) return false;
  for (int o = 0; o < 8; ++o) {
    const bool inA = ma >> o & 1, inB = mb >> o & 1;
    uint64_t x = 0;
    if (inA) x = dag.leaves[l.children[ca++]];
    if (inB) x ^= dag.leaves[l.children[cb++]];
    acc += static_cast<uint64_t>(popcount64(x));
  }
  return true;
}

}  // namespace

uint64_t subtreeDistance(const Dag& dag, int h, uint32_t a, uint32_t b, uint64_t limit,
                         int freedom) {
  uint64_t acc = 0;
  if (!descend(dag, h, a, b, limit, freedom, acc)) return kTopologyDiffers;
  return acc;
}

}  // namespace lsvdag::detail
