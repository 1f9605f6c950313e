#include "lossy/reference_counts.h"

namespace lsvdag::detail {

std::vector<std::vector<uint64_t>> effectiveRefCounts(const Dag& dag) {
  std::vector<std::vector<uint64_t>> erc(static_cast<size_t>(dag.levels + 1));
  if (dag.empty()) return erc;
  for (int h = 2; h <= dag.levels; ++h) erc[static_cast<size_t>(h)].assign(dag.nodeCount(h), 0);
  erc[static_cast<size_t>(dag.levels)][0] = 1;
  for (int h = dag.levels; h >= 3; --h) {
    const InteriorLevel& l = dag.level(h);
    const std::vector<uint64_t>& here = erc[static_cast<size_t>(h)];
    std::vector<uint64_t>& below = erc[static_cast<size_t>(h - 1)];
    for (uint32_t n = 0; n < l.nodeCount(); ++n) {
      for (uint32_t c = l.firstChild[n]; c < l.firstChild[n + 1]; ++c)
        below[l.children[c]] += here[n];
    }
  }
  return erc;
}

}  // namespace lsvdag::detail
