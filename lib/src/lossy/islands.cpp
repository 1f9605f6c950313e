#include "lossy/islands.h"

#include <numeric>

namespace lsvdag::detail {

DisjointSets::DisjointSets(uint32_t n) : parent_(n), size_(n, 1) {
  std::iota(parent_.begin(), parent_.end(), 0u);
}

uint32_t DisjointSets::find(uint32_t v) {
  while (parent_[v] != v) {
    parent_[v] = parent_[parent_[v]];
    v = parent_[v];
  }
  return v;
}

void DisjointSets::unite(uint32_t a, uint32_t b) {
  a = find(a);
  b = find(b);
  if (a == b) return;
  if (size_[a] < size_[b]) std::swap(a, b);
  parent_[b] = a;
  size_[a] += size_[b];
}

std::vector<Island> findIslands(uint32_t n, const std::vector<WeightedEdge>& edges) {
  DisjointSets sets(n);
  for (const WeightedEdge& e : edges) sets.unite(e.a, e.b);
  // Number islands by their lowest vertex; vertices join in increasing order.
  std::vector<uint32_t> islandOf(n, UINT32_MAX);  // by root
  std::vector<uint32_t> local(n, 0);
  std::vector<uint32_t> degree(n, 0);
  for (const WeightedEdge& e : edges) {
    ++degree[e.a];
    ++degree[e.b];
  }
  std::vector<Island> islands;
  for (uint32_t v = 0; v < n; ++v) {
    if (degree[v] == 0) continue;
    const uint32_t r = sets.find(v);
    if (islandOf[r] == UINT32_MAX) {
      islandOf[r] = static_cast<uint32_t>(islands.size());
      islands.emplace_back();
    }
    Island& island = islands[islandOf[r]];
    local[v] = static_cast<uint32_t>(island.vertices.size());
    island.vertices.push_back(v);
  }
  for (const WeightedEdge& e : edges) {
    Island& island = islands[islandOf[sets.find(e.a)]];
    island.edges.push_back({local[e.a], local[e.b], e.weight});
  }
  return islands;
}

}  // namespace lsvdag::detail
