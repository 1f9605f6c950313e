// The rate-distortion method (docs/lossy-pass.md §16).
//
// A *member* is a node of height 2 .. L-1 with ERC <= R; its *targets* are the
// nodes of its height, of any ERC, whose subtree differs from it in at most
// m(h) voxels and has the same topology (up to the freedom that
// `looseTopology` gives the lowest heights). Each member keeps its nearest
// targets. Replacing a member saves the bytes that become unreachable (the
// member and the descendants all of whose occurrences lie inside it) and
// changes ERC(member) · d voxels; its *gain* is the quotient.
//
// A selection at gain g visits the heights top down and takes, at each, the
// merges of gain >= g, best first, under three rules:
//   - a target is never changed: nothing at or below a target becomes a member;
//   - a member is never a target, and what only a member reaches is gone
//     (neither member nor target);
//   - (implied by top-down order) a merge's region is never changed again
//     from above, since every height above is already done.
// So the changed regions are disjoint and every target is its input subtree:
// the voxels changed are at most the sum of ERC · d (less where a member's
// occurrence lies inside another member's region, which ERC <= 1 rules out),
// and no saving changes while the selection runs, since nothing below the
// current height is a target yet.
#include "lossy/rate_distortion.h"

#include <algorithm>
#include <chrono>
#include <queue>

#include "core/bits.h"
#include "core/id_hash_set.h"
#include "core/parallel.h"
#include "lossy/exclusive_bytes.h"
#include "lossy/subtree_distance.h"
#include "lossy/topology_hash.h"

namespace lsvdag::detail {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

constexpr int kNearest = 8;

enum : uint8_t {
  kNoMember = 1,    // may not be replaced
  kNoTarget = 2,    // may not be a target
  kDownClosed = 4,  // this node and everything below it: kNoMember
  kIsTarget = 8,    // the target of a merge taken
};

struct Near {
  uint32_t node;
  uint32_t distance;
};

// One height's members (those with at least one target) and what the
// selection needs of them.
struct HeightLists {
  std::vector<uint32_t> members;
  std::vector<uint32_t> first{0};  // members.size() + 1 offsets into `near`
  std::vector<Near> near;          // nearest first
  std::vector<uint64_t> saving;    // per member, paper-accounting bytes
  std::vector<uint32_t> order;     // members by gain with their nearest target, best first
  uint64_t comparisons = 0;
  double seconds = 0;
};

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

// What one block of the search found, appended in block order.
struct Part {
  std::vector<uint32_t> members;
  std::vector<uint8_t> counts;
  std::vector<Near> near;
  uint64_t comparisons = 0;
  void keep(uint32_t member, const NearestList& list) {
    if (list.count == 0) return;
    members.push_back(member);
    counts.push_back(static_cast<uint8_t>(list.count));
    near.insert(near.end(), list.items, list.items + list.count);
  }
};

// Appends every part in order, freeing each once copied.
void gather(HeightLists& lists, std::vector<Part>& parts) {
  size_t members = 0, near = 0;
  for (const Part& part : parts) {
    members += part.members.size();
    near += part.near.size();
    lists.comparisons += part.comparisons;
  }
  lists.members.reserve(members);
  lists.first.reserve(members + 1);
  lists.near.reserve(near);
  for (Part& part : parts) {
    lists.members.insert(lists.members.end(), part.members.begin(), part.members.end());
    lists.near.insert(lists.near.end(), part.near.begin(), part.near.end());
    for (uint8_t c : part.counts) lists.first.push_back(lists.first.back() + c);
    part = Part{};
  }
}

// Height 2: the leaves one bit away (with freedom >= 1 also across 2³
// blocks, so a block may empty or fill).
void leafTargets(const Dag& dag, const std::vector<uint64_t>& erc,
                 const std::vector<uint32_t>& reach, int freedom, int threads, HeightLists& lists) {
  const size_t n = dag.leaves.size();
  // Every leaf word once (the Dag is reduced), looked up by hash.
  IdHashSet index(n);
  for (uint32_t i = 0; i < n; ++i)
    index.findOrInsert(mix64(dag.leaves[i]), i, [](uint32_t) { return false; });
  constexpr size_t kBlock = 4096;
  std::vector<Part> parts((n + kBlock - 1) / kBlock);
  parallelBlocks(n, kBlock, threads, [&](size_t begin, size_t end) {
    Part& part = parts[begin / kBlock];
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

// The distance of two height-3 nodes, kTopologyDiffers unless their topology
// (child mask and leaves' block masks) is equal: the hot comparison, with
// the popcount instruction where the processor has it.
template <int (*Popcount)(uint64_t)>
inline uint64_t height3Distance(const Dag& dag, uint32_t a, uint32_t b) {
  const InteriorLevel& l = dag.level(3);
  if (l.masks[a] != l.masks[b]) return kTopologyDiffers;
  const uint32_t fa = l.firstChild[a], fb = l.firstChild[b];
  const uint32_t k = l.firstChild[a + 1] - fa;
  uint64_t d = 0;
  for (uint32_t i = 0; i < k; ++i) {
    const uint64_t wa = dag.leaves[l.children[fa + i]], wb = dag.leaves[l.children[fb + i]];
    if (blockMask(wa) != blockMask(wb)) return kTopologyDiffers;
    d += static_cast<uint64_t>(Popcount(wa ^ wb));
  }
  return d;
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
  const InteriorLevel& l3 = dag.level(3);
  if (l4.masks[a] != l4.masks[b]) return kTopologyDiffers;
  const uint32_t fa = l4.firstChild[a], fb = l4.firstChild[b];
  const uint32_t k = l4.firstChild[a + 1] - fa;
  uint64_t d = 0;
  for (uint32_t i = 0; i < k; ++i) {
    const uint32_t ca = l4.children[fa + i], cb = l4.children[fb + i];
    if (ca == cb) continue;
    if (l3.masks[ca] != l3.masks[cb]) return kTopologyDiffers;
    const uint32_t ga = l3.firstChild[ca], gb = l3.firstChild[cb];
    const uint32_t leaves = l3.firstChild[ca + 1] - ga;
    for (uint32_t j = 0; j < leaves; ++j) {
      const uint64_t wa = dag.leaves[l3.children[ga + j]], wb = dag.leaves[l3.children[gb + j]];
      if (freedom < 1 && blockMask(wa) != blockMask(wb)) return kTopologyDiffers;
      d += static_cast<uint64_t>(Popcount(wa ^ wb));
    }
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
  const std::vector<uint64_t>& d1;
  const std::vector<uint64_t>& d2;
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
                     uint64_t m, int freedom, int threads, HeightLists& lists) {
  const uint32_t n = dag.nodeCount(h);
  std::vector<uint32_t> order(n);
  // Groups of equal hash, each node's class inside its group (a hash
  // collision puts nodes of other topology into further classes) and its
  // distances to its class's two pivots.
  std::vector<uint32_t> cls(n, 0), groupOf(n);
  std::vector<uint64_t> d1(n, 0), d2(n, 0);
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
    std::vector<uint32_t> pivot1(n), pivot2(n, UINT32_MAX);
    for (size_t g = 0; g < groups; ++g) {
      for (uint32_t i = begins[g]; i < begins[g + 1]; ++i) {
        groupOf[order[i]] = static_cast<uint32_t>(g);
        pivot1[i] = order[begins[g]];
      }
    }
    std::vector<uint8_t> differs(n, 0);
    auto distancesTo = [&](const std::vector<uint32_t>& pivot, std::vector<uint64_t>& out,
                           uint32_t from, uint32_t to, bool mark) {
      parallelBlocks(to - from, 4096, threads, [&](size_t b0, size_t b1) {
        for (size_t i = from + b0; i < from + b1; ++i) {
          if (pivot[i] == UINT32_MAX) continue;
          const uint64_t d = full(pivot[i], order[i]);
          if (d == kTopologyDiffers) {
            if (mark) differs[i] = 1;
            out[order[i]] = 0;
          } else {
            out[order[i]] = d;
          }
        }
      });
    };
    distancesTo(pivot1, d1, 0, n, true);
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
      for (uint32_t i = b; i < e; ++i) pivot2[i] = differs[i] ? UINT32_MAX : p2;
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
          const uint64_t d = full(q1, v);
          if (d == kTopologyDiffers) {
            rest.push_back(v);
            continue;
          }
          mine.push_back(v);
          cls[v] = c;
          d1[v] = d;
          if (d > d1[q2] || (d == d1[q2] && v < q2)) q2 = v;
        }
        for (uint32_t v : mine) d2[v] = full(q2, v);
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

  const ScanContext context{order, d1, d2, runBegin, runEnd, erc, reach};
  const Height3Block block3 = height3BlockFn();
  const Height3Fn at3 = height3Fn();
  const Height4Fn at4 = height4Fn();
  const InteriorLevel& l = dag.level(h);
  constexpr size_t kBlock = 256;
  std::vector<Part> parts((n + kBlock - 1) / kBlock);
  // Each worker's leaf words, kept from block to block.
  std::vector<std::vector<uint64_t>> scratch(static_cast<size_t>(std::max(threads, 1)));
  parallelBlocksOnWorkers(n, kBlock, threads, [&](size_t worker, size_t begin, size_t end) {
    Part& part = parts[begin / kBlock];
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
      if (packed) words.assign((hi - lo) * 8, 0);
      for (size_t i = lo; packed && i < hi; ++i) {
        const uint32_t node = order[i];
        uint64_t* w = &words[(i - lo) * 8];
        uint32_t c = l.firstChild[node];
        for (int o = 0; o < 8; ++o) {
          if (l.masks[node] >> o & 1) w[o] = dag.leaves[l.children[c++]];
        }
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
  for (std::vector<uint32_t>* v : {&order, &cls, &groupOf, &runBegin, &runEnd})
    std::vector<uint32_t>().swap(*v);
  std::vector<uint64_t>().swap(d1);
  std::vector<uint64_t>().swap(d2);
  std::vector<std::vector<uint64_t>>().swap(scratch);
  // The search's tables are done with before the lists are put together.
  for (std::vector<uint32_t>* v : {&order, &cls, &groupOf, &runBegin, &runEnd})
    std::vector<uint32_t>().swap(*v);
  std::vector<uint64_t>().swap(d1);
  std::vector<uint64_t>().swap(d2);
  std::vector<std::vector<uint64_t>>().swap(scratch);
  gather(lists, parts);
}

}  // namespace

struct RateDistortion::Impl {
  const Dag& dag;
  const std::vector<std::vector<uint64_t>>& erc;
  const LossyOptions& options;
  double diffFactor;
  uint64_t maxRefCount;
  int threads;
  bool keepLists;
  int freedom;
  std::vector<std::vector<uint32_t>> hashes;  // grouping hash per height >= 3
  std::vector<HeightLists> lists;             // with keepLists, per height
  std::vector<std::vector<uint8_t>> flags;
  bool prepared = false;
  double maxGain = 0;  // of every height's lists computed so far

  Impl(const Dag& d, const std::vector<std::vector<uint64_t>>& e, const LossyOptions& o, double p,
       uint64_t r, int t, bool k)
      : dag(d),
        erc(e),
        options(o),
        diffFactor(p),
        maxRefCount(r),
        threads(t),
        keepLists(k),
        freedom(std::clamp(o.looseTopology, 0, 2)) {}

  bool progress(uint64_t done, uint64_t total) const {
    return !options.progress || options.progress({"lossy", done, total});
  }

  // The structure freedom at height h: height 3 is grouped by its exact
  // topology, height 4 at most by structure down to height 3.
  int freedomAt(int h) const { return h <= 3 ? 0 : h == 4 ? std::min(freedom, 1) : freedom; }

  void computeHashes() {
    // Up to three hash chains bottom up: exact topology; blind to 2³ blocks;
    // blind to leaves too. Each height groups by the one its freedom allows,
    // and a chain is followed only as high as some height uses it.
    hashes.assign(static_cast<size_t>(dag.levels) + 1, {});
    const int top = dag.levels - 1;
    const int exactTop = freedom == 0 ? top : 3, blind1Top = freedom == 1 ? top : 4;
    std::vector<uint64_t> exact, blind1, blind2, up;
    exact = topologyHashesAt(dag, kLeafHeight, {});
    if (freedom >= 1) blind1.assign(dag.leaves.size(), 0x9e3779b97f4a7c15ULL);
    for (int h = 3; h <= top; ++h) {
      const int f = freedomAt(h);
      if (h <= exactTop) {
        up = topologyHashesAt(dag, h, exact);
        exact.swap(up);
      }
      if (freedom >= 1 && h <= blind1Top) {
        up = topologyHashesAt(dag, h, blind1);
        blind1.swap(up);
      }
      if (freedom == 2 && h >= 3) {
        if (h == 3) {
          blind2.assign(dag.nodeCount(3), 0x51ed270b27d4eb4fULL);
        } else {
          up = topologyHashesAt(dag, h, blind2);
          blind2.swap(up);
        }
      }
      const std::vector<uint64_t>& use = f == 0 ? exact : f == 1 ? blind1 : blind2;
      std::vector<uint32_t>& out = hashes[static_cast<size_t>(h)];
      out.resize(use.size());
      for (size_t i = 0; i < use.size(); ++i) out[i] = static_cast<uint32_t>(use[i] >> 32);
    }
  }

  // Height h's members and their targets. With `floor` > 0 only the targets
  // of gain >= floor are of use, so a member searches only as far as that
  // allows (and not at all when even distance 1 falls short): the same
  // selections at gains >= floor, for less work.
  HeightLists computeLists(int h, double floor) {
    const auto t0 = Clock::now();
    HeightLists hl;
    const std::vector<uint64_t>& e = erc[static_cast<size_t>(h)];
    const uint64_t m = std::min<uint64_t>(similarityThreshold(h, diffFactor), UINT32_MAX);
    // Savings before any merge: no target lies below this height yet when
    // a selection reaches it, so they hold for every selection. Below height
    // 5 nearly every node is a member and a saving costs a few lookups, so
    // they come first and bound the search; higher up, walking a subtree
    // costs more than searching, and only members with targets need one.
    const uint32_t n = dag.nodeCount(h);
    const bool first = floor > 0 && h <= 4;
    std::vector<uint64_t> saving(first ? n : 0, 0);
    std::vector<uint32_t> reach(n, 0);
    parallelBlocks(n, 1024, threads, [&](size_t begin, size_t end) {
      ExclusiveWalk w;
      for (size_t x = begin; x < end; ++x) {
        if (e[x] > maxRefCount) continue;
        reach[x] = static_cast<uint32_t>(m);
        if (!first) continue;
        saving[x] = exclusiveBytes(dag, erc, h, static_cast<uint32_t>(x), w, nullptr);
        // Only d <= saving / (ERC · floor) can be taken; one more for rounding.
        const double most = static_cast<double>(saving[x]) / (static_cast<double>(e[x]) * floor);
        if (most < 1 - 1e-9) {
          reach[x] = 0;
        } else if (most < static_cast<double>(m)) {
          reach[x] = static_cast<uint32_t>(std::min<uint64_t>(static_cast<uint64_t>(most) + 1, m));
        }
      }
    });
    if (h == kLeafHeight) {
      leafTargets(dag, e, reach, freedom, threads, hl);
    } else {
      interiorTargets(dag, h, hashes[static_cast<size_t>(h)], e, reach, m, freedomAt(h), threads,
                      hl);
    }
    hl.saving.resize(hl.members.size());
    if (first) {
      for (size_t i = 0; i < hl.members.size(); ++i) hl.saving[i] = saving[hl.members[i]];
    } else {
      parallelBlocks(hl.members.size(), 256, threads, [&](size_t begin, size_t end) {
        ExclusiveWalk w;
        for (size_t i = begin; i < end; ++i)
          hl.saving[i] = exclusiveBytes(dag, erc, h, hl.members[i], w, nullptr);
      });
    }
    std::vector<double> gain(hl.members.size());
    for (size_t i = 0; i < hl.members.size(); ++i)
      gain[i] = static_cast<double>(hl.saving[i]) /
                (static_cast<double>(e[hl.members[i]]) * hl.near[hl.first[i]].distance);
    for (double g : gain) maxGain = std::max(maxGain, g);
    // A member below `floor` with its nearest target is never taken (its
    // other targets give less): left out of the order.
    hl.order.clear();
    for (uint32_t i = 0; i < hl.members.size(); ++i) {
      if (gain[i] >= floor) hl.order.push_back(i);
    }
    std::sort(hl.order.begin(), hl.order.end(), [&](uint32_t a, uint32_t b) {
      return gain[a] != gain[b] ? gain[a] > gain[b] : hl.members[a] < hl.members[b];
    });
    hl.seconds = secondsSince(t0);
    return hl;
  }
};

RateDistortion::RateDistortion(const Dag& dag, const std::vector<std::vector<uint64_t>>& erc,
                               const LossyOptions& options, double diffFactor, uint64_t maxRefCount,
                               int threads, bool keepLists)
    : impl_(
          std::make_unique<Impl>(dag, erc, options, diffFactor, maxRefCount, threads, keepLists)) {}

RateDistortion::~RateDistortion() = default;

Status RateDistortion::prepare() {
  Impl& s = *impl_;
  if (s.prepared) return Status::ok();
  s.computeHashes();
  if (s.keepLists) {
    const int top = s.dag.levels - 1;
    s.lists.resize(static_cast<size_t>(s.dag.levels));
    for (int h = top; h >= kLeafHeight; --h) {
      s.lists[static_cast<size_t>(h)] = s.computeLists(h, 0);
      if (!s.progress(static_cast<uint64_t>(top - h + 1), static_cast<uint64_t>(top - 1)))
        return cancelled("the lossy pass was cancelled");
    }
  }
  s.prepared = true;
  return Status::ok();
}

double RateDistortion::maxGain() const { return impl_->maxGain; }

Result<RateDistortionSelection> RateDistortion::select(double gain, double tieGain,
                                                       uint64_t tieBudget, uint64_t cap) {
  tieGain = std::min(tieGain, gain);
  uint64_t tieUsed = 0;
  LSVDAG_RETURN_IF_ERROR(prepare());
  Impl& s = *impl_;
  const Dag& dag = s.dag;
  const int top = dag.levels - 1;
  RateDistortionSelection sel;
  sel.rewire.resize(static_cast<size_t>(dag.levels));
  sel.heights.resize(static_cast<size_t>(std::max(top - 1, 0)));
  s.flags.resize(static_cast<size_t>(dag.levels) + 1);
  for (int h = kLeafHeight; h <= dag.levels; ++h)
    s.flags[static_cast<size_t>(h)].assign(dag.nodeCount(h), 0);
  ExclusiveWalk walk;
  std::vector<std::pair<int, uint32_t>> stack;
  struct Queued {
    double gain;
    uint32_t node;
    uint32_t index;  // into the height's members
    uint32_t near;   // which of its targets
  };
  // Best first: the larger gain, then the lower node id.
  auto worse = [](const Queued& a, const Queued& b) {
    return a.gain != b.gain ? a.gain < b.gain : a.node > b.node;
  };
  for (int h = top; h >= kLeafHeight; --h) {
    HeightLists computed;
    if (!s.keepLists) computed = s.computeLists(h, tieGain);
    const HeightLists& hl = s.keepLists ? s.lists[static_cast<size_t>(h)] : computed;
    LossyHeightStats& hr = sel.heights[static_cast<size_t>(h - kLeafHeight)];
    hr.height = h;
    hr.nodes = dag.nodeCount(h);
    hr.candidates = hl.members.size();
    hr.comparisons = hl.comparisons;
    hr.edges = hl.near.size();
    hr.similaritySeconds = hl.seconds;
    const auto t0 = Clock::now();
    const std::vector<uint64_t>& e = s.erc[static_cast<size_t>(h)];
    std::vector<uint8_t>& f = s.flags[static_cast<size_t>(h)];
    auto gainOf = [&](uint32_t i, uint32_t k) {
      return static_cast<double>(hl.saving[i]) /
             (static_cast<double>(e[hl.members[i]]) * hl.near[hl.first[i] + k].distance);
    };
    // Members in the order of their gain with their nearest target; one that
    // finds that target taken goes back into the queue with its next one.
    std::priority_queue<Queued, std::vector<Queued>, decltype(worse)> requeued(worse);
    size_t next = 0;
    for (;;) {
      Queued q;
      const bool haveNext = next < hl.order.size();
      const Queued fresh = haveNext ? Queued{gainOf(hl.order[next], 0), hl.members[hl.order[next]],
                                             hl.order[next], 0}
                                    : Queued{0, 0, 0, 0};
      if (!requeued.empty() && (!haveNext || worse(fresh, requeued.top()))) {
        q = requeued.top();
        requeued.pop();
      } else if (haveNext) {
        q = fresh;
        ++next;
      } else {
        break;
      }
      if (q.gain < tieGain) break;
      const uint32_t x = hl.members[q.index];
      if (f[x] & kNoMember) continue;
      const uint32_t end = hl.first[q.index + 1] - hl.first[q.index];
      uint32_t k = q.near;
      while (k < end && (f[hl.near[hl.first[q.index] + k].node] & kNoTarget)) ++k;
      if (k == end) continue;
      if (k != q.near) {
        const double g = gainOf(q.index, k);
        if (g >= tieGain) requeued.push({g, q.node, q.index, k});
        continue;
      }
      const Near& t = hl.near[hl.first[q.index] + k];
      // ERC · d, saturating (ERC < 2^55 and d < 2^32, but their product need not fit).
      const uint64_t cost = e[x] > UINT64_MAX / t.distance ? UINT64_MAX : e[x] * t.distance;
      const bool tie = q.gain < gain;
      if (cost > cap - sel.voxelsBound || (tie && cost > tieBudget - tieUsed)) continue;
      if (tie) tieUsed += cost;
      exclusiveBytes(dag, s.erc, h, x, walk, &s.flags, kIsTarget, kNoMember | kNoTarget);
      f[x] |= kNoMember | kNoTarget;
      f[t.node] |= kIsTarget | kNoMember;
      // Nothing at or below the target may change.
      if (!(f[t.node] & kDownClosed)) {
        f[t.node] |= kDownClosed;
        stack.assign(1, {h, t.node});
        while (!stack.empty()) {
          const auto [k2, id] = stack.back();
          stack.pop_back();
          if (k2 <= kLeafHeight) continue;
          const InteriorLevel& l = dag.level(k2);
          std::vector<uint8_t>& fb = s.flags[static_cast<size_t>(k2 - 1)];
          for (uint32_t c = l.firstChild[id]; c < l.firstChild[id + 1]; ++c) {
            const uint32_t child = l.children[c];
            if (fb[child] & kDownClosed) continue;
            fb[child] |= kDownClosed | kNoMember;
            stack.push_back({k2 - 1, child});
          }
        }
      }
      std::vector<uint32_t>& map = sel.rewire[static_cast<size_t>(h)];
      if (map.empty()) {
        map.resize(dag.nodeCount(h));
        for (uint32_t i = 0; i < map.size(); ++i) map[i] = i;
      }
      map[x] = t.node;
      ++hr.replaced;
      hr.voxelsChanged += cost;
      ++sel.merges;
      sel.voxelsBound = cost > UINT64_MAX - sel.voxelsBound ? UINT64_MAX : sel.voxelsBound + cost;
      sel.bytesSaved += hl.saving[q.index];
    }
    hr.clusteringSeconds = secondsSince(t0);
    if (!s.progress(static_cast<uint64_t>(top - h + 1), static_cast<uint64_t>(top - 1)))
      return cancelled("the lossy pass was cancelled");
  }
  return sel;
}

}  // namespace lsvdag::detail
