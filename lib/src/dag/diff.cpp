#include "lsvdag/diff.h"

#include <string>
#include <unordered_map>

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
    const uint64_t key = static_cast<uint64_t>(x) << 32 | y;
    auto& memo = memo_[static_cast<size_t>(h)];
    if (auto it = memo.find(key); it != memo.end()) return it->second;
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
    memo.emplace(key, d);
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
  std::vector<std::unordered_map<uint64_t, uint64_t>> memo_;  // per height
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
