// Units of the lossy pass: effective reference counts and the one-bit-flip search.
#include <algorithm>
#include <map>

#include "lossy/leaf_similarity.h"
#include "lossy/reference_counts.h"
#include "support/test_support.h"

namespace lsvdag::testing {
namespace {

using detail::effectiveRefCounts;
using detail::oneBitFlipPairs;

// Reference: walk the expanded tree and count every visit of every node.
void countVisits(const Dag& dag, int h, uint32_t node,
                 std::map<std::pair<int, uint32_t>, uint64_t>& visits) {
  ++visits[{h, node}];
  if (h == kLeafHeight) return;
  const InteriorLevel& l = dag.level(h);
  for (uint32_t c = l.firstChild[node]; c < l.firstChild[node + 1]; ++c)
    countVisits(dag, h - 1, l.children[c], visits);
}

TEST(EffectiveRefCounts, EqualVisitsOfTheExpandedTree) {
  Rng rng(31);
  for (int levels : {3, 5, 7}) {
    // Clustered voxels so that subtrees repeat.
    std::vector<Voxel> voxels;
    const uint32_t side = 1u << levels;
    for (int i = 0; i < 40; ++i) {
      const uint32_t x = rng.below(side / 4) * 4, y = rng.below(side / 4) * 4,
                     z = rng.below(side / 4) * 4;
      voxels.push_back({x, y, z});
      voxels.push_back({x + 1, y, z + 2});
    }
    const Dag dag = buildFromVoxels(levels, voxels);
    std::map<std::pair<int, uint32_t>, uint64_t> visits;
    countVisits(dag, levels, 0, visits);
    const auto erc = effectiveRefCounts(dag);
    uint64_t shared = 0;
    for (int h = 2; h <= levels; ++h) {
      ASSERT_EQ(erc[static_cast<size_t>(h)].size(), dag.nodeCount(h));
      for (uint32_t n = 0; n < dag.nodeCount(h); ++n) {
        EXPECT_EQ(erc[static_cast<size_t>(h)][n], (visits[{h, n}])) << "h=" << h << " node " << n;
        shared += erc[static_cast<size_t>(h)][n] > 1;
      }
    }
    EXPECT_GT(shared, 0u) << "the scene should share subtrees";
    EXPECT_EQ(erc[static_cast<size_t>(levels)][0], 1u);
  }
}

TEST(EffectiveRefCounts, FullSceneAtTwentyLevelsFitsInUint64) {
  // One voxel per 4^3 brick everywhere would be huge; a chain of full nodes is not:
  // every node has all 8 children, so a leaf appears 8^(L-2) times.
  Dag dag;
  dag.levels = 20;
  dag.leaves = {1};
  dag.interior.resize(18);
  const uint32_t kids[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (int h = 3; h <= 20; ++h) dag.level(h).append(0xff, kids);
  ASSERT_TRUE(checkStructure(dag).isOk());
  const auto erc = effectiveRefCounts(dag);
  EXPECT_EQ(erc[2][0], uint64_t{1} << 54);
  EXPECT_EQ(erc[19][0], 8u);
}

std::vector<std::pair<uint32_t, uint32_t>> bruteForcePairs(const std::vector<uint64_t>& words) {
  std::vector<std::pair<uint32_t, uint32_t>> pairs;
  for (uint32_t i = 0; i < words.size(); ++i) {
    for (uint32_t j = 0; j < words.size(); ++j) {
      if (i != j && words[i] < words[j] && __builtin_popcountll(words[i] ^ words[j]) == 1)
        pairs.emplace_back(i, j);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

TEST(OneBitFlipSearch, EqualsBruteForceOnRandomLeafSets) {
  Rng rng(99);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<uint64_t> words;
    for (int i = 0; i < 60; ++i) {
      uint64_t w = rng.next() & rng.next();  // sparse-ish words
      if (w == 0) w = 1;
      words.push_back(w);
      // Near neighbours: one, two and three flipped bits.
      for (int k = 1; k <= 3; ++k) {
        uint64_t v = w;
        for (int f = 0; f < k; ++f) v ^= uint64_t{1} << rng.below(64);
        if (v) words.push_back(v);
      }
    }
    std::sort(words.begin(), words.end());
    words.erase(std::unique(words.begin(), words.end()), words.end());
    auto pairs = oneBitFlipPairs(words);
    std::sort(pairs.begin(), pairs.end());
    const auto expected = bruteForcePairs(words);
    EXPECT_EQ(pairs, expected) << "trial " << trial;
    EXPECT_FALSE(expected.empty());
  }
}

TEST(OneBitFlipSearch, EdgeCases) {
  EXPECT_TRUE(oneBitFlipPairs({}).empty());
  EXPECT_TRUE(oneBitFlipPairs({5}).empty());
  // 1 and 3 differ in bit 1; 3 and 7 in bit 2; the top bit works too.
  const std::vector<uint64_t> words = {1, 3, 7, uint64_t{1} << 63 | 7};
  const std::vector<std::pair<uint32_t, uint32_t>> expected = {{0, 1}, {1, 2}, {2, 3}};
  EXPECT_EQ(oneBitFlipPairs(words), expected);
}

}  // namespace
}  // namespace lsvdag::testing
