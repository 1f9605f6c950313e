#include "lossy/topology_hash.h"

#include "core/bits.h"

namespace lsvdag::detail {

uint64_t leafTopologyHash(uint64_t leaf) { return mix64(0x9e3779b97f4a7c15ULL + blockMask(leaf)); }

uint64_t interiorTopologyHash(uint8_t mask, const uint64_t* childHashes, int count) {
  uint64_t h = mix64(0xc2b2ae3d27d4eb4fULL ^ mask);
  for (int i = 0; i < count; ++i) h = mix64(h ^ (childHashes[i] + 0x165667b19e3779f9ULL));
  return h;
}

std::vector<uint64_t> topologyHashesAt(const Dag& dag, int h, const std::vector<uint64_t>& below) {
  std::vector<uint64_t> here;
  if (h == kLeafHeight) {
    here.resize(dag.leaves.size());
    for (size_t i = 0; i < dag.leaves.size(); ++i) here[i] = leafTopologyHash(dag.leaves[i]);
    return here;
  }
  const InteriorLevel& l = dag.level(h);
  here.resize(l.nodeCount());
  uint64_t kids[8];
  for (uint32_t n = 0; n < l.nodeCount(); ++n) {
    const uint32_t first = l.firstChild[n];
    const int k = static_cast<int>(l.firstChild[n + 1] - first);
    for (int i = 0; i < k; ++i) kids[i] = below[l.children[first + static_cast<uint32_t>(i)]];
    here[n] = interiorTopologyHash(l.masks[n], kids, k);
  }
  return here;
}

std::vector<std::vector<uint64_t>> topologyHashes(const Dag& dag) {
  std::vector<std::vector<uint64_t>> t(static_cast<size_t>(dag.levels + 1));
  if (dag.empty()) return t;
  for (int h = kLeafHeight; h <= dag.levels; ++h) {
    t[static_cast<size_t>(h)] =
        topologyHashesAt(dag, h, h > kLeafHeight ? t[static_cast<size_t>(h - 1)] : t[0]);
  }
  return t;
}

}  // namespace lsvdag::detail
