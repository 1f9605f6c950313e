// The whole lossy pass on small scenes: exact error, the error budget,
// where changes may happen, determinism, options and cancellation.
#include <cmath>
#include <set>

#include "lsvdag/diff.h"
#include "lsvdag/encoding.h"
#include "lsvdag/lossy.h"
#include "scenes.h"
#include "support/test_support.h"

namespace lsvdag::testing {
namespace {

// These tests are the paper's method's (kPaper); rate_distortion_test.cpp
// has the default method's.
LossyOptions paperOptions() {
  LossyOptions o;
  o.method = LossyMethod::kPaper;
  return o;
}

LossyResult compress(const Dag& dag, const LossyOptions& options = paperOptions()) {
  auto result = compressLossy(dag, options);
  EXPECT_TRUE(result.isOk()) << result.status().message();
  return result.isOk() ? std::move(result).value() : LossyResult{};
}

TEST(LossyPass, ExactErrorEqualsABruteForceDiff) {
  for (int levels : {3, 4, 5, 6, 7}) {
    for (double p : {0.5, 1.0, 3.0}) {
      const Dag dag = buildFromVoxels(levels, noisyShell(levels, 100 + levels));
      LossyOptions o = paperOptions();
      o.diffFactor = p;
      SCOPED_TRACE("L=" + std::to_string(levels) + " p=" + std::to_string(p));
      const LossyResult r = compress(dag, o);
      // The per-height sums of ERC × distance account for every changed voxel.
      const uint64_t brute = expectExactError(dag, r, true);
      // diffVoxels agrees with the same count.
      auto diff = diffVoxels(dag, r.dag);
      ASSERT_TRUE(diff.isOk());
      EXPECT_EQ(diff.value().differing, brute);
      if (levels >= 6 && p >= 1.0) {
        EXPECT_GT(r.stats.merges, 0u);
        EXPECT_LT(r.dag.totalNodes(), dag.totalNodes());
        EXPECT_GT(brute, 0u);
      }
    }
  }
}

TEST(LossyPass, ChangesStayInsideBricksOfTheInput) {
  for (uint64_t seed : {1, 2, 3}) {
    const Dag dag = buildFromVoxels(7, noisyShell(7, seed, 0.3));
    LossyOptions o = paperOptions();
    o.diffFactor = 4.0;  // aggressive: many changes
    o.maxRefCount = 3;
    const LossyResult r = compress(dag, o);
    const VoxelSet before = voxelSet(dag), after = voxelSet(r.dag);
    std::set<Voxel> bricks;
    for (const Voxel& v : before) bricks.insert({v[0] / 2, v[1] / 2, v[2] / 2});
    uint64_t changed = 0;
    for (const VoxelSet* s : {&before, &after}) {
      const VoxelSet& other = s == &before ? after : before;
      for (const Voxel& v : *s) {
        if (other.count(v)) continue;
        ++changed;
        EXPECT_TRUE(bricks.count({v[0] / 2, v[1] / 2, v[2] / 2}))
            << "voxel " << v[0] << "," << v[1] << "," << v[2] << " is in a new 2^3 brick";
      }
    }
    EXPECT_GT(changed, 100u);
    // And no brick disappears either: the set of occupied bricks is the same.
    std::set<Voxel> bricksAfter;
    for (const Voxel& v : after) bricksAfter.insert({v[0] / 2, v[1] / 2, v[2] / 2});
    EXPECT_EQ(bricks, bricksAfter);
  }
}

TEST(LossyPass, SameOutputForAnyThreadCount) {
  const Dag dag = buildFromVoxels(7, noisyShell(7, 42));
  LossyOptions o = paperOptions();
  o.diffFactor = 2.0;
  o.threads = 1;
  const LossyResult one = compress(dag, o);
  for (int t : {2, 3, 8}) {
    o.threads = t;
    const LossyResult many = compress(dag, o);
    EXPECT_TRUE(identicalDags(one.dag, many.dag)) << t << " threads";
    EXPECT_EQ(one.stats.voxelsChanged, many.stats.voxelsChanged);
  }
  EXPECT_GT(one.stats.merges, 0u);
}

TEST(LossyPass, SameOutputForAnyBatchSize) {
  // A memory limit sets how many candidates are compared and clustered at a
  // time; islands never span batches, and merges keep their order (which the
  // error budget's ties follow), so the result is the same.
  const Dag dag = buildFromVoxels(7, holeySlabs(7, 43));
  for (double budget : {-1.0, 0.002}) {
    LossyOptions o = paperOptions();
    o.diffFactor = 4.0;
    o.maxError = budget;
    const LossyResult whole = compress(dag, o);
    ASSERT_GT(whole.stats.heights.size(), 2u);
    // Several times the smallest batch (64 candidates) at height 3, in
    // islands larger than it.
    EXPECT_GT(whole.stats.heights[1].candidates, 4 * 64u);
    EXPECT_GT(whole.stats.heights[1].largestIsland, 64u);
    for (uint64_t limit : {uint64_t{1}, uint64_t{200} << 10}) {
      o.memoryLimit = limit;
      for (int t : {1, 2}) {
        o.threads = t;
        const LossyResult batched = compress(dag, o);
        EXPECT_TRUE(identicalDags(whole.dag, batched.dag)) << limit << " bytes, " << t;
        ASSERT_EQ(batched.stats.heights.size(), whole.stats.heights.size());
        for (size_t i = 0; i < whole.stats.heights.size(); ++i)
          expectSameCounts(whole.stats.heights[i], batched.stats.heights[i]);
        EXPECT_EQ(batched.stats.voxelsChanged, whole.stats.voxelsChanged);
      }
    }
    EXPECT_GT(whole.stats.merges, 0u);
  }
}

TEST(LossyPass, ConsumingTheInputGivesTheSameResult) {
  // compressLossy(Dag&&) frees the input while it builds the result; the
  // result and report are those of the const overload.
  const Dag dag = buildFromVoxels(7, noisyShell(7, 51));
  for (double budget : {-1.0, 0.003}) {
    LossyOptions o = paperOptions();
    o.diffFactor = 2.0;
    o.maxError = budget;
    const LossyResult kept = compress(dag, o);
    Dag input = dag;
    auto consumed = compressLossy(std::move(input), o);
    ASSERT_TRUE(consumed.isOk()) << consumed.status().message();
    EXPECT_TRUE(input.empty());
    EXPECT_TRUE(identicalDags(consumed->dag, kept.dag));
    EXPECT_EQ(consumed->stats.voxelsChanged, kept.stats.voxelsChanged);
    EXPECT_EQ(consumed->stats.voxelsChanged,
              bruteForceDifference(voxelSet(dag), voxelSet(consumed->dag)));
    EXPECT_EQ(consumed->stats.merges, kept.stats.merges);
    ASSERT_EQ(consumed->stats.heights.size(), kept.stats.heights.size());
    for (size_t i = 0; i < kept.stats.heights.size(); ++i) {
      const LossyHeightStats &a = kept.stats.heights[i], &b = consumed->stats.heights[i];
      EXPECT_EQ(a.nodesAfter, b.nodesAfter);
      EXPECT_EQ(a.paperBytesBefore, b.paperBytesBefore);
      EXPECT_EQ(a.paperBytesAfter, b.paperBytesAfter);
    }
    EXPECT_GT(kept.stats.merges, 0u);
  }
  // A pass that fails leaves the input as it was.
  LossyOptions cancel = paperOptions();
  cancel.progress = [](const Progress&) { return false; };
  Dag input = dag;
  EXPECT_EQ(compressLossy(std::move(input), cancel).status().code(), StatusCode::kCancelled);
  EXPECT_TRUE(identicalDags(input, dag));
  LossyOptions bad = paperOptions();
  bad.inflation = -1;
  EXPECT_EQ(compressLossy(std::move(input), bad).status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(identicalDags(input, dag));
}

TEST(LossyPass, BudgetIsNeverPassed) {
  const Dag dag = buildFromVoxels(7, noisyShell(7, 9));
  LossyOptions o = paperOptions();
  o.diffFactor = 2.0;
  o.maxRefCount = 2;
  const LossyResult all = compress(dag, o);
  const double full = all.stats.error();
  ASSERT_GT(full, 0.0);
  uint64_t lastBytes = dagSizes(dag).paperBytes;
  uint64_t lastChanged = 0;
  for (double fraction : {0.0, 0.1, 0.25, 0.5, 0.75, 1.0}) {
    o.maxError = full * fraction;
    const LossyResult r = compress(dag, o);
    const uint64_t brute = bruteForceDifference(voxelSet(dag), voxelSet(r.dag));
    EXPECT_EQ(r.stats.voxelsChanged, brute);
    EXPECT_LE(r.stats.error(), o.maxError) << "budget " << o.maxError;
    EXPECT_GE(r.stats.voxelsChanged, lastChanged) << "a larger budget changes more";
    const uint64_t bytes = dagSizes(r.dag).paperBytes;
    if (fraction == 0.0) {
      EXPECT_TRUE(identicalDags(r.dag, dag)) << "a zero budget changes nothing";
    }
    if (fraction >= 0.25) {
      EXPECT_LT(bytes, dagSizes(dag).paperBytes);
    }
    lastBytes = bytes;
    lastChanged = r.stats.voxelsChanged;
  }
  // A budget at the full pass's error admits every merge: the same result.
  o.maxError = 1.0;
  EXPECT_TRUE(identicalDags(compress(dag, o).dag, all.dag));
  (void)lastBytes;
}

TEST(LossyPass, BudgetKeepsTheBestMergesFirst) {
  // At half the error of the full pass the budget should keep well over half
  // of the full pass's saving: the best merges (bytes per voxel) come first.
  const Dag dag = buildFromVoxels(7, noisyShell(7, 77));
  LossyOptions o = paperOptions();
  o.diffFactor = 2.0;
  const LossyResult all = compress(dag, o);
  o.maxError = all.stats.error() / 2;
  const LossyResult half = compress(dag, o);
  const double input = static_cast<double>(dagSizes(dag).paperBytes);
  const double savedAll = input - static_cast<double>(dagSizes(all.dag).paperBytes);
  const double savedHalf = input - static_cast<double>(dagSizes(half.dag).paperBytes);
  EXPECT_GT(savedHalf, 0.5 * savedAll);
  EXPECT_LE(half.stats.error(), o.maxError);
}

TEST(LossyPass, StrictReplacesOnlyMembersWithinTheThreshold) {
  const Dag dag = buildFromVoxels(7, noisyShell(7, 5, 0.3));
  LossyOptions o = paperOptions();
  o.diffFactor = 3.0;
  o.strict = true;
  const LossyResult strict = compress(dag, o);
  for (const LossyHeightStats& h : strict.stats.heights) {
    // With R = 1 each member appears once and differs by at most m voxels.
    EXPECT_LE(h.voxelsChanged, h.replaced * similarityThreshold(h.height, *o.diffFactor))
        << "height " << h.height;
  }
  o.strict = false;
  const LossyResult loose = compress(dag, o);
  EXPECT_LE(strict.stats.merges, loose.stats.merges);
  EXPECT_EQ(strict.stats.voxelsChanged, bruteForceDifference(voxelSet(dag), voxelSet(strict.dag)));
}

TEST(LossyPass, MaxRefCountWidensTheCandidates) {
  const Dag dag = buildFromVoxels(7, noisyShell(7, 12));
  LossyOptions o = paperOptions();
  const LossyResult r1 = compress(dag, o);
  o.maxRefCount = 1000000;
  const LossyResult rAll = compress(dag, o);
  EXPECT_GE(rAll.stats.heights[0].candidates, r1.stats.heights[0].candidates);
  EXPECT_EQ(rAll.stats.heights[0].candidates, dag.nodeCount(2));
}

TEST(LossyPass, ReportCountsAreConsistent) {
  const Dag dag = buildFromVoxels(7, noisyShell(7, 21));
  const LossyResult r = compress(dag);
  ASSERT_EQ(r.stats.heights.size(), 5u);  // heights 2..6
  for (size_t i = 0; i < r.stats.heights.size(); ++i) {
    const LossyHeightStats& h = r.stats.heights[i];
    EXPECT_EQ(h.height, static_cast<int>(i) + 2);
    EXPECT_EQ(h.nodes, dag.nodeCount(h.height));
    EXPECT_EQ(h.nodesAfter, r.dag.nodeCount(h.height));
    EXPECT_LE(h.candidates, h.nodes);
    EXPECT_LE(h.clusters, h.islands * h.largestIsland);
    EXPECT_LE(h.replaced + h.clusters, h.candidates);
    if (h.islands > 0) {
      EXPECT_GE(h.largestIsland, 2u);
    }
    EXPECT_GE(h.similaritySeconds, 0.0);
  }
  uint64_t before = 0, after = 0;
  for (const LossyHeightStats& h : r.stats.heights) {
    before += h.paperBytesBefore;
    after += h.paperBytesAfter;
  }
  // The root's bytes are outside the per-height shares.
  const uint64_t rootBytes = 4 * (1 + r.dag.level(7).children.size());
  EXPECT_EQ(after + rootBytes, dagSizes(r.dag).paperBytes);
  EXPECT_EQ(before + 4 * (1 + dag.level(7).children.size()), dagSizes(dag).paperBytes);
}

TEST(LossyPass, LosslessInputsWithoutSimilarSubtreesAreUnchanged) {
  // One voxel: nothing to merge.
  const Dag one = buildFromVoxels(5, {{3, 4, 5}});
  const LossyResult r = compress(one);
  EXPECT_TRUE(identicalDags(r.dag, one));
  EXPECT_EQ(r.stats.voxelsChanged, 0u);
  // Empty scenes pass through.
  Dag empty;
  empty.levels = 6;
  empty.interior.resize(4);
  const LossyResult e = compress(empty);
  EXPECT_TRUE(e.dag.empty());
  EXPECT_EQ(e.stats.error(), 0.0);
}

TEST(LossyPass, BadOptionsAndInputsAreErrors) {
  const Dag dag = buildFromVoxels(5, noisyShell(5, 3));
  auto expectInvalid = [&](const LossyOptions& o, const char* what) {
    expectInvalidOptions(dag, o, what);
  };
  LossyOptions o = paperOptions();
  o.diffFactor = -1;
  expectInvalid(o, "negative p");
  o = paperOptions();
  o.diffFactor = std::nan("");
  expectInvalid(o, "NaN p");
  o = paperOptions();
  o.inflation = 1.0;
  expectInvalid(o, "inflation 1");
  o = paperOptions();
  o.maxRefCount = 0;
  expectInvalid(o, "R = 0");
  o = paperOptions();
  o.maxError = INFINITY;
  expectInvalid(o, "infinite budget");
  // A Dag that is not canonical.
  Dag twice = dag;
  twice.leaves.push_back(twice.leaves[0]);  // unreachable duplicate
  auto r = compressLossy(twice, {});
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
}

TEST(LossyPass, ProgressCanCancel) {
  const Dag dag = buildFromVoxels(6, noisyShell(6, 8));
  expectCancelsAtTheSecondCall(dag, paperOptions());
}

TEST(LossyPass, Thresholds) {
  EXPECT_EQ(similarityThreshold(2, 1.0), 1u);
  EXPECT_EQ(similarityThreshold(2, 9.0), 1u);
  EXPECT_EQ(similarityThreshold(3, 1.0), 9u);
  EXPECT_EQ(similarityThreshold(5, 1.0), 25u);
  EXPECT_EQ(similarityThreshold(4, 0.5), 8u);
  EXPECT_EQ(similarityThreshold(3, 0.5), 5u);  // 4.5 rounds away from zero
  EXPECT_EQ(similarityThreshold(3, 0.0), 0u);
}

}  // namespace
}  // namespace lsvdag::testing
