// Chunked DAG construction (docs/architecture.md §Building): a VoxelSource hands out cubes of
// 2^C voxels ("chunks") in Morton order; each chunk becomes a small local
// DAG with its own deduplication; per-height level tables merge the chunks
// into one canonical Dag; the levels above C are built last.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "lsvdag/api.h"
#include "lsvdag/communicator.h"
#include "lsvdag/dag.h"
#include "lsvdag/progress.h"
#include "lsvdag/status.h"

namespace lsvdag {

/// One non-empty 4x4x4 brick of a chunk: `brick` is the brick's Morton index
/// inside the chunk (0 .. 8^(C-2)-1), `bits` the leaf word (docs/architecture.md §Terms).
struct LeafEntry {
  uint64_t brick;
  uint64_t bits;
};

/// Produces the voxels of one chunk at a time. A worker is used by one thread;
/// different workers of one source run concurrently.
class LSVDAG_API ChunkWorker {
 public:
  virtual ~ChunkWorker() = default;
  /// Replaces `out` with the chunk's non-empty bricks, sorted by `brick`,
  /// without duplicates. `chunk` is one of the codes prepare() returned.
  virtual Status leaves(uint64_t chunk, std::vector<LeafEntry>& out) = 0;
};

/// A scene to build: its size, its place in the world and its voxels.
class LSVDAG_API VoxelSource {
 public:
  virtual ~VoxelSource() = default;
  /// Levels L of the scene: a cube of 2^L voxels per side.
  virtual int levels() const = 0;
  virtual GridTransform transform() const = 0;
  /// Called once before any worker runs, with the chunk size in levels
  /// C (3 <= C <= L). Returns the Morton codes, ascending, of every chunk
  /// that may hold voxels; all other chunks are empty.
  virtual Result<std::vector<uint64_t>> prepare(int chunkLevels) = 0;
  virtual std::unique_ptr<ChunkWorker> makeWorker() const = 0;
};

/// What a build cost beyond RAM.
struct BuildStats {
  uint64_t spillBytes = 0;  // compressed bytes written to spill files
  uint64_t spillRuns = 0;   // runs of the level tables written to disk
  int chunkLevels = 0;      // the chunk size C used
  /// A build across ranks (BuildOptions::communicator): the ranks, and the
  /// bytes they sent one another to merge their tables. spillBytes and
  /// spillRuns are then the sums over the ranks. On one process: 1 and 0.
  int ranks = 1;
  uint64_t sentBytes = 0;
  /// Seconds rank 0 waited, its own chunks built, for the slowest rank to
  /// finish its chunks; then the seconds it spent merging the ranks' tables
  /// (heights 2..C) and building the levels above them.
  double waitSeconds = 0;
  double mergeSeconds = 0;
  /// Of mergeSeconds, the part rank 0 spent receiving and appending the
  /// scene's nodes: the one step of the merge that does not shrink with more ranks.
  double gatherSeconds = 0;
};

struct BuildOptions {
  /// Chunk size C in levels; 0 picks min(L, 9), lowered (down to 6) while the
  /// workers' chunk buffers, 8 · 8^(C-2) bytes each, would pass an eighth of
  /// memoryLimit. Must be in [3, L] otherwise.
  int chunkLevels = 0;
  /// Worker threads; 0 uses the hardware concurrency. Output is identical for any value.
  int threads = 0;
  ProgressCallback progress;
  /// Memory in bytes for the build (0: no limit, all in RAM). An eighth of
  /// it bounds the run of level tables held in RAM before the run is written
  /// to disk, a sixteenth each of the two sorts of the merge at the end; the
  /// rest is left to the chunk workers (about 16 MiB each at the default
  /// chunk size) and to the result, the scene's Dag. Output is identical for
  /// any value.
  uint64_t memoryLimit = 0;
  /// Directory for spill files; empty: $TMPDIR, or /tmp. Spill files are
  /// named lsvdag-spill-XXXXXX and removed whether the build succeeds or not.
  std::string tmpDir;
  /// A build across processes (docs/distributed.md): every rank of the
  /// communicator calls buildDag() with the same source and options, each
  /// builds the chunks of one Morton range, and the ranks merge their level
  /// tables through the communicator. Rank 0 returns the scene's Dag, equal
  /// to a build in one process; the other ranks return an empty Dag. Every
  /// rank returns the same status. memoryLimit applies to each rank. Null,
  /// or a communicator of one rank: this process builds alone.
  Communicator* communicator = nullptr;
};

/// A build's output: the scene and what building it cost. (Every operation
/// that makes a Dag and measures itself returns {dag, stats} this way; see
/// LossyResult.)
struct BuildResult {
  Dag dag;  // canonical
  BuildStats stats;
};

/// Builds the canonical lossless Dag of a source. Fails with the source's own
/// error, kInvalidArgument for bad options, kInvalidInput for an empty scene,
/// kOutOfRange if a height exceeds 2^32 nodes, kIoError when spill files
/// cannot be created, written or read (naming the directory or file), or
/// kCancelled.
LSVDAG_API Result<BuildResult> buildDag(VoxelSource& source, const BuildOptions& options = {});

/// A source over an explicit list of voxel coordinates (duplicates allowed).
/// Fails if a coordinate lies outside the 2^levels cube.
LSVDAG_API Result<std::unique_ptr<VoxelSource>> makeVoxelListSource(
    int levels, std::vector<std::array<uint32_t, 3>> voxels, GridTransform transform = {});

}  // namespace lsvdag
