#include "lossy/similarity_graph.h"

#include <algorithm>
#include <functional>
#include <utility>

#include "core/bits.h"
#include "core/parallel.h"
#include "lossy/leaf_similarity.h"
#include "lossy/subtree_distance.h"
#include "lossy/topology_hash.h"

namespace lsvdag::detail {
namespace {

// Compares row i of the height-3 candidates with rows i+1 .. end-1 of its
// topology group and calls found(j, d) for each within m voxels. `words`
// holds eight leaf words per row, `shapes` each row's exact topology.
using FoundPair = std::function<void(size_t, uint64_t)>;
template <int (*Popcount)(uint64_t)>
inline void compareRows(const uint64_t* words, const uint64_t* shapes, size_t i, size_t end,
                        uint64_t m, const FoundPair& found) {
  const uint64_t* a = words + i * 8;
  for (size_t j = i + 1; j < end; ++j) {
    if (shapes[j] != shapes[i]) continue;  // a topology hash collision
    const uint64_t* b = words + j * 8;
    uint64_t d = 0;
    for (int o = 0; o < 8; ++o) d += static_cast<uint64_t>(Popcount(a[o] ^ b[o]));
    if (d <= m) found(j, d);
  }
}
using Height3Rows = void (*)(const uint64_t*, const uint64_t*, size_t, size_t, uint64_t,
                             const FoundPair&);

void compareRowsPortable(const uint64_t* words, const uint64_t* shapes, size_t i, size_t end,
                         uint64_t m, const FoundPair& found) {
  compareRows<popcount64>(words, shapes, i, end, m, found);
}

#if defined(__x86_64__) && !defined(__POPCNT__)
// The same loop with the popcount instruction, for processors that have it.
__attribute__((target("popcnt"))) inline int hardwarePopcount(uint64_t v) {
  return __builtin_popcountll(v);
}
__attribute__((target("popcnt"))) void compareRowsPopcnt(const uint64_t* words,
                                                         const uint64_t* shapes, size_t i,
                                                         size_t end, uint64_t m,
                                                         const FoundPair& found) {
  const uint64_t* a = words + i * 8;
  for (size_t j = i + 1; j < end; ++j) {
    if (shapes[j] != shapes[i]) continue;
    const uint64_t* b = words + j * 8;
    uint64_t d = 0;
    for (int o = 0; o < 8; ++o) d += static_cast<uint64_t>(hardwarePopcount(a[o] ^ b[o]));
    if (d <= m) found(j, d);
  }
}
Height3Rows height3Rows() {
  return __builtin_cpu_supports("popcnt") ? compareRowsPopcnt : compareRowsPortable;
}
#else
Height3Rows height3Rows() { return compareRowsPortable; }
#endif

}  // namespace

size_t edgeCount(const EdgeParts& parts) {
  size_t n = 0;
  for (const auto& part : parts) n += part.size();
  return n;
}

EdgeParts leafEdges(const Dag& dag, const std::vector<uint32_t>& cand, uint64_t m, int threads,
                    uint64_t& comparisons) {
  EdgeParts parts;
  if (cand.size() < 2) return parts;
  const double w = 1.0 - 1.0 / static_cast<double>(m + 1);
  constexpr size_t kBlock = 4096;
  std::vector<std::pair<uint64_t, uint32_t>> sorted(cand.size());
  for (size_t i = 0; i < cand.size(); ++i)
    sorted[i] = {dag.leaves[cand[i]], static_cast<uint32_t>(i)};
  std::sort(sorted.begin(), sorted.end());
  std::vector<uint64_t> words(sorted.size());
  for (size_t i = 0; i < sorted.size(); ++i) words[i] = sorted[i].first;
  comparisons = 64 * words.size();  // one-bit flips looked up
  parts.resize((words.size() + kBlock - 1) / kBlock);
  parallelBlocks(words.size(), kBlock, threads, [&](size_t begin, size_t end) {
    std::vector<std::pair<uint32_t, uint32_t>> pairs;
    oneBitFlipPairs(words, begin, end, pairs);
    std::vector<WeightedEdge>& part = parts[begin / kBlock];
    for (const auto& [i, j] : pairs) {
      if (blockMask(words[i]) != blockMask(words[j])) continue;
      uint32_t a = sorted[i].second, b = sorted[j].second;
      if (a > b) std::swap(a, b);
      part.push_back({a, b, w});
    }
  });
  return parts;
}

Groups topologyGroups(const std::vector<uint32_t>& cand, const std::vector<uint64_t>& topo,
                      uint64_t& comparisons) {
  Groups g;
  {
    std::vector<std::pair<uint64_t, uint32_t>> byHash(cand.size());
    for (size_t i = 0; i < cand.size(); ++i) byHash[i] = {topo[cand[i]], static_cast<uint32_t>(i)};
    std::sort(byHash.begin(), byHash.end());
    g.end.resize(byHash.size());
    for (size_t i = byHash.size(); i-- > 0;) {
      g.end[i] = (i + 1 < byHash.size() && byHash[i + 1].first == byHash[i].first)
                     ? g.end[i + 1]
                     : static_cast<uint32_t>(i + 1);
      comparisons += g.end[i] - i - 1;
    }
    // The hashes are done with: the rest of the height keeps 8 bytes per candidate.
    g.sorted.resize(byHash.size());
    for (size_t i = 0; i < byHash.size(); ++i) g.sorted[i] = byHash[i].second;
  }
  return g;
}

EdgeParts groupEdges(const Dag& dag, int h, const std::vector<uint32_t>& cand, const Groups& g,
                     size_t first, size_t last, const std::vector<uint32_t>& local, uint64_t m,
                     int threads) {
  const double weightScale = 1.0 / static_cast<double>(m + 1);
  const size_t block = 256;
  EdgeParts parts((last - first + block - 1) / block);
  if (h == 3) {
    // Where most comparisons happen: each candidate's eight leaf words side
    // by side (zero where a child is absent) and its exact topology, the
    // block masks of the eight leaves, so a comparison is eight popcounts.
    // Gathered block by block in group order, one block per task, so the
    // packed words never exist for the whole height at once.
    const InteriorLevel& l = dag.level(3);
    const Height3Rows rows = height3Rows();
    parallelBlocks(last - first, block, threads, [&](size_t b0, size_t b1) {
      const size_t begin = first + b0, end = first + b1;
      // Rows begin..end-1 compare with rows up to the end of their groups.
      const size_t stop = g.end[end - 1];
      std::vector<uint64_t> words((stop - begin) * 8, 0), shapes(stop - begin, 0);
      for (size_t i = begin; i < stop; ++i) {
        const uint32_t n = cand[g.sorted[i]];
        uint64_t* w = &words[(i - begin) * 8];
        uint32_t c = l.firstChild[n];
        for (int o = 0; o < 8; ++o) {
          if (!(l.masks[n] >> o & 1)) continue;
          w[o] = dag.leaves[l.children[c++]];
          shapes[i - begin] |= static_cast<uint64_t>(blockMask(w[o])) << (8 * o);
        }
      }
      std::vector<WeightedEdge>& part = parts[b0 / block];
      for (size_t i = begin; i < end; ++i) {
        rows(words.data(), shapes.data(), i - begin, g.end[i] - begin, m,
             [&](size_t j, uint64_t d) {
               const uint32_t a = local[i - first], b = local[begin + j - first];
               const double weight = 1.0 - static_cast<double>(d) * weightScale;
               part.push_back({std::min(a, b), std::max(a, b), weight});
             });
      }
    });
  } else {
    parallelBlocks(last - first, block, threads, [&](size_t b0, size_t b1) {
      std::vector<WeightedEdge>& part = parts[b0 / block];
      for (size_t i = first + b0; i < first + b1; ++i) {
        const uint32_t a = g.sorted[i];
        for (size_t j = i + 1; j < g.end[i]; ++j) {
          const uint32_t b = g.sorted[j];
          const uint64_t d = subtreeDistance(dag, h, cand[a], cand[b], m);
          if (d > m) continue;  // too far apart, or a hash collision
          const double weight = 1.0 - static_cast<double>(d) * weightScale;
          const uint32_t la = local[i - first], lb = local[j - first];
          part.push_back({std::min(la, lb), std::max(la, lb), weight});
        }
      }
    });
  }
  return parts;
}

}  // namespace lsvdag::detail
