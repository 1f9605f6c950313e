#include "lsvdag/diff.h"

#include <algorithm>
#include <string>

#include "core/bits.h"
#include "dag/reduce.h"

namespace lsvdag {

namespace {

// Child `c` of height h as the walk sees it: through rewire[h] where given.
inline uint32_t redirect(const detail::Rewire* rewire, int h, uint32_t c) {
  if (!rewire || static_cast<size_t>(h) >= rewire->size()) return c;
  const std::vector<uint32_t>& map = (*rewire)[static_cast<size_t>(h)];
  return map.empty() ? c : map[c];
}

// subtreeVoxelCounts() (of `dag` with `rewire` applied, when given), freeing
// each height below `keepFrom` once the height above it is counted, so that
// at most two low heights exist at once.
std::vector<std::vector<uint64_t>> subtreeVoxelCountsUpTo(const Dag& dag, int keepFrom,
                                                          const detail::Rewire* rewire = nullptr) {
  std::vector<std::vector<uint64_t>> counts(static_cast<size_t>(std::max(dag.levels, 2) + 1));
  auto& leaves = counts[kLeafHeight];
  leaves.reserve(dag.leaves.size());
  for (uint64_t w : dag.leaves) leaves.push_back(static_cast<uint64_t>(detail::popcount64(w)));
  for (int h = 3; h <= dag.levels; ++h) {
    const InteriorLevel& l = dag.level(h);
    std::vector<uint64_t>& below = counts[static_cast<size_t>(h - 1)];
    std::vector<uint64_t>& here = counts[static_cast<size_t>(h)];
    here.resize(l.nodeCount());
    for (uint32_t n = 0; n < l.nodeCount(); ++n) {
      uint64_t s = 0;
      for (uint32_t c = l.firstChild[n]; c < l.firstChild[n + 1]; ++c)
        s += below[redirect(rewire, h - 1, l.children[c])];
      here[n] = s;
    }
    if (h - 1 < keepFrom) std::vector<uint64_t>().swap(below);
  }
  return counts;
}

}  // namespace

std::vector<std::vector<uint64_t>> subtreeVoxelCounts(const Dag& dag) {
  return subtreeVoxelCountsUpTo(dag, 0);
}

namespace detail {

uint64_t voxelCountOfWellFormed(const Dag& dag) {
  if (dag.empty()) return 0;
  return subtreeVoxelCountsUpTo(dag, dag.levels)[static_cast<size_t>(dag.levels)][0];
}

}  // namespace detail

namespace {

// Memo of the walk: node pair -> differing voxels, open addressing. Keys are
// (x << 32 | y) with ids < 2^32 - 1, so all-ones never occurs as a key.
class PairMemo {
 public:
  static constexpr uint64_t kEmpty = UINT64_MAX;

  const uint64_t* find(uint64_t key) const {
    if (keys_.empty()) return nullptr;
    for (size_t i = detail::mix64(key) & mask_;; i = (i + 1) & mask_) {
      if (keys_[i] == key) return &values_[i];
      if (keys_[i] == kEmpty) return nullptr;
    }
  }

  void insert(uint64_t key, uint64_t value) {
    if ((size_ + 1) * 4 > keys_.size() * 3) grow();
    size_t i = detail::mix64(key) & mask_;
    while (keys_[i] != kEmpty) i = (i + 1) & mask_;
    keys_[i] = key;
    values_[i] = value;
    ++size_;
  }

 private:
  void grow() {
    std::vector<uint64_t> keys(std::max<size_t>(64, keys_.size() * 2), kEmpty);
    std::vector<uint64_t> values(keys.size());
    keys.swap(keys_);
    values.swap(values_);
    mask_ = keys_.size() - 1;
    size_ = 0;
    for (size_t i = 0; i < keys.size(); ++i) {
      if (keys[i] != kEmpty) insert(keys[i], values[i]);
    }
  }

  std::vector<uint64_t> keys_, values_;
  size_t mask_ = 0, size_ = 0;
};

// Heights below this are neither memoised nor have their voxel counts
// stored: a pair there is reached at most eight times per pair (or node)
// one height up, so redoing it costs a few hundred popcounts, while the
// lowest heights hold most nodes and would need most of the memory.
constexpr int kStoredFrom = 5;

// Voxel counts of every node of heights kStoredFrom and up; lower heights
// stay empty (they are counted again when needed).
std::vector<std::vector<uint64_t>> upperVoxelCounts(const Dag& dag,
                                                    const detail::Rewire* rewire = nullptr) {
  std::vector<std::vector<uint64_t>> counts = subtreeVoxelCountsUpTo(dag, kStoredFrom, rewire);
  for (int h = 0; h < kStoredFrom && h < static_cast<int>(counts.size()); ++h)
    std::vector<uint64_t>().swap(counts[static_cast<size_t>(h)]);
  return counts;
}

// Walks scene A against scene B, where B may be A itself with its
// references redirected (`rewireB`).
class PairWalk {
 public:
  PairWalk(const Dag& a, const Dag& b, const detail::Rewire* rewireB = nullptr)
      : a_(a),
        b_(b),
        rewireB_(rewireB),
        countA_(upperVoxelCounts(a)),
        countB_(upperVoxelCounts(b, rewireB)),
        memo_(static_cast<size_t>(a.levels + 1)) {
    if (rewireB_) markTouched();
  }

  uint64_t differing(int h, uint32_t x, uint32_t y) {
    if (h == kLeafHeight)
      return static_cast<uint64_t>(detail::popcount64(a_.leaves[x] ^ b_.leaves[y]));
    if (rewireB_ && x == y && !touched_[static_cast<size_t>(h)][x]) return 0;
    const uint64_t key = static_cast<uint64_t>(x) << 32 | y;
    PairMemo& memo = memo_[static_cast<size_t>(h)];
    if (h >= kStoredFrom) {
      if (const uint64_t* known = memo.find(key)) return *known;
    }
    const InteriorLevel& la = a_.level(h);
    const InteriorLevel& lb = b_.level(h);
    const uint8_t ma = la.masks[x], mb = lb.masks[y];
    uint32_t ca = la.firstChild[x], cb = lb.firstChild[y];
    uint64_t d = 0;
    for (int o = 0; o < 8; ++o) {
      const bool inA = ma >> o & 1, inB = mb >> o & 1;
      if (inA && inB) {
        d += differing(h - 1, la.children[ca++], childB(h - 1, lb.children[cb++]));
      } else if (inA) {
        d += count(a_, countA_, nullptr, h - 1, la.children[ca++]);
      } else if (inB) {
        d += count(b_, countB_, rewireB_, h - 1, childB(h - 1, lb.children[cb++]));
      }
    }
    if (h >= kStoredFrom) memo.insert(key, d);
    return d;
  }

  uint64_t totalA() const { return a_.empty() ? 0 : count(a_, countA_, nullptr, a_.levels, 0); }
  uint64_t totalB() const { return b_.empty() ? 0 : count(b_, countB_, rewireB_, b_.levels, 0); }

 private:
  uint32_t childB(int h, uint32_t c) const { return redirect(rewireB_, h, c); }

  // touched_[h][n]: the subtree of node n (of B, before redirection) holds
  // a redirected reference, so B's node n may differ from A's.
  void markTouched() {
    touched_.resize(static_cast<size_t>(b_.levels + 1));
    for (int h = 3; h <= b_.levels; ++h) {
      const InteriorLevel& l = b_.level(h);
      std::vector<uint8_t>& here = touched_[static_cast<size_t>(h)];
      const std::vector<uint8_t>* below = h > 3 ? &touched_[static_cast<size_t>(h - 1)] : nullptr;
      here.assign(l.nodeCount(), 0);
      for (uint32_t n = 0; n < l.nodeCount(); ++n) {
        for (uint32_t c = l.firstChild[n]; c < l.firstChild[n + 1]; ++c) {
          const uint32_t child = l.children[c];
          if (childB(h - 1, child) != child || (below && (*below)[child])) {
            here[n] = 1;
            break;
          }
        }
      }
    }
  }

  static uint64_t count(const Dag& d, const std::vector<std::vector<uint64_t>>& stored,
                        const detail::Rewire* rewire, int h, uint32_t id) {
    if (h == kLeafHeight) return static_cast<uint64_t>(detail::popcount64(d.leaves[id]));
    if (h >= kStoredFrom) return stored[static_cast<size_t>(h)][id];
    const InteriorLevel& l = d.level(h);
    uint64_t s = 0;
    for (uint32_t c = l.firstChild[id]; c < l.firstChild[id + 1]; ++c)
      s += count(d, stored, rewire, h - 1, redirect(rewire, h - 1, l.children[c]));
    return s;
  }

  const Dag& a_;
  const Dag& b_;
  const detail::Rewire* rewireB_;
  std::vector<std::vector<uint64_t>> countA_, countB_;
  std::vector<std::vector<uint8_t>> touched_;  // only when B is redirected
  std::vector<PairMemo> memo_;                 // per height
};

}  // namespace

Result<VoxelDiff> diffVoxels(const Dag& a, const Dag& b) {
  if (Status s = checkStructure(a); !s.isOk()) return invalidArgument("scene A: " + s.message());
  if (Status s = checkStructure(b); !s.isOk()) return invalidArgument("scene B: " + s.message());
  if (a.levels != b.levels) {
    return invalidArgument("the scenes have different levels (" + std::to_string(a.levels) +
                           " and " + std::to_string(b.levels) + ")");
  }
  PairWalk walk(a, b);
  VoxelDiff d;
  d.voxelsA = walk.totalA();
  d.voxelsB = walk.totalB();
  if (a.empty() || b.empty()) {
    d.differing = d.voxelsA + d.voxelsB;
  } else {
    d.differing = walk.differing(a.levels, 0, 0);
  }
  return d;
}

namespace detail {

VoxelDiff diffRewired(const Dag& dag, const Rewire& rewire) {
  PairWalk walk(dag, dag, &rewire);
  VoxelDiff d;
  d.voxelsA = walk.totalA();
  d.voxelsB = walk.totalB();
  if (!dag.empty()) d.differing = walk.differing(dag.levels, 0, 0);
  return d;
}

}  // namespace detail

}  // namespace lsvdag
