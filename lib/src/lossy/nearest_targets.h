// The rate-distortion method's nearest targets (docs/lossy-pass.md §16.2):
// for each member of one height, its nearest nodes of that height within
// reach and of the structure the freedom allows, found exactly by a
// pivot-bounded search inside structure groups.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "lossy/ranks.h"
#include "lsvdag/dag.h"

namespace lsvdag::detail {

struct Near {
  uint32_t node;
  uint32_t distance;
};

/// The farthest a member looks for targets, in voxels: m(h) is capped there,
/// so that a distance fits 16 bits in the lists (m(h) = round(h² · p) passes
/// it only for p > 181 at height 19).
constexpr uint32_t kMaxReach = 65535;

/// Targets one after another, their ids and distances side by side (6 bytes a
/// target, the bulk of a height's lists), in chunks of 2^13: the search's
/// many small blocks are copied into the lists block by block and freed, and
/// chunks of about their size take up the memory they leave, where one large
/// array would need fresh memory for all of them at once.
class NearArray {
 public:
  size_t size() const { return size_; }
  Near operator[](size_t k) const {
    const Chunk& c = chunks_[k >> kShift];
    return {c.node[k & kMask], c.distance[k & kMask]};
  }
  void push_back(Near n) {
    if ((size_ & kMask) == 0) chunks_.emplace_back();
    Chunk& c = chunks_.back();
    c.node[size_ & kMask] = n.node;
    c.distance[size_ & kMask] = static_cast<uint16_t>(n.distance);
    ++size_;
  }

 private:
  static constexpr int kShift = 13;
  static constexpr size_t kMask = (size_t{1} << kShift) - 1;
  struct Chunk {
    std::unique_ptr<uint32_t[]> node{new uint32_t[kMask + 1]};
    std::unique_ptr<uint16_t[]> distance{new uint16_t[kMask + 1]};
  };
  std::vector<Chunk> chunks_;
  size_t size_ = 0;
};

// One height's members (those with at least one target) and what the
// selection needs of them.
struct HeightLists {
  std::vector<uint32_t> members;
  std::vector<uint32_t> first{0};  // members.size() + 1 offsets into `near`
  NearArray near;                  // nearest first
  /// Merges up to a transform (symmetric_classes.h): per entry of `near`,
  /// the transform (a NodeTransform index) that turns its target class into
  /// the subtree the member comes nearest; empty otherwise.
  std::vector<uint8_t> transform;
  std::vector<uint64_t> saving;  // per member, paper-accounting bytes
  std::vector<uint32_t> order;   // members by gain with their nearest target, best first
  uint64_t comparisons = 0;
  double seconds = 0;
};

/// Height 2: each leaf x with reach[x] > 0 gets the leaves one bit away
/// (with freedom >= 1 also across 2³ blocks). Fills members, first, near
/// and comparisons of `lists`.
///
/// Both searches split their members in their order of search into shares
/// of about equal count: with a `share` of several, only this one's members
/// search, and the shares' lists put together in share order are the lists
/// of the whole search.
void leafTargets(const Dag& dag, const std::vector<uint64_t>& erc,
                 const std::vector<uint32_t>& reach, int freedom, int threads, HeightLists& lists,
                 Share share = {});

/// Heights >= 3: each node x with reach[x] > 0 gets its nearest nodes within
/// reach[x] voxels among those of equal `hash` and structure (up to
/// `freedom`, as subtreeDistance()); m(h) bounds every reach.
void interiorTargets(const Dag& dag, int h, const std::vector<uint32_t>& hash,
                     const std::vector<uint64_t>& erc, const std::vector<uint32_t>& reach,
                     uint64_t m, int freedom, int threads, HeightLists& lists, Share share = {});

}  // namespace lsvdag::detail
