// diffVoxels against a voxel-by-voxel comparison of the expanded scenes.
#include <algorithm>
#include <iterator>

#include "dag/reduce.h"
#include "lsvdag/diff.h"
#include "support/test_support.h"

namespace lsvdag::testing {
namespace {

uint64_t bruteForceDiff(const std::vector<uint64_t>& a, const std::vector<uint64_t>& b) {
  std::vector<uint64_t> sym;
  std::set_symmetric_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(sym));
  return sym.size();
}

std::vector<Voxel> randomVoxels(Rng& rng, int levels, int n) {
  std::vector<Voxel> v;
  const uint32_t side = 1u << levels;
  for (int i = 0; i < n; ++i) v.push_back({rng.below(side), rng.below(side), rng.below(side)});
  return v;
}

TEST(Diff, EqualsBruteForceOnRandomScenes) {
  Rng rng(2024);
  for (int levels : {3, 4, 5, 7}) {
    for (int trial = 0; trial < 6; ++trial) {
      std::vector<Voxel> va = randomVoxels(rng, levels, 200);
      // B: A with some voxels removed, some added, so many subtrees are shared.
      std::vector<Voxel> vb(va.begin() + trial * 10, va.end());
      std::vector<Voxel> extra = randomVoxels(rng, levels, 15 * trial);
      vb.insert(vb.end(), extra.begin(), extra.end());
      const Dag a = buildFromVoxels(levels, va), b = buildFromVoxels(levels, vb);
      Result<VoxelDiff> d = diffVoxels(a, b);
      ASSERT_TRUE(d.isOk()) << d.status().toString();
      const std::vector<uint64_t> ma = sortedMorton(va), mb = sortedMorton(vb);
      EXPECT_EQ(d->voxelsA, ma.size());
      EXPECT_EQ(d->voxelsB, mb.size());
      EXPECT_EQ(d->differing, bruteForceDiff(ma, mb)) << "L=" << levels << " trial " << trial;
      EXPECT_DOUBLE_EQ(d->error(),
                       static_cast<double>(d->differing) / static_cast<double>(ma.size()));
      Result<VoxelDiff> back = diffVoxels(b, a);
      ASSERT_TRUE(back.isOk());
      EXPECT_EQ(back->differing, d->differing);
    }
  }
}

TEST(Diff, IdenticalScenesDifferInNothing) {
  Rng rng(5);
  const Dag a = buildFromVoxels(6, randomVoxels(rng, 6, 500));
  Result<VoxelDiff> d = diffVoxels(a, a);
  ASSERT_TRUE(d.isOk());
  EXPECT_EQ(d->differing, 0u);
  EXPECT_EQ(d->voxelsA, voxelCount(a));
  EXPECT_EQ(d->error(), 0.0);
}

TEST(Diff, DisjointScenesDifferInEveryVoxel) {
  const Dag a = buildFromVoxels(5, {{0, 0, 0}, {1, 0, 0}});
  const Dag b = buildFromVoxels(5, {{31, 31, 31}});
  Result<VoxelDiff> d = diffVoxels(a, b);
  ASSERT_TRUE(d.isOk());
  EXPECT_EQ(d->differing, 3u);
  EXPECT_DOUBLE_EQ(d->error(), 1.5);
}

TEST(Diff, RefusesDifferentLevelsAndMalformedDags) {
  const Dag a = buildFromVoxels(5, {{0, 0, 0}});
  const Dag b = buildFromVoxels(6, {{0, 0, 0}});
  Result<VoxelDiff> d = diffVoxels(a, b);
  ASSERT_FALSE(d.isOk());
  EXPECT_EQ(d.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(d.status().message().find("different levels (5 and 6)"), std::string::npos);
  Dag broken = a;
  broken.leaves[0] = 0;
  EXPECT_EQ(diffVoxels(broken, a).status().code(), StatusCode::kInvalidArgument);
}

TEST(Diff, SubtreeCountsSumToTheScene) {
  Rng rng(9);
  const Dag a = buildFromVoxels(6, randomVoxels(rng, 6, 300));
  const auto counts = subtreeVoxelCounts(a);
  ASSERT_EQ(counts.size(), 7u);
  EXPECT_EQ(counts[6].size(), 1u);
  EXPECT_EQ(counts[6][0], voxelCount(a));
}

// A scene of a few 8³ patterns placed at random: shared subtrees at every
// height, so one redirected reference shows up in many places.
std::vector<Voxel> tiledPatterns(Rng& rng, int levels) {
  std::vector<std::vector<Voxel>> patterns(4);
  for (auto& p : patterns) {
    for (int i = 0; i < 40; ++i) p.push_back({rng.below(8), rng.below(8), rng.below(8)});
  }
  std::vector<Voxel> v;
  const uint32_t cells = 1u << (levels - 3);
  for (int t = 0; t < 60; ++t) {
    const uint32_t cx = rng.below(cells) * 8, cy = rng.below(cells) * 8, cz = rng.below(cells) * 8;
    for (const Voxel& q : patterns[rng.below(4)]) v.push_back({cx + q[0], cy + q[1], cz + q[2]});
  }
  return v;
}

TEST(Diff, RewiredWalkEqualsTheReducedResult) {
  Rng rng(77);
  int changed = 0;
  for (int levels : {3, 5, 7, 8}) {
    for (int trial = 0; trial < 8; ++trial) {
      const Dag dag = buildFromVoxels(levels, tiledPatterns(rng, levels));
      // Redirect some references at some heights to other nodes of the same height.
      detail::Rewire rewire(static_cast<size_t>(levels));
      for (int h = kLeafHeight; h < levels; ++h) {
        const uint32_t n = dag.nodeCount(h);
        if (n < 2 || rng.below(3) == 0) continue;
        std::vector<uint32_t>& map = rewire[static_cast<size_t>(h)];
        map.resize(n);
        for (uint32_t c = 0; c < n; ++c) map[c] = rng.below(4) == 0 ? rng.below(n) : c;
      }
      const Dag reduced = detail::reduceRewired(dag, rewire);
      const VoxelDiff walked = detail::diffRewired(dag, rewire);
      const std::vector<uint64_t> before = visitedMorton(dag), after = visitedMorton(reduced);
      EXPECT_EQ(walked.voxelsA, before.size());
      EXPECT_EQ(walked.voxelsB, after.size()) << "L=" << levels << " trial " << trial;
      EXPECT_EQ(walked.differing, bruteForceDiff(before, after))
          << "L=" << levels << " trial " << trial;
      changed += walked.differing > 0;
      // Consuming the input gives the same Dag and leaves the input empty.
      Dag input = dag;
      detail::Rewire maps = rewire;
      const Dag consumed = detail::reduceRewired(std::move(input), std::move(maps));
      EXPECT_TRUE(identicalDags(consumed, reduced));
      EXPECT_TRUE(input.empty());
      // No redirection: nothing differs.
      EXPECT_EQ(detail::diffRewired(dag, {}).differing, 0u);
    }
  }
  EXPECT_GT(changed, 20);
}

}  // namespace
}  // namespace lsvdag::testing
