#include "lsvdag/dag.h"

#include <string>

#include "core/bits.h"
#include "core/id_hash_set.h"
#include "dag/canonical.h"
#include "dag/cursor.h"
#include "dag/reduce.h"
#include "lsvdag/diff.h"

namespace lsvdag {

using detail::popcount64;
using detail::popcount8;

void InteriorLevel::append(uint8_t mask, const uint32_t* kids) {
  masks.push_back(mask);
  children.insert(children.end(), kids, kids + popcount8(mask));
  firstChild.push_back(static_cast<uint32_t>(children.size()));
}

uint32_t InteriorLevel::child(uint32_t node, int octant) const {
  const uint8_t m = masks[node];
  if (!(m >> octant & 1)) return UINT32_MAX;
  const int rank = popcount8(static_cast<uint8_t>(m & ((1u << octant) - 1)));
  return children[firstChild[node] + static_cast<uint32_t>(rank)];
}

uint32_t Dag::nodeCount(int height) const {
  if (height == kLeafHeight) return static_cast<uint32_t>(leaves.size());
  if (height < 3 || height > levels || static_cast<size_t>(height - 3) >= interior.size()) return 0;
  return interior[height - 3].nodeCount();
}

uint64_t Dag::totalNodes() const {
  uint64_t n = leaves.size();
  for (const InteriorLevel& l : interior) n += l.nodeCount();
  return n;
}

Status checkStructure(const Dag& dag) {
  if (dag.levels < kMinLevels || dag.levels > kMaxLevels) {
    return invalidInput("levels " + std::to_string(dag.levels) + " outside [" +
                        std::to_string(kMinLevels) + ", " + std::to_string(kMaxLevels) + "]");
  }
  if (dag.interior.size() != static_cast<size_t>(dag.levels - 2)) {
    return invalidInput("expected " + std::to_string(dag.levels - 2) + " interior heights, found " +
                        std::to_string(dag.interior.size()));
  }
  if (dag.empty()) {
    for (const InteriorLevel& l : dag.interior) {
      if (l.nodeCount() != 0) return invalidInput("empty Dag with interior nodes");
    }
    return Status::ok();
  }
  for (size_t i = 0; i < dag.leaves.size(); ++i) {
    if (dag.leaves[i] == 0) return invalidInput("leaf " + std::to_string(i) + " is empty");
  }
  for (int h = 3; h <= dag.levels; ++h) {
    const InteriorLevel& l = dag.level(h);
    const std::string where = "height " + std::to_string(h);
    if (l.firstChild.size() != l.masks.size() + 1 || l.firstChild[0] != 0) {
      return invalidInput(where + ": child offsets do not match the node count");
    }
    if (l.nodeCount() == 0) return invalidInput(where + " has no nodes");
    const uint32_t below = dag.nodeCount(h - 1);
    for (uint32_t n = 0; n < l.nodeCount(); ++n) {
      if (l.masks[n] == 0)
        return invalidInput(where + ": node " + std::to_string(n) + " has an empty mask");
      if (l.firstChild[n + 1] - l.firstChild[n] != static_cast<uint32_t>(popcount8(l.masks[n])) ||
          l.firstChild[n + 1] > l.children.size()) {
        return invalidInput(where + ": node " + std::to_string(n) +
                            " child count disagrees with its mask");
      }
      for (uint32_t c = l.firstChild[n]; c < l.firstChild[n + 1]; ++c) {
        if (l.children[c] >= below) {
          return invalidInput(where + ": node " + std::to_string(n) + " references missing child " +
                              std::to_string(l.children[c]));
        }
      }
    }
    if (l.firstChild.back() != l.children.size()) {
      return invalidInput(where + ": trailing child ids");
    }
  }
  if (dag.nodeCount(dag.levels) != 1) {
    return invalidInput("expected one root, found " + std::to_string(dag.nodeCount(dag.levels)));
  }
  return Status::ok();
}

uint64_t voxelCount(const Dag& dag) {
  if (dag.empty() || !checkStructure(dag).isOk()) return 0;
  return detail::voxelCountOfWellFormed(dag);
}

bool contains(const Dag& dag, uint32_t x, uint32_t y, uint32_t z) {
  if (dag.empty() || dag.levels < kMinLevels || dag.levels > kMaxLevels) return false;
  const uint32_t side = 1u << dag.levels;
  if (x >= side || y >= side || z >= side) return false;
  // The checked cursor: a malformed Dag reads as empty where it is broken.
  const detail::DagCursor cursor(dag);
  detail::NodeRef node = cursor.root();
  for (int h = dag.levels; h > kLeafHeight; --h) {
    const int b = h - 1;
    const int octant = static_cast<int>((x >> b & 1) | (y >> b & 1) << 1 | (z >> b & 1) << 2);
    const uint8_t mask = cursor.mask(node, h);
    if (!(mask >> octant & 1) || !cursor.child(node, h, mask, octant, &node)) return false;
  }
  return cursor.leaf(node) >> detail::leafBit(x & 3, y & 3, z & 3) & 1;
}

void forEachNodeAt(const Dag& dag, int height,
                   const std::function<void(uint32_t, uint32_t, uint32_t, uint32_t)>& visit) {
  if (dag.empty() || height < kLeafHeight || height > dag.levels) return;
  struct Frame {
    int height;
    uint32_t node;
    uint32_t x, y, z;
  };
  std::vector<Frame> stack{{dag.levels, 0, 0, 0, 0}};
  while (!stack.empty()) {
    const Frame f = stack.back();
    stack.pop_back();
    if (f.height == height) {
      visit(f.node, f.x, f.y, f.z);
      continue;
    }
    const InteriorLevel& l = dag.level(f.height);
    const uint32_t half = 1u << (f.height - 1);
    // Push in reverse octant order so octant 0 is visited first.
    uint32_t c = l.firstChild[f.node + 1];
    for (int o = 7; o >= 0; --o) {
      if (!(l.masks[f.node] >> o & 1)) continue;
      --c;
      stack.push_back({f.height - 1, l.children[c], f.x + (o & 1 ? half : 0),
                       f.y + (o & 2 ? half : 0), f.z + (o & 4 ? half : 0)});
    }
  }
}

void forEachVoxel(const Dag& dag, const std::function<void(uint32_t, uint32_t, uint32_t)>& visit) {
  forEachNodeAt(dag, kLeafHeight, [&](uint32_t leaf, uint32_t x, uint32_t y, uint32_t z) {
    uint64_t w = dag.leaves[leaf];
    while (w) {
      const int bit = __builtin_ctzll(w);
      w &= w - 1;
      uint32_t dx, dy, dz;
      detail::mortonDecode(static_cast<uint64_t>(bit), dx, dy, dz);
      visit(x + dx, y + dy, z + dz);
    }
  });
}

namespace {

// Deduplicates one interior level whose children were already renumbered
// through `childMap`. Returns the new level and fills `map` (old id -> new id).
InteriorLevel dedupLevel(const InteriorLevel& in, const std::vector<uint32_t>& childMap,
                         std::vector<uint32_t>& map) {
  InteriorLevel out;
  out.masks.reserve(in.nodeCount());
  out.firstChild.reserve(in.nodeCount() + 1);
  out.children.reserve(in.children.size());
  detail::IdHashSet set(in.nodeCount());
  map.assign(in.nodeCount(), 0);
  uint32_t kids[8];
  for (uint32_t n = 0; n < in.nodeCount(); ++n) {
    const uint8_t mask = in.masks[n];
    const int k = popcount8(mask);
    for (int i = 0; i < k; ++i)
      kids[i] = childMap[in.children[in.firstChild[n] + static_cast<uint32_t>(i)]];
    const uint64_t h = detail::hashInterior(mask, kids, k);
    const uint32_t id = set.findOrInsert(h, out.nodeCount(), [&](uint32_t other) {
      if (out.masks[other] != mask) return false;
      const uint32_t* o = &out.children[out.firstChild[other]];
      for (int i = 0; i < k; ++i) {
        if (o[i] != kids[i]) return false;
      }
      return true;
    });
    if (id == out.nodeCount()) out.append(mask, kids);
    map[n] = id;
  }
  return out;
}

}  // namespace

Dag reduce(const Dag& dag) {
  if (!checkStructure(dag).isOk()) {
    Dag out;
    out.levels = dag.levels;
    out.transform = dag.transform;
    if (dag.levels >= kMinLevels && dag.levels <= kMaxLevels) {
      out.interior.resize(static_cast<size_t>(dag.levels - 2));
    }
    return out;
  }
  return detail::reduceRewired(dag, {});
}

namespace detail {

namespace {

// Both reduceRewired()s: `owned`, when given, is `dag` itself (and `ownedRewire`
// is `rewire`), freed height by height as it is merged.
Dag reduceRewiredImpl(const Dag& dag, const Rewire& rewire, Dag* owned, Rewire* ownedRewire) {
  Dag out;
  out.levels = dag.levels;
  out.transform = dag.transform;
  out.interior.resize(dag.interior.size());
  if (dag.empty()) return out;

  // Bottom-up: merge identical nodes.
  std::vector<uint64_t> leaves;
  std::vector<uint32_t> map(dag.leaves.size());
  {
    detail::IdHashSet set(dag.leaves.size());
    for (size_t i = 0; i < dag.leaves.size(); ++i) {
      const uint64_t w = dag.leaves[i];
      const uint32_t id = set.findOrInsert(detail::mix64(w), static_cast<uint32_t>(leaves.size()),
                                           [&](uint32_t o) { return leaves[o] == w; });
      if (id == leaves.size()) leaves.push_back(w);
      map[i] = id;
    }
  }
  if (owned) std::vector<uint64_t>().swap(owned->leaves);
  std::vector<InteriorLevel> merged(dag.interior.size());
  for (int h = 3; h <= dag.levels; ++h) {
    const size_t below = static_cast<size_t>(h - 1);
    if (below < rewire.size() && !rewire[below].empty()) {
      std::vector<uint32_t> composed(map.size());
      for (size_t c = 0; c < map.size(); ++c) composed[c] = map[rewire[below][c]];
      map.swap(composed);
      if (ownedRewire) std::vector<uint32_t>().swap((*ownedRewire)[below]);
    }
    std::vector<uint32_t> next;
    merged[h - 3] = dedupLevel(dag.level(h), map, next);
    map.swap(next);
    if (owned) owned->level(h) = InteriorLevel{};
  }
  const uint32_t root = map.empty() ? 0 : map[0];

  // Top-down: renumber in first-visit order, dropping unreachable nodes.
  std::vector<uint32_t> order{root};  // old ids of this height, in new order
  for (int h = dag.levels; h >= 3; --h) {
    const InteriorLevel& in = merged[h - 3];
    InteriorLevel& dst = out.level(h);
    const uint32_t belowCount =
        h == 3 ? static_cast<uint32_t>(leaves.size()) : merged[h - 4].nodeCount();
    std::vector<uint32_t> newId(belowCount, UINT32_MAX);
    std::vector<uint32_t> nextOrder;
    uint32_t kids[8];
    uint64_t childCount = 0;
    for (uint32_t old : order) childCount += in.firstChild[old + 1] - in.firstChild[old];
    dst.masks.reserve(order.size());
    dst.firstChild.reserve(order.size() + 1);
    dst.children.reserve(childCount);
    for (uint32_t old : order) {
      const uint8_t mask = in.masks[old];
      const int k = popcount8(mask);
      for (int i = 0; i < k; ++i) {
        const uint32_t c = in.children[in.firstChild[old] + static_cast<uint32_t>(i)];
        if (newId[c] == UINT32_MAX) {
          newId[c] = static_cast<uint32_t>(nextOrder.size());
          nextOrder.push_back(c);
        }
        kids[i] = newId[c];
      }
      dst.append(mask, kids);
    }
    order.swap(nextOrder);
    merged[h - 3] = InteriorLevel{};  // done with
  }
  out.leaves.reserve(order.size());
  for (uint32_t old : order) out.leaves.push_back(leaves[old]);
  return out;
}

}  // namespace

Dag reduceRewired(const Dag& dag, const Rewire& rewire) {
  return reduceRewiredImpl(dag, rewire, nullptr, nullptr);
}

Dag reduceRewired(Dag&& dag, Rewire&& rewire) {
  Dag out = reduceRewiredImpl(dag, rewire, &dag, &rewire);
  dag = Dag{};
  rewire.clear();
  return out;
}

}  // namespace detail

bool isCanonical(const Dag& dag) { return detail::checkCanonical(dag).isOk(); }

Result<Dag> coarsen(const Dag& dag, int height) {
  LSVDAG_RETURN_IF_ERROR(checkStructure(dag));
  if (dag.empty()) return invalidArgument("cannot coarsen an empty Dag");
  if (height < 0 || height > dag.levels) {
    return invalidArgument("level of detail " + std::to_string(height) + " outside [0, " +
                           std::to_string(dag.levels) + "]");
  }
  if (height == 0) return dag;
  const int L = dag.levels;
  // Occupancy word of an interior node at old height h + 2: bit 8*i + j is set when the
  // height-h cell j of block i exists (the new leaf word).
  auto occupancy = [&](int oldHeight, uint32_t node) -> uint64_t {
    const InteriorLevel& l = dag.level(oldHeight);
    uint64_t word = 0;
    uint32_t c = l.firstChild[node];
    for (int i = 0; i < 8; ++i) {
      if (!(l.masks[node] >> i & 1)) continue;
      const uint32_t child = l.children[c++];
      uint64_t cells;
      if (oldHeight - 1 == kLeafHeight) {  // height == 1: the child's non-empty 2^3 blocks
        const uint64_t w = dag.leaves[child];
        cells = 0;
        for (int b = 0; b < 8; ++b) cells |= static_cast<uint64_t>((w >> (8 * b) & 0xff) != 0) << b;
      } else {
        cells = dag.level(oldHeight - 1).masks[child];
      }
      word |= cells << (8 * i);
    }
    return word;
  };
  Dag out;
  out.transform = dag.transform;
  out.transform.voxelSize = dag.transform.voxelSize * static_cast<double>(uint64_t{1} << height);
  const int newLevels = L - height;
  if (newLevels >= kMinLevels) {
    out.levels = newLevels;
    const int base = height + 2;  // old height of the new leaves
    out.leaves.reserve(dag.nodeCount(base));
    for (uint32_t n = 0; n < dag.nodeCount(base); ++n) out.leaves.push_back(occupancy(base, n));
    for (int h = base + 1; h <= L; ++h) out.interior.push_back(dag.level(h));
    return reduce(out);
  }
  // A scene of 2^newLevels <= 4 cells per side: one leaf in a minimal cube.
  uint64_t word = 1;  // newLevels == 0: one cell
  if (newLevels == 2) {
    word = occupancy(L, 0);
  } else if (newLevels == 1) {
    word = dag.level(L).masks[0];
  }
  out.levels = kMinLevels;
  out.leaves.push_back(word);
  out.interior.resize(1);
  const uint32_t kid = 0;
  out.level(3).append(1, &kid);
  return out;
}

}  // namespace lsvdag
