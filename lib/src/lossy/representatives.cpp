#include "lossy/representatives.h"

#include <algorithm>

namespace lsvdag::detail {

std::vector<uint32_t> chooseRepresentatives(const std::vector<uint32_t>& cluster,
                                            const std::vector<WeightedEdge>& edges) {
  uint32_t clusters = 0;
  for (uint32_t c : cluster) clusters = std::max(clusters, c + 1);
  std::vector<double> sum(cluster.size(), 0.0);
  for (const WeightedEdge& e : edges) {
    if (cluster[e.a] != cluster[e.b]) continue;
    sum[e.a] += e.weight;
    sum[e.b] += e.weight;
  }
  std::vector<uint32_t> rep(clusters, UINT32_MAX);
  for (uint32_t v = 0; v < cluster.size(); ++v) {
    uint32_t& r = rep[cluster[v]];
    // Sums of equal weights in another order may differ in the last bits.
    if (r == UINT32_MAX || sum[v] > sum[r] + 1e-9) r = v;
  }
  return rep;
}

}  // namespace lsvdag::detail
