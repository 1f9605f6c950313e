#include "lossy/nearest_targets.h"

#include <algorithm>

#include "core/bits.h"
#include "core/id_hash_set.h"
#include "core/parallel.h"
#include "lossy/subtree_distance.h"
#include "lossy/topology_hash.h"

namespace lsvdag::detail {
namespace {

constexpr int kNearest = 8;

// The kNearest best targets, nearest first; ties to the more frequent target
// (it stays in the scene anyway), then the lower id.
struct NearestList {
  Near items[kNearest];
  uint64_t ercs[kNearest];
  int count = 0;
  uint64_t limit(uint64_t m) const { return count < kNearest ? m : items[count - 1].distance; }
  void offer(uint32_t node, uint64_t d, uint64_t erc) {
    auto goesBefore = [&](int i) {
      if (items[i].distance != d) return d < items[i].distance;
      if (ercs[i] != erc) return erc > ercs[i];
      return node < items[i].node;
    };
    int pos = count;
    while (pos > 0 && goesBefore(pos - 1)) --pos;
    if (pos >= kNearest) return;
    for (int i = std::min(count, kNearest - 1); i > pos; --i) {
      items[i] = items[i - 1];
      ercs[i] = ercs[i - 1];
    }
    items[pos] = {node, static_cast<uint32_t>(d)};
    ercs[pos] = erc;
    count = std::min(count + 1, kNearest);
  }
};

// What one block of the search found, appended in block order; trimmed to
// its size when the block is done (finish()), since the parts of a height
// are all held until the lists are put together.
struct Part {
  std::vector<uint32_t> members;
  std::vector<uint8_t> counts;
  std::vector<uint32_t> node;
  std::vector<uint16_t> distance;
  uint64_t comparisons = 0;
  void keep(uint32_t member, const NearestList& list) {
    if (list.count == 0) return;
    members.push_back(member);
    counts.push_back(static_cast<uint8_t>(list.count));
    for (int i = 0; i < list.count; ++i) {
      node.push_back(list.items[i].node);
      distance.push_back(static_cast<uint16_t>(list.items[i].distance));
    }
  }
  void finish() {
    members.shrink_to_fit();
    counts.shrink_to_fit();
    node.shrink_to_fit();
    distance.shrink_to_fit();
  }
};
// Calls finish() when a block's work returns, whichever way.
struct FinishPart {
  Part& part;
  ~FinishPart() { part.finish(); }
};

// Appends every part in order, freeing each once copied.
void gather(HeightLists& lists, std::vector<Part>& parts) {
  size_t members = 0;
  for (const Part& part : parts) {
    members += part.members.size();
    lists.comparisons += part.comparisons;
  }
  lists.members.reserve(members);
  lists.first.reserve(members + 1);
  for (Part& part : parts) {
    lists.members.insert(lists.members.end(), part.members.begin(), part.members.end());
    for (size_t k = 0; k < part.node.size(); ++k)
      lists.near.push_back({part.node[k], part.distance[k]});
    for (uint8_t c : part.counts) lists.first.push_back(lists.first.back() + c);
    part = Part{};
  }
}

// The distance of two height-3 nodes, kTopologyDiffers unless their child
// masks are equal and, with `exactBlocks`, their leaves' block masks too:
// the hot comparison, with the popcount instruction where the processor has
// it, and the inner one of height 4's.
template <int (*Popcount)(uint64_t)>
inline uint64_t height3Pair(const Dag& dag, uint32_t a, uint32_t b, bool exactBlocks) {
  const InteriorLevel& l = dag.level(3);
  if (l.masks[a] != l.masks[b]) return kTopologyDiffers;
  const uint32_t fa = l.firstChild[a], fb = l.firstChild[b];
  const uint32_t k = l.firstChild[a + 1] - fa;
  uint64_t d = 0;
  for (uint32_t i = 0; i < k; ++i) {
    const uint64_t wa = dag.leaves[l.children[fa + i]], wb = dag.leaves[l.children[fb + i]];
    if (exactBlocks && blockMask(wa) != blockMask(wb)) return kTopologyDiffers;
    d += static_cast<uint64_t>(Popcount(wa ^ wb));
  }
  return d;
}
// Height 3 is grouped by exact topology.
template <int (*Popcount)(uint64_t)>
inline uint64_t height3Distance(const Dag& dag, uint32_t a, uint32_t b) {
  return height3Pair<Popcount>(dag, a, b, true);
}
using Height3Fn = uint64_t (*)(const Dag&, uint32_t, uint32_t);
uint64_t height3DistancePortable(const Dag& dag, uint32_t a, uint32_t b) {
  return height3Distance<popcount64>(dag, a, b);
}
// The distance of two height-4 nodes (freedom at most 1), as distance():
// kTopologyDiffers when their structure differs above the 2³ blocks (or at them,
// with freedom 0), some value above `limit` once that is passed.
template <int (*Popcount)(uint64_t)>
inline uint64_t height4Distance(const Dag& dag, uint32_t a, uint32_t b, uint64_t limit,
                                int freedom) {
  const InteriorLevel& l4 = dag.level(4);
  if (l4.masks[a] != l4.masks[b]) return kTopologyDiffers;
  const uint32_t fa = l4.firstChild[a], fb = l4.firstChild[b];
  const uint32_t k = l4.firstChild[a + 1] - fa;
  uint64_t d = 0;
  for (uint32_t i = 0; i < k; ++i) {
    const uint32_t ca = l4.children[fa + i], cb = l4.children[fb + i];
    if (ca == cb) continue;
    const uint64_t dc = height3Pair<Popcount>(dag, ca, cb, freedom < 1);
    if (dc == kTopologyDiffers) return kTopologyDiffers;
    d += dc;
    if (d > limit) return d;
  }
  return d;
}
using Height4Fn = uint64_t (*)(const Dag&, uint32_t, uint32_t, uint64_t, int);
uint64_t height4DistancePortable(const Dag& dag, uint32_t a, uint32_t b, uint64_t limit,
                                 int freedom) {
  return height4Distance<popcount64>(dag, a, b, limit, freedom);
}

#if defined(__x86_64__) && !defined(__POPCNT__)
// With everything inlined (flatten) into a function built for the popcount
// instruction, the builtin becomes that instruction.
inline int builtinPopcount(uint64_t v) { return __builtin_popcountll(v); }
__attribute__((target("popcnt"), flatten)) uint64_t height3DistancePopcnt(const Dag& dag,
                                                                          uint32_t a, uint32_t b) {
  return height3Distance<builtinPopcount>(dag, a, b);
}
__attribute__((target("popcnt"), flatten)) uint64_t height4DistancePopcnt(const Dag& dag,
                                                                          uint32_t a, uint32_t b,
                                                                          uint64_t limit,
                                                                          int freedom) {
  return height4Distance<builtinPopcount>(dag, a, b, limit, freedom);
}
Height3Fn height3Fn() {
  return __builtin_cpu_supports("popcnt") ? height3DistancePopcnt : height3DistancePortable;
}
Height4Fn height4Fn() {
  return __builtin_cpu_supports("popcnt") ? height4DistancePopcnt : height4DistancePortable;
}
#else
Height3Fn height3Fn() { return height3DistancePortable; }
Height4Fn height4Fn() { return height4DistancePortable; }
#endif

// What a member's scan reads: nodes in search order, their distances to
// the two pivots, their run (group and class) and how far each may look.
struct ScanContext {
  const std::vector<uint32_t>& order;
  const std::vector<uint32_t>& d1;
  const std::vector<uint32_t>& d2;
  const std::vector<uint32_t>& runBegin;
  const std::vector<uint32_t>& runEnd;
  const std::vector<uint64_t>& erc;
  const std::vector<uint32_t>& reach;
};

// The nearest targets of the member at position i: outward from i in its
// run while the difference of distances to the first pivot is within the
// distance still of interest; `dist(j, limit)` is the distance to the node
// at position j (kTopologyDiffers, or any value above limit, when too far).
template <class Dist>
inline void scanRow(const ScanContext& c, size_t i, NearestList& list, uint64_t& comparisons,
                    const Dist& dist) {
  const uint32_t x = c.order[i];
  const uint64_t dx1 = c.d1[x], dx2 = c.d2[x];
  auto consider = [&](size_t j) {
    const uint32_t y = c.order[j];
    const uint64_t limit = list.limit(c.reach[x]);
    const uint64_t b2 = dx2 > c.d2[y] ? dx2 - c.d2[y] : c.d2[y] - dx2;
    if (b2 > limit) return;
    ++comparisons;
    const uint64_t d = dist(j, limit);
    if (d != kTopologyDiffers && d <= limit) list.offer(y, d, c.erc[y]);
  };
  size_t down = i, up = i + 1;
  const size_t begin = c.runBegin[i], end = c.runEnd[i];
  for (;;) {
    const uint64_t limit = list.limit(c.reach[x]);
    const bool canDown = down > begin && dx1 - c.d1[c.order[down - 1]] <= limit;
    const bool canUp = up < end && c.d1[c.order[up]] - dx1 <= limit;
    if (!canDown && !canUp) break;
    if (canDown && (!canUp || dx1 - c.d1[c.order[down - 1]] <= c.d1[c.order[up]] - dx1)) {
      consider(--down);
    } else {
      consider(up++);
    }
  }
}

// Height 3's rows [begin, end) against the leaf words of positions from
// `span` on, eight popcounts a comparison.
template <int (*Popcount)(uint64_t)>
inline void height3Block(const ScanContext& c, const uint64_t* words, size_t span, size_t begin,
                         size_t end, Part& part) {
  for (size_t i = begin; i < end; ++i) {
    if (c.reach[c.order[i]] == 0 || c.runEnd[i] - c.runBegin[i] < 2) continue;
    NearestList list;
    const uint64_t* a = words + (i - span) * 8;
    scanRow(c, i, list, part.comparisons, [&](size_t j, uint64_t) {
      const uint64_t* b = words + (j - span) * 8;
      uint64_t d = 0;
      for (int o = 0; o < 8; ++o) d += static_cast<uint64_t>(Popcount(a[o] ^ b[o]));
      return d;
    });
    part.keep(c.order[i], list);
  }
}
using Height3Block = void (*)(const ScanContext&, const uint64_t*, size_t, size_t, size_t, Part&);
void height3BlockPortable(const ScanContext& c, const uint64_t* words, size_t span, size_t begin,
                          size_t end, Part& part) {
  height3Block<popcount64>(c, words, span, begin, end, part);
}
#if defined(__x86_64__) && !defined(__POPCNT__)
__attribute__((target("popcnt"), flatten)) void height3BlockPopcnt(const ScanContext& c,
                                                                   const uint64_t* words,
                                                                   size_t span, size_t begin,
                                                                   size_t end, Part& part) {
  height3Block<builtinPopcount>(c, words, span, begin, end, part);
}
Height3Block height3BlockFn() {
  return __builtin_cpu_supports("popcnt") ? height3BlockPopcnt : height3BlockPortable;
}
#else
Height3Block height3BlockFn() { return height3BlockPortable; }
#endif

}  // namespace

// Height 2: the leaves one bit away (with freedom >= 1 also across 2³
// blocks, so a block may empty or fill).
void leafTargets(const Dag& dag, const std::vector<uint64_t>& erc,
                 const std::vector<uint32_t>& reach, int freedom, int threads, HeightLists& lists,
                 Share share) {
  const size_t n = dag.leaves.size();
  // Every leaf word once (the Dag is reduced), looked up by hash.
  IdHashSet index(n);
  for (uint32_t i = 0; i < n; ++i)
    index.findOrInsert(mix64(dag.leaves[i]), i, [](uint32_t) { return false; });
  constexpr size_t kBlock = 4096;
  const auto [lo, hi] = shareOfItems(n, share, [&](size_t x) { return reach[x] > 0 ? 1 : 0; });
  std::vector<Part> parts((hi - lo + kBlock - 1) / kBlock);
  parallelBlocks(hi - lo, kBlock, threads, [&, lo = lo](size_t b0, size_t b1) {
    const size_t begin = lo + b0, end = lo + b1;
    Part& part = parts[b0 / kBlock];
    const FinishPart finish{part};
    for (uint32_t x = static_cast<uint32_t>(begin); x < end; ++x) {
      if (reach[x] == 0) continue;
      const uint64_t w = dag.leaves[x];
      const uint8_t blocks = blockMask(w);
      NearestList list;
      for (int b = 0; b < 64; ++b) {
        const uint64_t f = w ^ (uint64_t{1} << b);
        if (f == 0 || (freedom < 1 && blockMask(f) != blocks)) continue;
        const uint32_t y = index.find(mix64(f), [&](uint32_t id) { return dag.leaves[id] == f; });
        if (y == IdHashSet::kEmpty) continue;
        list.offer(y, 1, erc[y]);
      }
      part.comparisons += 64;
      part.keep(x, list);
    }
  });
  gather(lists, parts);
}

// Heights >= 3. Only nodes of one group (equal `hash`, then checked equal
// topology) are compared. Inside a group the Hamming distance is a metric, so
// the distances to two pivots bound every other from below: sorted by the
// distance to the first pivot, the scan runs outward from each member and
// stops once that difference exceeds the distance still of interest, which
// shrinks as nearer targets are found; the second pivot filters before the
// full comparison. Which targets are found does not depend on the scan order
// (NearestList keeps the best by distance, ERC, id).
void interiorTargets(const Dag& dag, int h, const std::vector<uint32_t>& hash,
                     const std::vector<uint64_t>& erc, const std::vector<uint32_t>& reach,
                     uint64_t m, int freedom, int threads, HeightLists& lists, Share share) {
  const uint32_t n = dag.nodeCount(h);
  std::vector<uint32_t> order(n);
  // Groups of equal hash, each node's class inside its group (a hash
  // collision puts nodes of other topology into further classes) and its
  // distances to its class's two pivots.
  // Distances to the pivots are kept in 32 bits, those beyond clamped: the
  // clamped difference of two is still at most their difference, so the
  // bounds below stay bounds (only looser past 2^32 voxels, at heights >= 11).
  std::vector<uint32_t> cls(n, 0), groupOf(n);
  std::vector<uint32_t> d1(n, 0), d2(n, 0);
  auto narrow = [](uint64_t d) { return static_cast<uint32_t>(std::min<uint64_t>(d, UINT32_MAX)); };
  {
    std::vector<std::pair<uint32_t, uint32_t>> byHash(n);
    for (uint32_t i = 0; i < n; ++i) byHash[i] = {hash[i], i};
    std::sort(byHash.begin(), byHash.end());
    std::vector<uint32_t> begins;
    for (uint32_t i = 0; i < n; ++i) {
      if (i == 0 || byHash[i].first != byHash[i - 1].first) begins.push_back(i);
      order[i] = byHash[i].second;
    }
    begins.push_back(n);
    std::vector<std::pair<uint32_t, uint32_t>>().swap(byHash);
    const size_t groups = begins.size() - 1;
    const Height3Fn fast3 = height3Fn();
    const Height4Fn fast4 = height4Fn();
    auto full = [&](uint32_t a, uint32_t b) {
      return h == 3   ? fast3(dag, a, b)
             : h == 4 ? fast4(dag, a, b, UINT64_MAX - 1, freedom)
                      : subtreeDistance(dag, h, a, b, UINT64_MAX - 1, freedom);
    };
    // Each group's first pivot is its lowest id, the second the node
    // farthest from it (the lowest id among the farthest). Nodes of another
    // topology (a hash collision) are pivoted again among themselves.
    // The second pivot's distances are only found above height 3.
    std::vector<uint32_t> pivot1(n), pivot2(h > 3 ? n : 0, UINT32_MAX);
    for (size_t g = 0; g < groups; ++g) {
      for (uint32_t i = begins[g]; i < begins[g + 1]; ++i) {
        groupOf[order[i]] = static_cast<uint32_t>(g);
        pivot1[i] = order[begins[g]];
      }
    }
    std::vector<uint8_t> differs(n, 0);
    auto distancesTo = [&](const std::vector<uint32_t>& pivot, std::vector<uint32_t>& out,
                           uint32_t from, uint32_t to, bool mark) {
      parallelBlocks(to - from, 4096, threads, [&](size_t b0, size_t b1) {
        for (size_t i = from + b0; i < from + b1; ++i) {
          if (pivot[i] == UINT32_MAX) continue;
          const uint64_t d = full(pivot[i], order[i]);
          if (d == kTopologyDiffers) {
            if (mark) differs[i] = 1;
            out[order[i]] = 0;
          } else {
            out[order[i]] = narrow(d);
          }
        }
      });
    };
    distancesTo(pivot1, d1, 0, n, true);
    std::vector<uint32_t>().swap(pivot1);
    std::vector<uint32_t> pending, rest, mine;
    for (size_t g = 0; g < groups; ++g) {
      const uint32_t b = begins[g], e = begins[g + 1];
      if (e - b < 2) continue;
      bool collided = false;
      uint32_t p2 = order[b];
      for (uint32_t i = b; i < e; ++i) {
        if (differs[i]) {
          collided = true;
          continue;
        }
        const uint32_t v = order[i];
        if (d1[v] > d1[p2] || (d1[v] == d1[p2] && v < p2)) p2 = v;
      }
      if (h > 3) {
        for (uint32_t i = b; i < e; ++i) pivot2[i] = differs[i] ? UINT32_MAX : p2;
      }
      if (!collided) continue;
      // Rare: the nodes of other topology, class by class.
      pending.clear();
      for (uint32_t i = b; i < e; ++i) {
        if (differs[i]) pending.push_back(order[i]);
      }
      for (uint32_t c = 1; !pending.empty(); ++c) {
        const uint32_t q1 = pending[0];
        rest.clear();
        mine.clear();
        uint32_t q2 = q1;
        for (uint32_t v : pending) {
          const uint64_t full1 = full(q1, v);
          if (full1 == kTopologyDiffers) {
            rest.push_back(v);
            continue;
          }
          const uint32_t d = narrow(full1);
          mine.push_back(v);
          cls[v] = c;
          d1[v] = d;
          if (d > d1[q2] || (d == d1[q2] && v < q2)) q2 = v;
        }
        for (uint32_t v : mine) d2[v] = narrow(full(q2, v));
        pending.swap(rest);
      }
    }
    // At height 3 a comparison costs less than the second pivot would save.
    if (h > 3) distancesTo(pivot2, d2, 0, n, false);
  }
  // Nodes by (group, class, distance to the first pivot, id).
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    if (groupOf[a] != groupOf[b]) return groupOf[a] < groupOf[b];
    if (cls[a] != cls[b]) return cls[a] < cls[b];
    if (d1[a] != d1[b]) return d1[a] < d1[b];
    return a < b;
  });
  std::vector<uint32_t> runBegin(n), runEnd(n);
  auto sameRun = [&](uint32_t a, uint32_t b) {
    return groupOf[a] == groupOf[b] && cls[a] == cls[b];
  };
  for (uint32_t i = 0; i < n; ++i)
    runBegin[i] = (i > 0 && sameRun(order[i - 1], order[i])) ? runBegin[i - 1] : i;
  for (uint32_t i = n; i-- > 0;)
    runEnd[i] = (i + 1 < n && sameRun(order[i + 1], order[i])) ? runEnd[i + 1] : i + 1;
  // The runs say all the scan needs of groups and classes.
  std::vector<uint32_t>().swap(cls);
  std::vector<uint32_t>().swap(groupOf);

  const ScanContext context{order, d1, d2, runBegin, runEnd, erc, reach};
  const Height3Block block3 = height3BlockFn();
  const Height3Fn at3 = height3Fn();
  const Height4Fn at4 = height4Fn();
  const InteriorLevel& l = dag.level(h);
  constexpr size_t kBlock = 256;
  // This share's rows: about as many that search as every other share's.
  const auto [rowsBegin, rowsEnd] = shareOfItems(n, share, [&](size_t i) {
    return runEnd[i] - runBegin[i] > 1 && reach[order[i]] > 0 ? 1 : 0;
  });
  std::vector<Part> parts((rowsEnd - rowsBegin + kBlock - 1) / kBlock);
  // Each worker's leaf words, kept from block to block.
  std::vector<std::vector<uint64_t>> scratch(static_cast<size_t>(std::max(threads, 1)));
  parallelBlocksOnWorkers(
      rowsEnd - rowsBegin, kBlock, threads,
      [&, first = rowsBegin](size_t worker, size_t b0, size_t b1) {
        const size_t begin = first + b0, end = first + b1;
        Part& part = parts[b0 / kBlock];
        const FinishPart finish{part};
        bool any = false;
        for (size_t i = begin; i < end && !any; ++i)
          any = runEnd[i] - runBegin[i] > 1 && reach[order[i]] > 0;
        if (!any) return;
        // Height 3: the leaf words of the rows the scans can reach (within m of
        // the block's first and last distance to the pivot) side by side, zero
        // where a child is absent, so that a comparison is eight popcounts.
        std::vector<uint64_t>& words = scratch[worker];
        size_t span = 0;
        bool packed = false;
        if (h == 3) {
          // The first position in [a, b) whose distance to the pivot is >= v (b if none).
          auto firstAtLeast = [&](size_t a, size_t b, uint64_t v) {
            while (a < b) {
              const size_t mid = (a + b) / 2;
              if (d1[order[mid]] < v) {
                a = mid + 1;
              } else {
                b = mid;
              }
            }
            return a;
          };
          const uint64_t firstD = d1[order[begin]], lastD = d1[order[end - 1]];
          const size_t lo = firstAtLeast(runBegin[begin], begin, firstD > m ? firstD - m : 0);
          const size_t hi = firstAtLeast(end - 1, runEnd[end - 1], lastD + m + 1);
          span = lo;
          // A block inside a large run of close pivot distances would gather most
          // of the run for a few comparisons a row: it reads the leaves in place.
          packed = hi - lo <= 16 * (end - begin);
          // Every word is written below: resizing the kept buffer clears nothing.
          if (packed) words.resize((hi - lo) * 8);
          for (size_t i = lo; packed && i < hi; ++i) {
            const uint32_t node = order[i];
            uint64_t* w = &words[(i - lo) * 8];
            uint32_t c = l.firstChild[node];
            const uint8_t mask = l.masks[node];
            for (int o = 0; o < 8; ++o) w[o] = (mask >> o & 1) ? dag.leaves[l.children[c++]] : 0;
          }
        }
        if (h == 3 && packed) {
          block3(context, words.data(), span, begin, end, part);
          return;
        }
        for (size_t i = begin; i < end; ++i) {
          const uint32_t x = order[i];
          if (reach[x] == 0 || runEnd[i] - runBegin[i] < 2) continue;
          NearestList list;
          scanRow(context, i, list, part.comparisons, [&](size_t j, uint64_t limit) {
            return h == 3   ? at3(dag, x, order[j])
                   : h == 4 ? at4(dag, x, order[j], limit, freedom)
                            : subtreeDistance(dag, h, x, order[j], limit, freedom);
          });
          part.keep(x, list);
        }
      });
  // The search's tables are done with before the lists are put together.
  for (std::vector<uint32_t>* v : {&order, &d1, &d2, &runBegin, &runEnd})
    std::vector<uint32_t>().swap(*v);
  std::vector<std::vector<uint64_t>>().swap(scratch);
  gather(lists, parts);
}

}  // namespace lsvdag::detail
