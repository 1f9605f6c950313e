// The build across ranks (BuildOptions::communicator), on ranks that are
// threads of this process: rank 0's Dag is the one-process Dag for any rank
// count, chunk size and memory limit; every rank returns the same status.
#include <gtest/gtest.h>

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "lsvdag/build.h"
#include "lsvdag/dag.h"
#include "lsvdag/mesh.h"
#include "support/run_app.h"
#include "support/test_support.h"
#include "support/thread_communicator.h"

namespace lsvdag {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;
using testing::Voxel;

using MakeSource = std::function<std::unique_ptr<VoxelSource>()>;

// buildDag() on `ranks` ranks, each with its own source; the results by rank.
std::vector<Result<BuildResult>> onRanks(int ranks, const MakeSource& make,
                                         const BuildOptions& options) {
  std::vector<std::optional<Result<BuildResult>>> out(static_cast<size_t>(ranks));
  testing::runOnRanks(ranks, [&](Communicator& comm) {
    std::unique_ptr<VoxelSource> source = make();
    BuildOptions o = options;
    o.communicator = &comm;
    out[static_cast<size_t>(comm.rank())].emplace(buildDag(*source, o));
  });
  std::vector<Result<BuildResult>> results;
  for (auto& r : out) results.push_back(std::move(*r));
  return results;
}

MakeSource voxelSource(int levels, const std::vector<Voxel>& voxels) {
  return [levels, &voxels] {
    std::vector<std::array<uint32_t, 3>> list(voxels.begin(), voxels.end());
    return makeVoxelListSource(levels, std::move(list)).value();
  };
}

// Rank 0 has the reference Dag, the others an empty one, all the same stats.
void expectOneScene(const std::vector<Result<BuildResult>>& results, const Dag& reference) {
  const int ranks = static_cast<int>(results.size());
  for (int r = 0; r < ranks; ++r) {
    SCOPED_TRACE("rank " + std::to_string(r));
    ASSERT_TRUE(results[static_cast<size_t>(r)].isOk())
        << results[static_cast<size_t>(r)].status().message();
    const BuildResult& b = *results[static_cast<size_t>(r)];
    if (r == 0) {
      EXPECT_TRUE(testing::identicalDags(reference, b.dag));
    } else {
      EXPECT_TRUE(b.dag.empty());
    }
    EXPECT_EQ(b.stats.ranks, ranks);  // one rank builds alone: ranks 1 too
    EXPECT_EQ(b.stats.sentBytes, results[0]->stats.sentBytes);
    EXPECT_EQ(b.stats.spillRuns, results[0]->stats.spillRuns);
    if (ranks == 1) {
      EXPECT_EQ(b.stats.sentBytes, 0u);
    } else {
      EXPECT_GT(b.stats.sentBytes, 0u);
    }
  }
}

TEST(DistributedBuild, VoxelScenesAreIdenticalToOneProcess) {
  TempDir dir;
  for (int levels : {5, 7, 9}) {
    const std::vector<Voxel> voxels =
        testing::boxesAndLattice(levels, 300 + static_cast<uint64_t>(levels), 2500);
    BuildOptions base;
    base.threads = 1;
    const Dag reference = testing::buildFromVoxels(levels, voxels, base);
    // L = 9 in chunks of 8^4: thousands of chunks, so fewer cases (under the
    // sanitizers, 3 ranks only).
    const bool big = levels == 9;
    for (int ranks : big ? (testing::kSanitized ? std::vector<int>{3} : std::vector<int>{2, 3})
                         : std::vector<int>{1, 2, 3, 5}) {
      for (int chunkLevels :
           big ? std::vector<int>{levels - 1, levels} : std::vector<int>{4, levels}) {
        for (uint64_t limit : big ? std::vector<uint64_t>{0, uint64_t{1} << 16}
                                  : std::vector<uint64_t>{0, 1, uint64_t{1} << 16}) {
          SCOPED_TRACE("L=" + std::to_string(levels) + " ranks=" + std::to_string(ranks) +
                       " C=" + std::to_string(chunkLevels) + " limit=" + std::to_string(limit));
          BuildOptions o;
          o.chunkLevels = chunkLevels;
          o.threads = 1 + chunkLevels % 2;
          o.memoryLimit = limit;
          o.tmpDir = dir.path();
          const auto results = onRanks(ranks, voxelSource(levels, voxels), o);
          expectOneScene(results, reference);
          if (limit == 1 && chunkLevels < levels - 1) {
            EXPECT_GT(results[0]->stats.spillRuns, static_cast<uint64_t>(ranks));
          }
        }
      }
    }
  }
  EXPECT_TRUE(testing::listDir(dir.path()).empty());
}

TEST(DistributedBuild, MeshesAreIdenticalToOneProcess) {
  const TriangleMesh mesh = testing::randomMesh(77, 80);
  const MeshFit fit = testing::cubeFit(0, 128);
  for (int levels : {6, 8}) {
    const Dag reference = testing::buildFromMesh(mesh, levels, fit);
    for (int ranks : {2, 3, 4}) {
      SCOPED_TRACE("L=" + std::to_string(levels) + " ranks=" + std::to_string(ranks));
      BuildOptions o;
      o.chunkLevels = 5;
      o.threads = 2;
      const auto results = onRanks(
          ranks, [&] { return makeMeshSource(mesh, levels, fit).value(); }, o);
      expectOneScene(results, reference);
    }
  }
}

TEST(DistributedBuild, RanksWithoutChunksTakePart) {
  // Two voxels far apart: two chunks for seven ranks.
  const std::vector<Voxel> voxels = {{0, 0, 0}, {63, 63, 63}};
  const Dag reference = testing::buildFromVoxels(6, voxels);
  BuildOptions o;
  o.chunkLevels = 3;
  expectOneScene(onRanks(7, voxelSource(6, voxels), o), reference);
}

TEST(DistributedBuild, EveryRankGetsTheSameError) {
  // An empty scene.
  const std::vector<Voxel> none;
  for (const auto& r : onRanks(3, voxelSource(6, none), {})) {
    ASSERT_FALSE(r.isOk());
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidInput);
    EXPECT_THAT(r.status().message(), HasSubstr("the scene is empty"));
  }
  // A bad option, found by every rank before any collective.
  BuildOptions bad;
  bad.chunkLevels = 2;
  for (const auto& r : onRanks(2, voxelSource(6, testing::boxesAndLattice(6, 1, 10)), bad))
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
}

// A source whose worker fails on the chunks of one rank only.
class FailingSource final : public VoxelSource {
 public:
  FailingSource(std::unique_ptr<VoxelSource> inner, uint64_t badChunk)
      : inner_(std::move(inner)), bad_(badChunk) {}
  int levels() const override { return inner_->levels(); }
  GridTransform transform() const override { return inner_->transform(); }
  Result<std::vector<uint64_t>> prepare(int c) override { return inner_->prepare(c); }
  std::unique_ptr<ChunkWorker> makeWorker() const override {
    struct Worker final : ChunkWorker {
      std::unique_ptr<ChunkWorker> inner;
      uint64_t bad;
      Status leaves(uint64_t chunk, std::vector<LeafEntry>& out) override {
        if (chunk == bad) return ioError("chunk " + std::to_string(chunk) + " cannot be read");
        return inner->leaves(chunk, out);
      }
    };
    auto w = std::make_unique<Worker>();
    w->inner = inner_->makeWorker();
    w->bad = bad_;
    return w;
  }

 private:
  std::unique_ptr<VoxelSource> inner_;
  uint64_t bad_;
};

TEST(DistributedBuild, ARankThatFailsFailsEveryRankWithItsReason) {
  // A full 64^3 cube in chunks of 8^3: 512 chunks, 128 per rank.
  std::vector<Voxel> cube;
  for (uint32_t z = 0; z < 64; ++z)
    for (uint32_t y = 0; y < 64; ++y)
      for (uint32_t x = 0; x < 64; ++x) cube.push_back({x, y, z});
  BuildOptions o;
  o.chunkLevels = 3;
  for (uint64_t limit : {uint64_t{0}, uint64_t{1}}) {
    o.memoryLimit = limit;
    const auto results = onRanks(
        4,
        [&] {
          return std::make_unique<FailingSource>(voxelSource(6, cube)(), 300);  // rank 2's
        },
        o);
    for (const auto& r : results) {
      ASSERT_FALSE(r.isOk());
      EXPECT_EQ(r.status().code(), StatusCode::kIoError);
      EXPECT_EQ(r.status().message(), "rank 2: chunk 300 cannot be read");
    }
  }
}

TEST(DistributedBuild, CancellingOneRankCancelsAll) {
  const std::vector<Voxel> voxels = testing::boxesAndLattice(7, 9, 3000);
  std::vector<std::optional<Result<BuildResult>>> out(3);
  testing::runOnRanks(3, [&](Communicator& comm) {
    std::unique_ptr<VoxelSource> source = voxelSource(7, voxels)();
    BuildOptions o;
    o.chunkLevels = 4;
    o.communicator = &comm;
    if (comm.rank() == 1) o.progress = [](const Progress& p) { return p.done < 5; };
    out[static_cast<size_t>(comm.rank())].emplace(buildDag(*source, o));
  });
  for (const auto& r : out) {
    ASSERT_FALSE(r->isOk());
    EXPECT_EQ(r->status().code(), StatusCode::kCancelled);
    EXPECT_THAT(r->status().message(), HasSubstr("rank 1: "));
  }
}

TEST(DistributedBuild, RanksAgreeOnTheSmallestChunkSize) {
  // With a memory limit, C depends on the thread count; ranks with different
  // counts must still build the same chunks.
  const std::vector<Voxel> voxels = testing::boxesAndLattice(9, 5, 4000);
  const Dag reference = testing::buildFromVoxels(9, voxels);
  std::vector<std::optional<Result<BuildResult>>> out(2);
  testing::runOnRanks(2, [&](Communicator& comm) {
    std::unique_ptr<VoxelSource> source = voxelSource(9, voxels)();
    BuildOptions o;
    o.memoryLimit = uint64_t{64} << 20;
    o.threads = comm.rank() == 0 ? 1 : 64;  // C = 9 on rank 0, 7 on rank 1
    o.communicator = &comm;
    out[static_cast<size_t>(comm.rank())].emplace(buildDag(*source, o));
  });
  ASSERT_TRUE(out[0]->isOk()) << out[0]->status().message();
  ASSERT_TRUE(out[1]->isOk());
  EXPECT_TRUE(testing::identicalDags(reference, (*out[0])->dag));
  EXPECT_EQ((*out[0])->stats.chunkLevels, (*out[1])->stats.chunkLevels);
  EXPECT_LT((*out[0])->stats.chunkLevels, 9);
}

}  // namespace
}  // namespace lsvdag
