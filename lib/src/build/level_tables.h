// Global per-height node tables that merge chunk DAGs (DESIGN.md §2). Chunks
// arrive in Morton order; after finish() the tables hold heights 2..C of the
// scene's canonical Dag and the global id of every chunk's root.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "build/dedup_dag.h"
#include "lsvdag/status.h"

namespace lsvdag::detail {

struct MergedLevels {
  DedupDag dag;                      // heights 2..C filled; levels = L
  std::vector<uint32_t> chunkRoots;  // global height-C id of each chunk, in order of addition
};

class LevelTables {
 public:
  virtual ~LevelTables() = default;
  /// Adds the local Dag of the next chunk in Morton order (its levels == C).
  virtual Status addChunk(const Dag& chunk) = 0;
  virtual Result<MergedLevels> finish() = 0;
};

/// Level tables held in RAM: each chunk is merged as it arrives.
std::unique_ptr<LevelTables> makeInMemoryLevelTables(int levels, int chunkLevels);

}  // namespace lsvdag::detail
