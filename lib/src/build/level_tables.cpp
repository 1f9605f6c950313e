#include "build/level_tables.h"

#include <string>

namespace lsvdag::detail {
namespace {

class InMemoryLevelTables final : public LevelTables {
 public:
  InMemoryLevelTables(int levels, int chunkLevels) : chunkLevels_(chunkLevels) {
    merged_.dag.reset(levels);
  }

  Status addChunk(const Dag& chunk) override {
    if (chunk.levels != chunkLevels_ || chunk.empty()) {
      return internalError("chunk Dag of " + std::to_string(chunk.levels) + " levels, expected " +
                           std::to_string(chunkLevels_));
    }
    DedupDag& g = merged_.dag;
    map_.resize(chunk.leaves.size());
    for (size_t i = 0; i < chunk.leaves.size(); ++i) map_[i] = g.leaf(chunk.leaves[i]);
    uint32_t kids[8];
    for (int h = 3; h <= chunkLevels_; ++h) {
      const InteriorLevel& l = chunk.level(h);
      next_.resize(l.nodeCount());
      for (uint32_t n = 0; n < l.nodeCount(); ++n) {
        const uint32_t first = l.firstChild[n];
        const uint32_t k = l.firstChild[n + 1] - first;
        for (uint32_t c = 0; c < k; ++c) kids[c] = map_[l.children[first + c]];
        next_[n] = g.interior(h, l.masks[n], kids);
      }
      map_.swap(next_);
    }
    if (map_.size() != 1) return internalError("chunk Dag without a single root");
    merged_.chunkRoots.push_back(map_[0]);
    if (g.dag().leaves.size() > UINT32_MAX - 1) return outOfRange("more than 2^32 leaves");
    return Status::ok();
  }

  Result<MergedLevels> finish() override { return std::move(merged_); }

 private:
  int chunkLevels_;
  MergedLevels merged_;
  std::vector<uint32_t> map_, next_;
};

}  // namespace

std::unique_ptr<LevelTables> makeInMemoryLevelTables(int levels, int chunkLevels) {
  return std::make_unique<InMemoryLevelTables>(levels, chunkLevels);
}

}  // namespace lsvdag::detail
