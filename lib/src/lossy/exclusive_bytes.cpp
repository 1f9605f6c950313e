#include "lossy/exclusive_bytes.h"

#include <algorithm>

#include "core/bits.h"
#include "lossy/topology_hash.h"

namespace lsvdag::detail {

uint64_t nodePaperBytes(const Dag& dag, int h, uint32_t id) {
  if (h == kLeafHeight)
    return 4 * (1 + static_cast<uint64_t>(popcount8(blockMask(dag.leaves[id]))));
  const InteriorLevel& l = dag.level(h);
  return 4 * (1 + l.firstChild[id + 1] - l.firstChild[id]);
}

uint64_t exclusiveBytes(const Dag& dag, const std::vector<std::vector<uint64_t>>& erc, int h,
                        uint32_t member, ExclusiveWalk& w, std::vector<std::vector<uint8_t>>* flags,
                        uint8_t keep, uint8_t mark) {
  const uint64_t base = erc[static_cast<size_t>(h)][member];
  uint64_t bytes = nodePaperBytes(dag, h, member);
  if (h == kLeafHeight + 1) {
    // Only leaves below (most calls): each distinct child with its count of
    // occurrences among the member's children, without the general walk.
    const InteriorLevel& l = dag.level(h);
    const uint32_t b = l.firstChild[member], e = l.firstChild[member + 1];
    const std::vector<uint64_t>& el = erc[kLeafHeight];
    std::vector<uint8_t>* f = flags ? &(*flags)[kLeafHeight] : nullptr;
    for (uint32_t i = b; i < e; ++i) {
      const uint32_t leaf = l.children[i];
      bool repeat = false;
      for (uint32_t j = b; j < i && !repeat; ++j) repeat = l.children[j] == leaf;
      if (repeat) continue;
      uint64_t count = 1;
      for (uint32_t j = i + 1; j < e; ++j) count += l.children[j] == leaf ? 1 : 0;
      if (count * base != el[leaf]) continue;
      if (f && ((*f)[leaf] & keep)) continue;
      bytes += nodePaperBytes(dag, kLeafHeight, leaf);
      if (f) (*f)[leaf] |= mark;
    }
    return bytes;
  }
  w.here.assign(1, {member, 1});
  for (int k = h; k > kLeafHeight && !w.here.empty(); --k) {
    const InteriorLevel& l = dag.level(k);
    w.below.clear();
    for (const auto& [node, count] : w.here) {
      for (uint32_t c = l.firstChild[node]; c < l.firstChild[node + 1]; ++c)
        w.below.emplace_back(l.children[c], count);
    }
    std::sort(w.below.begin(), w.below.end());
    w.here.clear();
    const std::vector<uint64_t>& e = erc[static_cast<size_t>(k - 1)];
    std::vector<uint8_t>* f = flags ? &(*flags)[static_cast<size_t>(k - 1)] : nullptr;
    for (size_t i = 0; i < w.below.size();) {
      // One node's occurrences inside the member's, summed.
      uint64_t count = 0;
      size_t j = i;
      for (; j < w.below.size() && w.below[j].first == w.below[i].first; ++j)
        count += w.below[j].second;
      const uint32_t node = w.below[i].first;
      i = j;
      // Only exclusive nodes can have exclusive descendants.
      if (count * base != e[node]) continue;
      if (f && ((*f)[node] & keep)) continue;
      bytes += nodePaperBytes(dag, k - 1, node);
      if (f) (*f)[node] |= mark;
      w.here.emplace_back(node, count);
    }
  }
  return bytes;
}

}  // namespace lsvdag::detail
