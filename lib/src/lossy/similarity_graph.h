// The paper method's similarity graphs (docs/lossy-pass.md §§6-7): the
// one-bit-flip edges of height 2 and, above it, the candidates grouped by
// topology hash and the edges inside whole groups.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "lossy/markov_clustering.h"
#include "lsvdag/dag.h"

namespace lsvdag::detail {

/// Edges found in blocks, each block's in its own part, in order.
using EdgeParts = std::vector<std::vector<WeightedEdge>>;

size_t edgeCount(const EdgeParts& parts);

/// Similarity graph of the leaf candidates `cand`: one-bit flips that keep
/// the leaves' block masks equal. Edges join candidate indices;
/// `comparisons` is set to the flips looked up.
EdgeParts leafEdges(const Dag& dag, const std::vector<uint32_t>& cand, uint64_t m, int threads,
                    uint64_t& comparisons);

// Candidates of one interior height sorted by topology hash, with the end
// of each one's group of equal hashes. Only a group's members can be similar,
// so an island never spans two groups.
struct Groups {
  std::vector<uint32_t> sorted;  // candidate indices, by (topology hash, index)
  std::vector<uint32_t> end;     // per position: end of its group
};

/// The groups of `cand` (node ids of one height) by their topology hashes
/// `topo`; `comparisons` grows by the pairs inside groups.
Groups topologyGroups(const std::vector<uint32_t>& cand, const std::vector<uint64_t>& topo,
                      uint64_t& comparisons);

/// Similarity graph of the whole groups at positions [first, last) of `g`,
/// in batch-local vertex ids: local[p - first] for position p.
EdgeParts groupEdges(const Dag& dag, int h, const std::vector<uint32_t>& cand, const Groups& g,
                     size_t first, size_t last, const std::vector<uint32_t>& local, uint64_t m,
                     int threads);

}  // namespace lsvdag::detail
