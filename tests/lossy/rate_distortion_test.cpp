// The rate-distortion method (the default) on small scenes: exact error,
// where changes may happen, the gain, both budgets, determinism, options.
#include <set>

#include "lsvdag/diff.h"
#include "lsvdag/encoding.h"
#include "lsvdag/lossy.h"
#include "scenes.h"
#include "support/test_support.h"

namespace lsvdag::testing {
namespace {

LossyResult compress(const Dag& dag, const LossyOptions& options = {}) {
  auto result = compressLossy(dag, options);
  EXPECT_TRUE(result.isOk()) << result.status().message();
  return result.isOk() ? std::move(result).value() : LossyResult{};
}

// Changed voxels whose cell of 2^shift voxels per side held no voxel of the input.
uint64_t changedInNewCells(const VoxelSet& before, const VoxelSet& after, int shift) {
  std::set<Voxel> cells;
  for (const Voxel& v : before) cells.insert({v[0] >> shift, v[1] >> shift, v[2] >> shift});
  uint64_t outside = 0;
  for (const Voxel& v : after) {
    if (!before.count(v) && !cells.count({v[0] >> shift, v[1] >> shift, v[2] >> shift})) ++outside;
  }
  return outside;
}

TEST(RateDistortion, IsTheDefaultAndItsErrorIsExact) {
  EXPECT_EQ(LossyOptions{}.method, LossyMethod::kRateDistortion);
  EXPECT_EQ(effectiveDiffFactor(LossyOptions{}), 2.0);
  EXPECT_EQ(effectiveMaxRefCount(LossyOptions{}), 16u);
  for (int levels : {3, 5, 6, 7}) {
    for (int loose : {0, 1, 2}) {
      const Dag dag = buildFromVoxels(levels, noisyShell(levels, 300 + levels));
      LossyOptions o;
      o.looseTopology = loose;
      o.minGain = 1.0;
      SCOPED_TRACE("L=" + std::to_string(levels) + " loose " + std::to_string(loose));
      const LossyResult r = compress(dag, o);
      // The per-height sums of ERC × distance bound the changed voxels.
      const uint64_t brute = expectExactError(dag, r, false);
      EXPECT_EQ(r.stats.gain, 1.0);
      EXPECT_EQ(r.stats.selections, 1u);
      if (levels >= 6) {
        EXPECT_GT(r.stats.merges, 0u);
        EXPECT_LT(paperToolBytes(r.dag), paperToolBytes(dag));
        EXPECT_GT(brute, 0u);
      }
    }
  }
}

TEST(RateDistortion, WithOneOccurrencePerMemberTheBoundIsTheError) {
  const Dag dag = buildFromVoxels(7, noisyShell(7, 41));
  LossyOptions o;
  o.maxRefCount = 1;
  o.minGain = 1.0;
  const LossyResult r = compress(dag, o);
  uint64_t bound = 0;
  for (const LossyHeightStats& h : r.stats.heights) bound += h.voxelsChanged;
  EXPECT_GT(r.stats.merges, 0u);
  EXPECT_EQ(bound, r.stats.voxelsChanged);
}

TEST(RateDistortion, ChangesStayInsideWhatTheTopologyFreedomAllows) {
  for (uint64_t seed : {1, 2}) {
    const Dag dag = buildFromVoxels(7, noisyShell(7, seed, 0.3));
    const VoxelSet before = voxelSet(dag);
    for (int loose : {0, 1, 2}) {
      LossyOptions o;
      o.looseTopology = loose;
      o.diffFactor = 4.0;  // aggressive: many changes
      o.minGain = 0.5;
      const LossyResult r = compress(dag, o);
      const VoxelSet after = voxelSet(r.dag);
      EXPECT_GT(bruteForceDifference(before, after), 100u) << loose;
      // 0: inside the input's 2³ blocks; 1: its 4³ leaves; 2: its 8³ nodes.
      EXPECT_EQ(changedInNewCells(before, after, 1 + loose), 0u) << "loose " << loose;
      if (loose == 0) {
        // And no block empties either.
        std::set<Voxel> blocks, blocksAfter;
        for (const Voxel& v : before) blocks.insert({v[0] / 2, v[1] / 2, v[2] / 2});
        for (const Voxel& v : after) blocksAfter.insert({v[0] / 2, v[1] / 2, v[2] / 2});
        EXPECT_EQ(blocks, blocksAfter);
      }
    }
  }
}

TEST(RateDistortion, ALargerGainTakesFewerMerges) {
  const Dag dag = buildFromVoxels(7, noisyShell(7, 9));
  uint64_t lastError = UINT64_MAX, lastBytes = 0;
  for (double gain : {0.5, 1.0, 2.0, 4.0, 1e9}) {
    LossyOptions o;
    o.minGain = gain;
    const LossyResult r = compress(dag, o);
    EXPECT_LE(r.stats.voxelsChanged, lastError) << gain;
    EXPECT_GE(paperToolBytes(r.dag), lastBytes) << gain;
    lastError = r.stats.voxelsChanged;
    lastBytes = paperToolBytes(r.dag);
  }
  EXPECT_EQ(lastError, 0u);  // no merge saves a billion bytes per voxel
  EXPECT_EQ(lastBytes, paperToolBytes(dag));
}

TEST(RateDistortion, SmallerThanThePapersMethodAtItsError) {
  for (uint64_t seed : {5, 6}) {
    const Dag dag = buildFromVoxels(7, noisyShell(7, seed));
    LossyOptions paper;
    paper.method = LossyMethod::kPaper;
    const LossyResult p = compress(dag, paper);
    ASSERT_GT(p.stats.voxelsChanged, 0u);
    LossyOptions o;
    o.maxError = p.stats.error();
    const LossyResult r = compress(dag, o);
    EXPECT_LE(r.stats.voxelsChanged, p.stats.voxelsChanged);
    EXPECT_LT(paperToolBytes(r.dag), paperToolBytes(p.dag)) << "seed " << seed;
  }
}

TEST(RateDistortion, ErrorBudgetIsNeverPassedAndMostlyUsed) {
  const Dag dag = buildFromVoxels(7, noisyShell(7, 17));
  const uint64_t voxels = voxelCount(dag);
  uint64_t lastBytes = UINT64_MAX;
  for (double budget : {0.0, 0.002, 0.005, 0.01, 0.02}) {
    LossyOptions o;
    o.maxError = budget;
    const LossyResult r = compress(dag, o);
    auto diff = diffVoxels(dag, r.dag);
    ASSERT_TRUE(diff.isOk());
    EXPECT_EQ(diff->differing, r.stats.voxelsChanged);
    EXPECT_LE(r.stats.error(), budget);
    EXPECT_LE(paperToolBytes(r.dag), lastBytes) << budget;
    lastBytes = paperToolBytes(r.dag);
    if (budget == 0) {
      EXPECT_TRUE(identicalDags(r.dag, dag));
    } else {
      // Within 5 % of the budget: the search and the tie budget use it.
      EXPECT_GE(static_cast<double>(r.stats.voxelsChanged),
                0.95 * budget * static_cast<double>(voxels))
          << budget;
      EXPECT_GT(r.stats.selections, 1u);
    }
  }
}

TEST(RateDistortion, AnErrorBudgetBeyondThePoolWidensIt) {
  const Dag dag = buildFromVoxels(7, noisyShell(7, 23, 0.3));
  LossyOptions all;
  all.minGain = 1e-12;  // every merge the default pool allows
  const LossyResult pool = compress(dag, all);
  LossyOptions o;
  o.maxError = 0.5;
  const LossyResult wide = compress(dag, o);
  EXPECT_LE(wide.stats.error(), 0.5);
  EXPECT_GT(wide.stats.voxelsChanged, pool.stats.voxelsChanged);
  EXPECT_LT(paperToolBytes(wide.dag), paperToolBytes(pool.dag));
  // With p given, the pool stays as asked.
  o.diffFactor = 2.0;
  const LossyResult fixed = compress(dag, o);
  EXPECT_TRUE(identicalDags(fixed.dag, pool.dag));
}

TEST(RateDistortion, ByteBudgetFitsWithinOnePercent) {
  const Dag dag = buildFromVoxels(7, noisyShell(7, 31));
  for (NodeEncoding e : {NodeEncoding::kSvdag, NodeEncoding::kCompact}) {
    const uint64_t full = encodedBytes(dag, e).value();
    for (uint64_t budget : {full * 98 / 100, full * 95 / 100}) {
      LossyOptions o;
      o.maxBytes = budget;
      o.bytesEncoding = e;
      const LossyResult r = compress(dag, o);
      const uint64_t bytes = encodedBytes(r.dag, e).value();
      EXPECT_LE(bytes, budget) << encodingName(e);
      EXPECT_GE(bytes, budget * 99 / 100) << encodingName(e);
      auto diff = diffVoxels(dag, r.dag);
      ASSERT_TRUE(diff.isOk());
      EXPECT_EQ(diff->differing, r.stats.voxelsChanged);
    }
    // A budget the scene already fits: nothing changes.
    LossyOptions o;
    o.maxBytes = full;
    o.bytesEncoding = e;
    EXPECT_TRUE(identicalDags(compress(dag, o).dag, dag));
    // One no merge reaches: kOutOfRange, naming what every merge leaves.
    o.maxBytes = 64;
    auto r = compressLossy(dag, o);
    ASSERT_FALSE(r.isOk());
    EXPECT_EQ(r.status().code(), StatusCode::kOutOfRange);
    EXPECT_NE(r.status().message().find("cannot be reached"), std::string::npos);
  }
}

TEST(RateDistortion, SameOutputForAnyThreadCountAndMemoryLimit) {
  const Dag dag = buildFromVoxels(7, noisyShell(7, 12));
  for (bool budget : {false, true}) {
    LossyOptions o;
    if (budget) o.maxError = 0.01;
    o.threads = 1;
    const LossyResult one = compress(dag, o);
    for (int threads : {2, 3, 8}) {
      o.threads = threads;
      EXPECT_TRUE(identicalDags(compress(dag, o).dag, one.dag)) << threads;
    }
    // A budget search that finds the targets again for every try, not kept.
    o.memoryLimit = 1024;
    const LossyResult small = compress(dag, o);
    EXPECT_TRUE(identicalDags(small.dag, one.dag));
    EXPECT_EQ(small.stats.voxelsChanged, one.stats.voxelsChanged);
  }
}

// m(h) stops at 65,535 voxels (the lists hold distances in 16 bits), however
// large p is: two 128³ subtrees of one structure (slabs of the two parities of
// x + y + z, every 2³ block half full in both) merge when they differ in 49,152
// voxels and not in 131,072.
TEST(RateDistortion, TheReachIsCappedAt65535Voxels) {
  for (const uint32_t thickness : {3u, 8u}) {
    std::vector<Voxel> voxels;
    for (uint32_t x = 0; x < 128; ++x) {
      for (uint32_t y = 0; y < 128; ++y) {
        for (uint32_t z = 0; z < thickness; ++z) {
          voxels.push_back({x + ((x + y + z) % 2 == 0 ? 0u : 128u), y, z});
        }
      }
    }
    const Dag dag = buildFromVoxels(8, voxels);
    LossyOptions o;
    o.minGain = 1e-9;
    o.diffFactor = 1e6;
    const LossyResult r = compress(dag, o);
    expectExactError(dag, r, false);
    const LossyHeightStats& h7 = r.stats.heights[5];
    ASSERT_EQ(h7.height, 7);
    EXPECT_EQ(h7.replaced, thickness == 3 ? 1u : 0u) << thickness;
  }
}

TEST(RateDistortion, ConsumingTheInputGivesTheSameResult) {
  const Dag dag = buildFromVoxels(6, noisyShell(6, 4));
  const LossyResult kept = compress(dag);
  Dag copy = dag;
  auto consumed = compressLossy(std::move(copy), LossyOptions{});
  ASSERT_TRUE(consumed.isOk());
  EXPECT_TRUE(identicalDags(consumed->dag, kept.dag));
  EXPECT_TRUE(copy.empty());
}

TEST(RateDistortion, BadOptionsAreErrors) {
  const Dag dag = buildFromVoxels(5, noisyShell(5, 3));
  auto expectInvalid = [&](const LossyOptions& o, const char* what) {
    expectInvalidOptions(dag, o, what);
  };
  LossyOptions o;
  o.strict = true;
  expectInvalid(o, "strict");
  o = {};
  o.minGain = 0;
  expectInvalid(o, "gain 0");
  o = {};
  o.minGain = std::nan("");
  expectInvalid(o, "NaN gain");
  o = {};
  o.looseTopology = 3;
  expectInvalid(o, "loose 3");
  o = {};
  o.looseTopology = -1;
  expectInvalid(o, "loose -1");
  o = {};
  o.maxBytes = 1000;
  o.maxError = 0.01;
  expectInvalid(o, "two budgets");
  o = {};
  o.method = LossyMethod::kPaper;
  o.maxBytes = 1000;
  expectInvalid(o, "byte budget with the paper's method");
  o = {};
  o.method = static_cast<LossyMethod>(7);
  expectInvalid(o, "unknown method");
}

TEST(RateDistortion, ProgressCanCancel) {
  const Dag dag = buildFromVoxels(6, noisyShell(6, 8));
  for (bool budget : {false, true}) {
    LossyOptions o;
    if (budget) o.maxError = 0.01;
    SCOPED_TRACE(budget ? "with a budget" : "without a budget");
    expectCancelsAtTheSecondCall(dag, o);
  }
}

}  // namespace
}  // namespace lsvdag::testing
