#include "lsvdag/diff.h"

#include <algorithm>
#include <string>

#include "core/bits.h"

namespace lsvdag {

std::vector<std::vector<uint64_t>> subtreeVoxelCounts(const Dag& dag) {
  std::vector<std::vector<uint64_t>> counts(static_cast<size_t>(std::max(dag.levels, 2) + 1));
  auto& leaves = counts[kLeafHeight];
  leaves.reserve(dag.leaves.size());
  for (uint64_t w : dag.leaves) leaves.push_back(static_cast<uint64_t>(detail::popcount64(w)));
  for (int h = 3; h <= dag.levels; ++h) {
    const InteriorLevel& l = dag.level(h);
    const std::vector<uint64_t>& below = counts[static_cast<size_t>(h - 1)];
    std::vector<uint64_t>& here = counts[static_cast<size_t>(h)];
    here.resize(l.nodeCount());
    for (uint32_t n = 0; n < l.nodeCount(); ++n) {
      uint64_t s = 0;
      for (uint32_t c = l.firstChild[n]; c < l.firstChild[n + 1]; ++c) s += below[l.children[c]];
      here[n] = s;
    }
  }
  return counts;
}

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
    if ((size_ + 1) * 2 > keys_.size()) grow();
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

class PairWalk {
 public:
  PairWalk(const Dag& a, const Dag& b)
      : a_(a),
        b_(b),
        countA_(subtreeVoxelCounts(a)),
        countB_(subtreeVoxelCounts(b)),
        memo_(static_cast<size_t>(a.levels + 1)) {}

  uint64_t differing(int h, uint32_t x, uint32_t y) {
    if (h == kLeafHeight)
      return static_cast<uint64_t>(detail::popcount64(a_.leaves[x] ^ b_.leaves[y]));
    // Height 3 is at most eight popcounts: cheaper to redo than to look up.
    const uint64_t key = static_cast<uint64_t>(x) << 32 | y;
    PairMemo& memo = memo_[static_cast<size_t>(h)];
    if (h > 3) {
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
        d += differing(h - 1, la.children[ca++], lb.children[cb++]);
      } else if (inA) {
        d += countA_[static_cast<size_t>(h - 1)][la.children[ca++]];
      } else if (inB) {
        d += countB_[static_cast<size_t>(h - 1)][lb.children[cb++]];
      }
    }
    if (h > 3) memo.insert(key, d);
    return d;
  }

  uint64_t totalA() const {
    return countA_[static_cast<size_t>(a_.levels)].empty()
               ? 0
               : countA_[static_cast<size_t>(a_.levels)][0];
  }
  uint64_t totalB() const {
    return countB_[static_cast<size_t>(b_.levels)].empty()
               ? 0
               : countB_[static_cast<size_t>(b_.levels)][0];
  }

 private:
  const Dag& a_;
  const Dag& b_;
  std::vector<std::vector<uint64_t>> countA_, countB_;
  std::vector<PairMemo> memo_;  // per height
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

}  // namespace lsvdag
