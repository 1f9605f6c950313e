#include "lossy/islands.h"

#include <cstddef>
#include <numeric>
#include <utility>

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

std::vector<Island> findIslands(uint32_t n, std::vector<std::vector<WeightedEdge>>&& parts) {
  DisjointSets sets(n);
  std::vector<uint32_t> tag(n, 0);  // a vertex's degree, then its island
  for (const std::vector<WeightedEdge>& part : parts) {
    for (const WeightedEdge& e : part) {
      sets.unite(e.a, e.b);
      ++tag[e.a];
      ++tag[e.b];
    }
  }
  // Number islands by their lowest vertex; vertices join in increasing order.
  std::vector<uint32_t> islandOf(n, UINT32_MAX);  // by root
  std::vector<uint32_t> local(n, 0);
  std::vector<Island> islands;
  for (uint32_t v = 0; v < n; ++v) {
    if (tag[v] == 0) continue;
    const uint32_t r = sets.find(v);
    if (islandOf[r] == UINT32_MAX) {
      islandOf[r] = static_cast<uint32_t>(islands.size());
      islands.emplace_back();
    }
    Island& island = islands[islandOf[r]];
    local[v] = static_cast<uint32_t>(island.vertices.size());
    island.vertices.push_back(v);
    tag[v] = islandOf[r];
  }
  // Exact sizes first, so the islands' edge arrays are allocated once.
  std::vector<uint32_t> edgeCount(islands.size(), 0);
  for (const std::vector<WeightedEdge>& part : parts) {
    for (const WeightedEdge& e : part) ++edgeCount[tag[e.a]];
  }
  for (size_t i = 0; i < islands.size(); ++i) islands[i].edges.reserve(edgeCount[i]);
  for (std::vector<WeightedEdge>& part : parts) {
    for (const WeightedEdge& e : part)
      islands[tag[e.a]].edges.push_back({local[e.a], local[e.b], e.weight});
    std::vector<WeightedEdge>().swap(part);
  }
  return islands;
}

std::vector<Island> findIslands(uint32_t n, const std::vector<WeightedEdge>& edges) {
  std::vector<std::vector<WeightedEdge>> parts(1, edges);
  return findIslands(n, std::move(parts));
}

}  // namespace lsvdag::detail
