#include "lsvdag/build.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <new>
#include <string>
#include <thread>

#include "builder/chunk_builder.h"
#include "builder/distributed.h"
#include "builder/level_tables.h"
#include "core/bits.h"

namespace lsvdag {
namespace {

using detail::ChunkBuilder;

// What a worker hands to the merging thread for one chunk.
struct ChunkResult {
  bool ready = false;
  Status status;
  Dag dag;
  uint64_t voxels = 0;
};

uint64_t brickVoxels(const std::vector<LeafEntry>& bricks) {
  uint64_t n = 0;
  for (const LeafEntry& b : bricks) n += static_cast<uint64_t>(detail::popcount64(b.bits));
  return n;
}

Status checkBricks(const std::vector<LeafEntry>& bricks, uint64_t limit, uint64_t chunk) {
  for (size_t i = 0; i < bricks.size(); ++i) {
    if (bricks[i].bits == 0 || bricks[i].brick >= limit ||
        (i > 0 && bricks[i].brick <= bricks[i - 1].brick)) {
      return internalError("voxel source returned unsorted or empty bricks for chunk " +
                           std::to_string(chunk));
    }
  }
  return Status::ok();
}

// Checks the chunk codes prepare() returned.
Status checkChunks(const std::vector<uint64_t>& chunks, int L, int C) {
  const uint64_t chunkLimit = 1ULL << (3 * (L - C));
  for (size_t i = 0; i < chunks.size(); ++i) {
    if (chunks[i] >= chunkLimit || (i > 0 && chunks[i] <= chunks[i - 1])) {
      return internalError("voxel source listed chunks out of order or out of range");
    }
  }
  return Status::ok();
}

// The memory of each sort that merges level tables (the spilling tables'
// two, and the owner's sort across ranks): a sixteenth of the limit.
uint64_t sortShare(const BuildOptions& options) {
  return std::max<uint64_t>(options.memoryLimit / 16, 1);
}

Result<std::unique_ptr<detail::LevelTables>> makeTables(int L, int C, const BuildOptions& options) {
  if (options.memoryLimit == 0) return detail::makeInMemoryLevelTables(L, C);
  detail::SpillOptions spill;
  // An eighth for the run of level tables in RAM, and a sixteenth for each
  // of the merge's two sorts; the rest is for the chunk workers and the
  // result, which grows to the size of the scene's Dag.
  spill.budgetBytes = std::max<uint64_t>(options.memoryLimit / 8, 1);
  spill.sortBytes = sortShare(options);
  spill.tmpDir = options.tmpDir;
  spill.progress = options.progress;
  return detail::makeSpillingLevelTables(L, C, std::move(spill));
}

// Builds `chunks` (ascending Morton codes) into `tables` on `threads`
// threads, in Morton order, and appends the non-empty ones to `nonEmpty`.
Status buildChunks(VoxelSource& source, const std::vector<uint64_t>& chunks, int C, int threads,
                   detail::LevelTables& tables, const BuildOptions& options,
                   std::vector<uint64_t>& nonEmpty) {
  const uint64_t brickLimit = 1ULL << (3 * (C - 2));
  threads = static_cast<int>(
      std::min<size_t>(static_cast<size_t>(threads), std::max<size_t>(chunks.size(), 1)));
  nonEmpty.reserve(chunks.size());
  const uint64_t total = chunks.size();
  uint64_t voxels = 0;
  auto report = [&](uint64_t done) -> Status {
    if (options.progress && !options.progress(Progress{"voxelize", done, total, voxels})) {
      return cancelled("cancelled during voxelization");
    }
    return Status::ok();
  };

  if (threads <= 1) {
    std::unique_ptr<ChunkWorker> worker = source.makeWorker();
    ChunkBuilder builder(C);
    std::vector<LeafEntry> bricks;
    for (size_t i = 0; i < chunks.size(); ++i) {
      LSVDAG_RETURN_IF_ERROR(worker->leaves(chunks[i], bricks));
      LSVDAG_RETURN_IF_ERROR(checkBricks(bricks, brickLimit, chunks[i]));
      if (!bricks.empty()) {
        voxels += brickVoxels(bricks);
        LSVDAG_RETURN_IF_ERROR(tables.addChunk(builder.build(bricks)));
        nonEmpty.push_back(chunks[i]);
      }
      LSVDAG_RETURN_IF_ERROR(report(i + 1));
    }
  } else {
    // Workers build chunks ahead of the merge, at most `window` chunks ahead;
    // this thread merges them strictly in Morton order.
    const size_t window = static_cast<size_t>(threads) * 2;
    std::vector<ChunkResult> slots(window);
    std::mutex mu;
    std::condition_variable cv;
    size_t merged = 0;
    std::atomic<size_t> nextChunk{0};
    std::atomic<bool> stop{false};
    // A worker that cannot go on (an allocation failed outside a chunk) says
    // so here and stops; the merge then stops too.
    Status workerFailure;
    bool workerFailed = false;
    auto workOn = [&]() {
      std::unique_ptr<ChunkWorker> worker = source.makeWorker();
      ChunkBuilder builder(C);
      std::vector<LeafEntry> bricks;
      while (!stop.load()) {
        const size_t i = nextChunk.fetch_add(1);
        if (i >= chunks.size()) return;
        {
          std::unique_lock<std::mutex> lock(mu);
          cv.wait(lock, [&] { return stop.load() || i < merged + window; });
          if (stop.load()) return;
        }
        ChunkResult r;
        bool broken = false;  // an allocation failed: the builder's state is not to be trusted
        try {
          r.status = worker->leaves(chunks[i], bricks);
          if (r.status.isOk()) r.status = checkBricks(bricks, brickLimit, chunks[i]);
          if (r.status.isOk() && !bricks.empty()) {
            r.voxels = brickVoxels(bricks);
            r.dag = builder.build(bricks);
          }
        } catch (const std::bad_alloc&) {
          r.status = outOfMemory("building chunk " + std::to_string(i));
          broken = true;
        }
        r.ready = true;
        {
          std::lock_guard<std::mutex> lock(mu);
          slots[i % window] = std::move(r);
        }
        cv.notify_all();
        // The merge stops at this chunk's error; this worker stops here, since
        // its builder may be half-way through a change.
        if (broken) return;
      }
    };
    auto work = [&]() {
      try {
        workOn();
      } catch (const std::bad_alloc&) {
        std::lock_guard<std::mutex> lock(mu);
        if (!workerFailed) workerFailure = outOfMemory("setting up a build thread");
        workerFailed = true;
        stop.store(true);
      }
      cv.notify_all();
    };
    std::vector<std::thread> pool;
    try {
      for (int t = 0; t < threads; ++t) pool.emplace_back(work);
    } catch (const std::exception&) {  // no memory for another thread: go on with fewer
    }
    if (pool.empty()) return outOfMemory("starting the build's threads");
    Status failure;
    for (size_t i = 0; i < chunks.size() && failure.isOk(); ++i) {
      ChunkResult r;
      {
        std::unique_lock<std::mutex> lock(mu);
        cv.wait(lock, [&] { return slots[i % window].ready || workerFailed; });
        if (!slots[i % window].ready) {
          failure = workerFailure;
          break;
        }
        r = std::move(slots[i % window]);
        slots[i % window] = ChunkResult{};
      }
      if (!r.status.isOk()) {
        failure = r.status;
      } else if (!r.dag.empty()) {
        voxels += r.voxels;
        try {
          failure = tables.addChunk(r.dag);
          nonEmpty.push_back(chunks[i]);
        } catch (const std::bad_alloc&) {
          failure = outOfMemory("merging chunk " + std::to_string(i));
        }
      }
      if (failure.isOk()) failure = report(i + 1);
      {
        std::lock_guard<std::mutex> lock(mu);
        merged = i + 1;
      }
      cv.notify_all();
    }
    if (!failure.isOk()) stop.store(true);
    cv.notify_all();
    for (std::thread& t : pool) t.join();
    LSVDAG_RETURN_IF_ERROR(failure);
  }
  return Status::ok();
}

// The levels above the chunks, over the chunk roots.
void buildTop(const std::vector<uint64_t>& chunks, detail::MergedLevels& merged, int C, int L) {
  std::vector<detail::KeyedId> top;
  top.reserve(chunks.size());
  for (size_t i = 0; i < chunks.size(); ++i) top.push_back({chunks[i], merged.chunkRoots[i]});
  detail::buildUpward(top, C + 1, L, merged.dag);
}

// Every rank's chunk size; the smallest is used by all.
Result<int> commonChunkLevels(Communicator& comm, int C) {
  LSVDAG_ASSIGN_OR_RETURN(const std::vector<uint64_t> all,
                          detail::gatherValues(comm, {static_cast<uint64_t>(C)}));
  return static_cast<int>(*std::min_element(all.begin(), all.end()));
}

// buildDag() on every rank of options.communicator.
Result<BuildResult> buildAcrossRanks(VoxelSource& source, const BuildOptions& options, int L, int C,
                                     int threads) {
  Communicator& comm = *options.communicator;
  const size_t ranks = static_cast<size_t>(comm.size());
  const size_t rank = static_cast<size_t>(comm.rank());
  LSVDAG_ASSIGN_OR_RETURN(C, commonChunkLevels(comm, C));
  Result<std::vector<uint64_t>> prepared = source.prepare(C);
  Status s = prepared.status();
  if (s.isOk()) s = checkChunks(*prepared, L, C);
  LSVDAG_RETURN_IF_ERROR(detail::agree(comm, s));

  // This rank's Morton range: an equal share of the chunks.
  const std::vector<uint64_t>& all = *prepared;
  const size_t begin = all.size() * rank / ranks, end = all.size() * (rank + 1) / ranks;
  const std::vector<uint64_t> mine(all.begin() + static_cast<std::ptrdiff_t>(begin),
                                   all.begin() + static_cast<std::ptrdiff_t>(end));
  std::vector<uint64_t> nonEmpty;
  detail::MergedLevels local;
  BuildStats own;
  s = [&]() -> Status {
    LSVDAG_ASSIGN_OR_RETURN(std::unique_ptr<detail::LevelTables> tables, makeTables(L, C, options));
    LSVDAG_RETURN_IF_ERROR(buildChunks(source, mine, C, threads, *tables, options, nonEmpty));
    LSVDAG_ASSIGN_OR_RETURN(local, tables->finish());
    own = tables->stats();
    return Status::ok();
  }();
  const auto waitStart = std::chrono::steady_clock::now();
  LSVDAG_RETURN_IF_ERROR(detail::agree(comm, s));

  const auto mergeStart = std::chrono::steady_clock::now();
  const double waited = std::chrono::duration<double>(mergeStart - waitStart).count();
  detail::SpillCounters counters;
  detail::RankMergeOptions mo;
  if (options.memoryLimit > 0) {
    mo.sortBytes = sortShare(options);
    mo.tmpDir = detail::spillDirectory(options.tmpDir);
    mo.counters = &counters;
  }
  LSVDAG_ASSIGN_OR_RETURN(detail::RankMerge merge,
                          detail::mergeAcrossRanks(comm, std::move(local), nonEmpty, L, C, mo));
  BuildResult result;
  s = Status::ok();
  if (rank == 0) {
    if (merge.chunks.empty()) {
      s = invalidInput("the scene is empty: no voxel is set");
    } else {
      buildTop(merge.chunks, merge.merged, C, L);
      result.dag = std::move(merge.merged.dag.dag());
      result.dag.levels = L;
      result.dag.transform = source.transform();
    }
  }
  LSVDAG_RETURN_IF_ERROR(detail::agree(comm, s));
  LSVDAG_ASSIGN_OR_RETURN(std::vector<uint64_t> sums,
                          detail::sumOverRanks(comm, {own.spillBytes + counters.bytes,
                                                      own.spillRuns, merge.sentBytes}));
  result.stats.spillBytes = sums[0];
  result.stats.spillRuns = sums[1];
  result.stats.sentBytes = sums[2];
  result.stats.ranks = static_cast<int>(ranks);
  result.stats.mergeSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - mergeStart).count();
  result.stats.waitSeconds = waited;
  result.stats.gatherSeconds = merge.gatherSeconds;
  result.stats.chunkLevels = C;
  return result;
}

}  // namespace

Result<BuildResult> buildDag(VoxelSource& source, const BuildOptions& options) {
  const int L = source.levels();
  if (L < kMinLevels || L > kMaxLevels) {
    return invalidArgument("levels " + std::to_string(L) + " outside [" +
                           std::to_string(kMinLevels) + ", " + std::to_string(kMaxLevels) + "]");
  }
  int threads = options.threads > 0
                    ? options.threads
                    : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  int C = options.chunkLevels;
  if (C == 0) {
    C = std::min(L, 9);
    // Each worker's dense brick buffer is 8 · 8^(C-2) bytes (16 MiB at C = 9).
    auto buffers = [&](int c) { return static_cast<uint64_t>(threads) << (3 * (c - 2) + 3); };
    while (options.memoryLimit > 0 && C > 6 && buffers(C) > options.memoryLimit / 8) --C;
  }
  if (C < 3 || C > L) {
    return invalidArgument("chunk levels " + std::to_string(C) + " outside [3, " +
                           std::to_string(L) + "]");
  }
  // One rank builds as one process does (no merge across ranks to make).
  if (options.communicator && options.communicator->size() > 1)
    return buildAcrossRanks(source, options, L, C, threads);
  LSVDAG_ASSIGN_OR_RETURN(std::vector<uint64_t> chunks, source.prepare(C));
  LSVDAG_RETURN_IF_ERROR(checkChunks(chunks, L, C));
  LSVDAG_ASSIGN_OR_RETURN(std::unique_ptr<detail::LevelTables> tables, makeTables(L, C, options));
  std::vector<uint64_t> nonEmptyChunks;
  LSVDAG_RETURN_IF_ERROR(buildChunks(source, chunks, C, threads, *tables, options, nonEmptyChunks));
  if (nonEmptyChunks.empty()) return invalidInput("the scene is empty: no voxel is set");
  LSVDAG_ASSIGN_OR_RETURN(detail::MergedLevels merged, tables->finish());
  BuildResult result;
  result.stats = tables->stats();
  result.stats.chunkLevels = C;
  buildTop(nonEmptyChunks, merged, C, L);
  result.dag = std::move(merged.dag.dag());
  result.dag.levels = L;
  result.dag.transform = source.transform();
  return result;
}

}  // namespace lsvdag
