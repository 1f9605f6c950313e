// Merges up to a transform (LossyTransforms): exact error, budgets, fewer
// bytes in the symmetric encodings, determinism, options.
#include <array>

#include "lsvdag/diff.h"
#include "lsvdag/encoding.h"
#include "lsvdag/lossy.h"
#include "scenes.h"
#include "support/test_support.h"

namespace lsvdag::testing {
namespace {

LossyResult compress(const Dag& dag, const LossyOptions& options) {
  auto result = compressLossy(dag, options);
  EXPECT_TRUE(result.isOk()) << result.status().message();
  return result.isOk() ? std::move(result).value() : LossyResult{};
}

// One lopsided noisy surface, copied into each octant of the scene turned by
// a different axis permutation and reflections, each copy with noise of its
// own: subtrees equal up to a symmetry, but seldom as they are.
std::vector<Voxel> turnedCopies(int levels, uint64_t seed) {
  Rng rng(seed);
  const uint32_t s = 1u << (levels - 1);
  const double side = s;
  // (permutation of the source axes, reflected axes) per octant.
  const std::array<std::array<int, 4>, 8> turns = {{{0, 1, 2, 0},
                                                    {0, 1, 2, 1},
                                                    {1, 0, 2, 0},
                                                    {0, 2, 1, 6},
                                                    {2, 1, 0, 3},
                                                    {1, 2, 0, 5},
                                                    {2, 0, 1, 7},
                                                    {0, 1, 2, 4}}};
  std::vector<Voxel> voxels;
  for (uint32_t x = 0; x < s; ++x) {
    for (uint32_t y = 0; y < s; ++y) {
      const double f =
          side * (0.3 + 0.15 * std::sin(0.31 * x + 0.05 * y) * std::cos(0.19 * y) + 0.1 * x / side);
      for (uint32_t z = 0; z < s; ++z) {
        if (std::fabs(z + 0.5 - f) >= 1.2) continue;
        const uint32_t p[3] = {x, y, z};
        for (int o = 0; o < 8; ++o) {
          if (rng.uniform(0, 1) < 0.04) continue;
          const auto& t = turns[static_cast<size_t>(o)];
          Voxel v;
          for (int a = 0; a < 3; ++a) {
            const uint32_t c = p[t[static_cast<size_t>(a)]];
            v[static_cast<size_t>(a)] = ((t[3] >> a & 1) ? s - 1 - c : c) + ((o >> a & 1) ? s : 0);
          }
          voxels.push_back(v);
        }
      }
    }
  }
  return voxels;
}

uint64_t symmetricBytes(const Dag& dag) {
  return encodedBytes(dag, NodeEncoding::kSymmetric).value();
}

TEST(TransformMerges, TheErrorIsExactAndTheBudgetHolds) {
  for (int levels : {5, 7}) {
    const Dag dag = buildFromVoxels(levels, turnedCopies(levels, 70 + levels));
    for (LossyTransforms t : {LossyTransforms::kAll, LossyTransforms::kReflections}) {
      SCOPED_TRACE("L=" + std::to_string(levels) +
                   (t == LossyTransforms::kAll ? " all" : " reflections"));
      LossyOptions o;
      o.transforms = t;
      o.minGain = 1.0;
      const LossyResult free = compress(dag, o);
      expectExactError(dag, free, false);
      if (levels == 7) {
        EXPECT_GT(free.stats.merges, 0u);
      }
      o.maxError = 0.02;
      const LossyResult budget = compress(dag, o);
      const uint64_t brute = expectExactError(dag, budget, false);
      EXPECT_LE(budget.stats.error(), 0.02);
      if (levels == 7) {
        EXPECT_GT(brute, 0u);
      }
    }
  }
}

TEST(TransformMerges, FewerSymmetricBytesAtTheSameBudget) {
  // A sphere's surface holds each of its pieces in many turns.
  const Dag dag = buildFromVoxels(7, noisyShell(7, 6, 0.05));
  for (double budget : {0.005, 0.01, 0.02}) {
    SCOPED_TRACE(budget);
    LossyOptions o;
    o.maxError = budget;
    o.transforms = LossyTransforms::kNone;
    const LossyResult none = compress(dag, o);
    o.transforms = LossyTransforms::kAll;
    const LossyResult all = compress(dag, o);
    EXPECT_LE(none.stats.error(), budget);
    EXPECT_LE(all.stats.error(), budget);
    EXPECT_LT(symmetricBytes(all.dag), symmetricBytes(none.dag));
    EXPECT_LT(symmetricBytes(all.dag), symmetricBytes(dag));
  }
}

TEST(TransformMerges, ByteBudgetInTheSymmetricEncodingFitsWithinOnePercent) {
  const Dag dag = buildFromVoxels(7, noisyShell(7, 6, 0.05));
  const uint64_t full = symmetricBytes(dag);
  for (uint64_t budget : {full * 97 / 100, full * 94 / 100}) {
    LossyOptions o;
    o.transforms = LossyTransforms::kAll;
    o.maxBytes = budget;
    o.bytesEncoding = NodeEncoding::kSymmetric;
    const LossyResult r = compress(dag, o);
    const uint64_t bytes = symmetricBytes(r.dag);
    EXPECT_LE(bytes, budget);
    EXPECT_GE(bytes, budget * 99 / 100);
    expectExactError(dag, r, false);
  }
}

TEST(TransformMerges, SameOutputForAnyThreadCountAndWhenConsumed) {
  const Dag dag = buildFromVoxels(7, turnedCopies(7, 3));
  for (bool budget : {false, true}) {
    LossyOptions o;
    o.transforms = LossyTransforms::kAll;
    if (budget) o.maxError = 0.01;
    o.threads = 1;
    const LossyResult one = compress(dag, o);
    for (int threads : {2, 5}) {
      o.threads = threads;
      EXPECT_TRUE(identicalDags(compress(dag, o).dag, one.dag)) << threads;
    }
    Dag copy = dag;
    auto consumed = compressLossy(std::move(copy), o);
    ASSERT_TRUE(consumed.isOk());
    EXPECT_TRUE(identicalDags(consumed->dag, one.dag));
    EXPECT_EQ(consumed->stats.voxelsChanged, one.stats.voxelsChanged);
    EXPECT_TRUE(copy.empty());
  }
}

TEST(TransformMerges, BadOptionsAreErrors) {
  const Dag dag = buildFromVoxels(5, turnedCopies(5, 1));
  LossyOptions o;
  o.method = LossyMethod::kPaper;
  o.transforms = LossyTransforms::kAll;
  expectInvalidOptions(dag, o, "transforms with the paper's method");
  o = {};
  o.transforms = static_cast<LossyTransforms>(9);
  expectInvalidOptions(dag, o, "unknown transforms");
}

TEST(TransformMerges, ProgressCanCancel) {
  const Dag dag = buildFromVoxels(6, turnedCopies(6, 8));
  LossyOptions o;
  o.transforms = LossyTransforms::kAll;
  expectCancelsAtTheSecondCall(dag, o);
}

}  // namespace
}  // namespace lsvdag::testing
