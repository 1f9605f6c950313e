// Level tables that spill to disk: the same Dag as the in-RAM tables for any
// memory limit, spill files that never outlive the build, and clear errors
// for an unwritable directory or a full disk.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <functional>
#include <string>
#include <vector>

#include "core/spill_file.h"
#include "lsvdag/build.h"
#include "lsvdag/dag.h"
#include "lsvdag/mesh.h"
#include "support/run_app.h"
#include "support/test_support.h"

namespace lsvdag {
namespace {

using ::testing::HasSubstr;
using testing::Rng;
using testing::TempDir;
using testing::Voxel;

std::vector<std::string> spillFilesIn(const std::string& dir) {
  std::vector<std::string> out;
  for (const std::string& name : testing::listDir(dir)) {
    if (name.rfind("lsvdag-spill-", 0) == 0) out.push_back(name);
  }
  return out;
}

// Runs `fn` in a forked child and returns what it returned ("" when the
// child did not finish normally is reported as such).
std::string inChild(const std::function<std::string()>& fn) {
  int fds[2];
  if (pipe(fds) != 0) return "pipe failed";
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    const std::string s = fn();
    size_t done = 0;
    while (done < s.size()) {
      const ssize_t n = write(fds[1], s.data() + done, s.size() - done);
      if (n <= 0) break;
      done += static_cast<size_t>(n);
    }
    close(fds[1]);
    _exit(0);
  }
  close(fds[1]);
  std::string out;
  char buf[4096];
  ssize_t n;
  while ((n = read(fds[0], buf, sizeof buf)) > 0) out.append(buf, static_cast<size_t>(n));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return "child crashed: " + out;
  return out;
}

Result<BuildResult> buildVoxels(int levels, const std::vector<Voxel>& voxels,
                                const BuildOptions& o) {
  auto source = makeVoxelListSource(levels, voxels);
  if (!source) return source.status();
  return buildDag(**source, o);
}

// ---------------------------------------------------------------------------
// Spill files and the external sort.

// ---------------------------------------------------------------------------
// The same Dag whatever the limit.

TEST(SpillingBuild, VoxelScenesAreIdenticalToTheInMemoryBuild) {
  TempDir dir;
  for (int levels : {5, 6, 7, 8, 9}) {
    const std::vector<Voxel> voxels = testing::boxesAndLattice(
        levels, 100 + static_cast<uint64_t>(levels), levels >= 8 ? 6000 : 1500);
    BuildOptions base;
    base.threads = 1;
    const Dag reference = testing::buildFromVoxels(levels, voxels, base);
    ASSERT_TRUE(isCanonical(reference));
    for (int chunkLevels : {3, 4, levels - 1, levels}) {
      // Thousands of one-chunk runs would be slow and add nothing.
      if ((chunkLevels == 3 && levels > 6) || (chunkLevels == 4 && levels > 7)) continue;
      for (uint64_t limit : {uint64_t{1}, uint64_t{1} << 16, uint64_t{1} << 40}) {
        SCOPED_TRACE("L=" + std::to_string(levels) + " C=" + std::to_string(chunkLevels) +
                     " limit=" + std::to_string(limit));
        BuildOptions options;
        options.chunkLevels = chunkLevels;
        options.threads = chunkLevels % 2 == 0 ? 2 : 1;
        options.memoryLimit = limit;
        options.tmpDir = dir.path();
        const BuildResult built = testing::buildResultFromVoxels(levels, voxels, options);
        EXPECT_TRUE(testing::identicalDags(reference, built.dag));
        if (limit == 1 && chunkLevels < levels) {
          EXPECT_GT(built.stats.spillRuns, 1u);
          EXPECT_GT(built.stats.spillBytes, 0u);
        }
        if (limit == uint64_t{1} << 40) {
          EXPECT_EQ(built.stats.spillRuns, 0u);
        }
        EXPECT_TRUE(spillFilesIn(dir.path()).empty());
      }
    }
  }
}

TEST(SpillingBuild, MeshesAreIdenticalToTheInMemoryBuild) {
  TempDir dir;
  const TriangleMesh mesh = testing::randomMesh(31, 60);
  const MeshFit fit = testing::cubeFit(0, 128);
  for (int levels : {5, 7, 9}) {
    BuildOptions base;
    base.threads = 1;
    const Dag reference = testing::buildFromMesh(mesh, levels, fit, base);
    ASSERT_GT(voxelCount(reference), 1000u);
    for (int chunkLevels : {3, 5, levels}) {
      if (chunkLevels == 3 && levels > 7) continue;
      // Under the sanitizers L = 9 is built once, spilling every chunk.
      if (testing::kSanitized && levels == 9 && chunkLevels == levels) continue;
      for (uint64_t limit : {uint64_t{1}, uint64_t{1} << 20}) {
        if (testing::kSanitized && levels == 9 && limit != 1) continue;
        SCOPED_TRACE("L=" + std::to_string(levels) + " C=" + std::to_string(chunkLevels) +
                     " limit=" + std::to_string(limit));
        BuildOptions options;
        options.chunkLevels = chunkLevels;
        options.threads = 2;
        options.memoryLimit = limit;
        options.tmpDir = dir.path();
        const BuildResult built = testing::buildResultFromMesh(mesh, levels, fit, options);
        EXPECT_TRUE(testing::identicalDags(reference, built.dag));
        if (limit == 1 && chunkLevels < levels) {
          EXPECT_GT(built.stats.spillRuns, 1u);
        }
      }
    }
  }
  EXPECT_TRUE(spillFilesIn(dir.path()).empty());
}

TEST(SpillingBuild, WithoutALimitNothingIsSpilled) {
  const BuildResult built = testing::buildResultFromVoxels(6, testing::boxesAndLattice(6, 3, 500));
  EXPECT_EQ(built.stats.spillRuns, 0u);
  EXPECT_EQ(built.stats.spillBytes, 0u);
}

// ---------------------------------------------------------------------------
// Spill files never outlive the build.

// Fails at one chunk, after the chunks before it were built.
class FailingSource : public VoxelSource {
 public:
  FailingSource(std::unique_ptr<VoxelSource> inner, size_t failAt)
      : inner_(std::move(inner)), failAt_(failAt) {}
  int levels() const override { return inner_->levels(); }
  GridTransform transform() const override { return inner_->transform(); }
  Result<std::vector<uint64_t>> prepare(int chunkLevels) override {
    auto chunks = inner_->prepare(chunkLevels);
    if (chunks.isOk() && failAt_ < chunks->size()) failChunk_ = (*chunks)[failAt_];
    return chunks;
  }
  std::unique_ptr<ChunkWorker> makeWorker() const override {
    return std::make_unique<Worker>(inner_->makeWorker(), failChunk_);
  }

 private:
  class Worker : public ChunkWorker {
   public:
    Worker(std::unique_ptr<ChunkWorker> inner, uint64_t failChunk)
        : inner_(std::move(inner)), failChunk_(failChunk) {}
    Status leaves(uint64_t chunk, std::vector<LeafEntry>& out) override {
      if (chunk == failChunk_) return invalidInput("chunk " + std::to_string(chunk) + " is bad");
      return inner_->leaves(chunk, out);
    }

   private:
    std::unique_ptr<ChunkWorker> inner_;
    uint64_t failChunk_;
  };
  std::unique_ptr<VoxelSource> inner_;
  size_t failAt_;
  uint64_t failChunk_ = UINT64_MAX;
};

TEST(SpillingBuild, SpillFilesAreRemovedAfterSuccess) {
  TempDir dir;
  size_t seen = 0;
  BuildOptions options;
  options.chunkLevels = 4;
  options.memoryLimit = 1;
  options.tmpDir = dir.path();
  options.progress = [&](const Progress&) {
    seen = std::max(seen, spillFilesIn(dir.path()).size());
    return true;
  };
  const BuildResult built =
      testing::buildResultFromVoxels(7, testing::boxesAndLattice(7, 9, 2000), options);
  EXPECT_GT(seen, 0u);  // they did exist during the build
  EXPECT_GT(built.stats.spillRuns, 1u);
  EXPECT_TRUE(spillFilesIn(dir.path()).empty());
}

TEST(SpillingBuild, SpillFilesAreRemovedAfterAFailure) {
  for (int threads : {1, 2}) {
    TempDir dir;
    auto inner = makeVoxelListSource(7, testing::boxesAndLattice(7, 9, 2000));
    ASSERT_TRUE(inner.isOk());
    FailingSource source(std::move(inner).value(), 40);
    size_t seen = 0;
    BuildOptions options;
    options.chunkLevels = 4;
    options.threads = threads;
    options.memoryLimit = 1;
    options.tmpDir = dir.path();
    options.progress = [&](const Progress&) {
      seen = std::max(seen, spillFilesIn(dir.path()).size());
      return true;
    };
    auto dag = buildDag(source, options);
    ASSERT_FALSE(dag.isOk());
    EXPECT_EQ(dag.status().code(), StatusCode::kInvalidInput);
    EXPECT_GT(seen, 0u);
    EXPECT_TRUE(spillFilesIn(dir.path()).empty());
  }
}

TEST(SpillingBuild, SpillFilesAreRemovedAfterCancellation) {
  for (int threads : {1, 2}) {
    TempDir dir;
    int calls = 0;
    size_t seen = 0;
    BuildOptions options;
    options.chunkLevels = 4;
    options.threads = threads;
    options.memoryLimit = 1;
    options.tmpDir = dir.path();
    options.progress = [&](const Progress&) {
      seen = std::max(seen, spillFilesIn(dir.path()).size());
      return ++calls < 30;
    };
    auto dag = buildVoxels(7, testing::boxesAndLattice(7, 9, 2000), options);
    ASSERT_FALSE(dag.isOk());
    EXPECT_EQ(dag.status().code(), StatusCode::kCancelled);
    EXPECT_GT(seen, 0u);
    EXPECT_TRUE(spillFilesIn(dir.path()).empty());
  }
}

TEST(SpillingBuild, TheMemoryLimitPicksTheChunkSize) {
  // Two workers' chunk buffers are 2 · 8 · 8^(C-2) bytes: 32 MiB at C = 9,
  // 4 MiB at C = 8; they must fit in an eighth of the limit.
  TempDir dir;
  const std::vector<Voxel> voxels = testing::boxesAndLattice(9, 5, 3000);
  BuildOptions plain;
  plain.threads = 2;
  const auto reference = buildVoxels(9, voxels, plain);
  ASSERT_TRUE(reference.isOk());
  for (const auto& [limit, expected] : std::vector<std::pair<uint64_t, int>>{{0, 9},
                                                                             {256ULL << 20, 9},
                                                                             {255ULL << 20, 8},
                                                                             {32ULL << 20, 8},
                                                                             {31ULL << 20, 7},
                                                                             {1, 6}}) {
    SCOPED_TRACE(limit);
    BuildOptions options = plain;
    options.memoryLimit = limit;
    options.tmpDir = dir.path();
    const auto built = buildVoxels(9, voxels, options);
    ASSERT_TRUE(built.isOk()) << built.status().message();
    EXPECT_EQ(built->stats.chunkLevels, expected);
    EXPECT_TRUE(testing::identicalDags(reference->dag, built->dag));
  }
  // An explicit chunk size is kept.
  BuildOptions options = plain;
  options.memoryLimit = 1;
  options.chunkLevels = 9;
  options.tmpDir = dir.path();
  const auto built = buildVoxels(9, voxels, options);
  ASSERT_TRUE(built.isOk());
  EXPECT_EQ(built->stats.chunkLevels, 9);
}

TEST(SpillingBuild, TheFinalMergeReportsProgressAndCanBeCancelled) {
  TempDir dir;
  std::vector<uint64_t> merged;
  BuildOptions options;
  options.chunkLevels = 5;
  options.memoryLimit = 1;
  options.tmpDir = dir.path();
  options.progress = [&](const Progress& p) {
    if (std::string(p.phase) == "merge") {
      EXPECT_EQ(p.total, 4u);  // heights 2..5
      merged.push_back(p.done);
    }
    return true;
  };
  ASSERT_TRUE(buildVoxels(7, testing::boxesAndLattice(7, 9, 2000), options).isOk());
  EXPECT_EQ(merged, (std::vector<uint64_t>{0, 1, 2, 3, 4}));

  size_t seen = 0;
  options.progress = [&](const Progress& p) {
    if (std::string(p.phase) != "merge") return true;
    seen = std::max(seen, spillFilesIn(dir.path()).size());
    return p.done < 2;
  };
  auto dag = buildVoxels(7, testing::boxesAndLattice(7, 9, 2000), options);
  ASSERT_FALSE(dag.isOk());
  EXPECT_EQ(dag.status().code(), StatusCode::kCancelled);
  EXPECT_THAT(dag.status().message(), HasSubstr("merging"));
  EXPECT_GT(seen, 0u);
  EXPECT_TRUE(spillFilesIn(dir.path()).empty());
}

// ---------------------------------------------------------------------------
// Errors.

TEST(SpillingBuild, AMissingTmpDirIsAnIoErrorNamingIt) {
  TempDir dir;
  const std::string missing = dir.file("no-such-dir");
  BuildOptions options;
  options.memoryLimit = 1;
  options.tmpDir = missing;
  auto dag = buildVoxels(6, testing::boxesAndLattice(6, 1, 100), options);
  ASSERT_FALSE(dag.isOk());
  EXPECT_EQ(dag.status().code(), StatusCode::kIoError);
  EXPECT_THAT(dag.status().message(), HasSubstr(missing));
  EXPECT_THAT(dag.status().message(), HasSubstr("No such file"));
  EXPECT_TRUE(testing::listDir(dir.path()).empty());
}

TEST(SpillingBuild, AReadOnlyTmpDirIsAnIoErrorNamingIt) {
  TempDir dir;
  const std::string ro = dir.file("read-only");
  ASSERT_EQ(mkdir(ro.c_str(), 0555), 0);
  ASSERT_EQ(chmod(dir.path().c_str(), 0755), 0);
  // Root ignores permissions: build as an unprivileged user in a child.
  const std::string got = inChild([&]() -> std::string {
    if (geteuid() == 0 && setuid(65534) != 0) return "setuid failed";
    BuildOptions options;
    options.memoryLimit = 1;
    options.tmpDir = ro;
    auto dag = buildVoxels(6, testing::boxesAndLattice(6, 1, 100), options);
    if (dag.isOk()) return "built";
    return std::string(statusCodeName(dag.status().code())) + "|" + dag.status().message();
  });
  EXPECT_THAT(got, HasSubstr(statusCodeName(StatusCode::kIoError)));
  EXPECT_THAT(got, HasSubstr(ro));
  EXPECT_THAT(got, HasSubstr("Permission denied"));
  EXPECT_TRUE(testing::listDir(ro).empty());
}

TEST(SpillingBuild, AFullDiskIsAnIoErrorAndLeavesNoSpillFiles) {
  TempDir dir;
  for (int threads : {1, 2}) {
    const std::string got = inChild([&]() -> std::string {
      signal(SIGXFSZ, SIG_IGN);
      rlimit limit{};
      limit.rlim_cur = limit.rlim_max = 2000;
      if (setrlimit(RLIMIT_FSIZE, &limit) != 0) return "setrlimit failed";
      BuildOptions options;
      options.chunkLevels = 5;
      options.threads = threads;
      options.memoryLimit = 1 << 20;
      options.tmpDir = dir.path();
      auto dag = buildVoxels(8, testing::boxesAndLattice(8, 4, 30000), options);
      if (dag.isOk()) return "built";
      return std::string(statusCodeName(dag.status().code())) + "|" + dag.status().message();
    });
    EXPECT_THAT(got, HasSubstr(statusCodeName(StatusCode::kIoError)));
    EXPECT_THAT(got, HasSubstr(dir.path() + "/lsvdag-spill-"));
    EXPECT_THAT(got, HasSubstr("File too large"));
    EXPECT_TRUE(spillFilesIn(dir.path()).empty());
  }
}

}  // namespace
}  // namespace lsvdag
