// Small test scenes for the lossy pass, and a brute-force voxel difference.
#pragma once

#include <cmath>
#include <cstdint>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "lsvdag/lossy.h"
#include "support/test_support.h"

namespace lsvdag::testing {

using VoxelSet = std::set<Voxel>;

inline uint64_t bruteForceDifference(const VoxelSet& a, const VoxelSet& b) {
  uint64_t d = 0;
  for (const Voxel& v : a) d += b.count(v) ? 0 : 1;
  for (const Voxel& v : b) d += a.count(v) ? 0 : 1;
  return d;
}

// The counts of one height that do not depend on how the work was split
// (threads, batches, ranks).
inline void expectSameCounts(const LossyHeightStats& a, const LossyHeightStats& b) {
  EXPECT_EQ(a.edges, b.edges);
  EXPECT_EQ(a.islands, b.islands);
  EXPECT_EQ(a.largestIsland, b.largestIsland);
  EXPECT_EQ(a.clusters, b.clusters);
  EXPECT_EQ(a.replaced, b.replaced);
  EXPECT_EQ(a.voxelsChanged, b.voxelsChanged);
}

// A noisy shell: surface-like, so that many subtrees are rare and similar.
inline std::vector<Voxel> noisyShell(int levels, uint64_t seed, double noise = 0.15) {
  Rng rng(seed);
  const double side = static_cast<double>(1u << levels);
  const double c = side / 2, r = side * 0.38;
  std::vector<Voxel> voxels;
  for (uint32_t x = 0; x < (1u << levels); ++x) {
    for (uint32_t y = 0; y < (1u << levels); ++y) {
      for (uint32_t z = 0; z < (1u << levels); ++z) {
        const double d = std::sqrt((x + 0.5 - c) * (x + 0.5 - c) + (y + 0.5 - c) * (y + 0.5 - c) +
                                   (z + 0.5 - c) * (z + 0.5 - c));
        const double wobble = 1.0 + 0.6 * std::sin(0.21 * x) * std::cos(0.17 * y);
        if (std::fabs(d - r) < wobble && rng.uniform(0, 1) > noise) voxels.push_back({x, y, z});
      }
    }
  }
  return voxels;
}

// Block-aligned slabs, two voxels thick, whose row within each 16³ region
// depends on the region (five topologies), with sparse holes: many similar
// height-3 subtrees in a few topology groups.
inline std::vector<Voxel> holeySlabs(int levels, uint64_t seed) {
  Rng rng(seed);
  std::vector<Voxel> voxels;
  for (uint32_t x = 0; x < (1u << levels); ++x) {
    for (uint32_t y = 0; y < (1u << levels); ++y) {
      for (uint32_t z = 0; z < (1u << levels); ++z) {
        const uint32_t row = ((x >> 4) + 3 * (y >> 4) + 5 * (z >> 4)) % 5;
        if (((z & 15) >> 1) == row && rng.uniform(0, 1) > 0.01) voxels.push_back({x, y, z});
      }
    }
  }
  return voxels;
}

// The checks every lossy result passes: well formed, canonical, its exact
// error the brute-force count, and the per-height sums of ERC × distance
// equal to it (`boundIsExact`) or at least it. Returns the brute-force count.
inline uint64_t expectExactError(const Dag& dag, const LossyResult& r, bool boundIsExact) {
  EXPECT_TRUE(checkStructure(r.dag).isOk());
  EXPECT_TRUE(isCanonical(r.dag));
  const VoxelSet before = voxelSet(dag), after = voxelSet(r.dag);
  const uint64_t brute = bruteForceDifference(before, after);
  EXPECT_EQ(r.stats.voxels, before.size());
  EXPECT_EQ(r.stats.voxelsChanged, brute);
  uint64_t perHeight = 0, replaced = 0;
  for (const LossyHeightStats& h : r.stats.heights) {
    perHeight += h.voxelsChanged;
    replaced += h.replaced;
  }
  if (boundIsExact) {
    EXPECT_EQ(perHeight, brute);
  } else {
    EXPECT_GE(perHeight, brute);
  }
  EXPECT_EQ(replaced, r.stats.merges);
  return brute;
}

// compressLossy() refuses `o` with kInvalidArgument and a message.
inline void expectInvalidOptions(const Dag& dag, const LossyOptions& o, const char* what) {
  auto r = compressLossy(dag, o);
  ASSERT_FALSE(r.isOk()) << what;
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << what;
  EXPECT_FALSE(r.status().message().empty());
}

// With a progress callback that asks to stop at its second call, the pass
// stops there with kCancelled; every call reports the lossy phase in order.
inline void expectCancelsAtTheSecondCall(const Dag& dag, LossyOptions o) {
  int calls = 0;
  o.progress = [&](const Progress& p) {
    EXPECT_STREQ(p.phase, "lossy");
    EXPECT_LE(p.done, p.total);
    return ++calls < 2;
  };
  auto r = compressLossy(dag, o);
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kCancelled);
  EXPECT_EQ(calls, 2);
}

}  // namespace lsvdag::testing
