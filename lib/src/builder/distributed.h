// The merge of a build across ranks (docs/distributed.md). Each rank has
// built the chunks of one Morton range into its own level tables; ranks are
// runs of consecutive chunks, as in the spilling tables, so a node's global id
// is the rank of its first occurrence among all first occurrences ordered by
// (rank, local id). Each height is merged by a distributed sort by key: every
// occurrence goes to the rank that owns its key's hash, the owner finds the
// first, the first's rank numbers it and tells the others.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "builder/level_tables.h"
#include "core/collectives.h"
#include "core/spill_file.h"
#include "lsvdag/communicator.h"
#include "lsvdag/status.h"

namespace lsvdag::detail {

/// The scene's heights 2..C, on rank 0.
struct RankMerge {
  MergedLevels merged;           // rank 0: the whole scene's; other ranks: empty
  std::vector<uint64_t> chunks;  // rank 0: the Morton code of each chunk root, in order
  uint64_t sentBytes = 0;        // bytes this rank sent to other ranks
  double gatherSeconds = 0;      // in the gathers of the firsts, and (rank 0) appending them
};

struct RankMergeOptions {
  /// Memory for the sort of one height's records at their owner (0: in RAM);
  /// past it the sort spills to `tmpDir`.
  uint64_t sortBytes = 0;
  std::string tmpDir;  // resolved spill directory, used when sortBytes != 0
  size_t mergeFanIn = 16;
  SpillCounters* counters = nullptr;
};

/// Merges the ranks' tables. `local` holds this rank's heights 2..C (ids in
/// first-insertion order over its chunks) and the root of each of its
/// non-empty chunks, whose Morton codes are `chunks`; ranks hold ascending,
/// disjoint Morton ranges in rank order. Collective; every rank returns the
/// same status.
Result<RankMerge> mergeAcrossRanks(Communicator& comm, MergedLevels local,
                                   const std::vector<uint64_t>& chunks, int levels, int chunkLevels,
                                   const RankMergeOptions& options);

}  // namespace lsvdag::detail
