// Units of the lossy pass: effective reference counts, the one-bit-flip
// search, the topology hash, subtree distance, islands and representatives.
#include <algorithm>
#include <map>
#include <set>

#include "core/bits.h"
#include "dag/reduce.h"
#include "lossy/islands.h"
#include "lossy/leaf_similarity.h"
#include "lossy/reference_counts.h"
#include "lossy/representatives.h"
#include "lossy/subtree_distance.h"
#include "lossy/topology_hash.h"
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

TEST(OneBitFlipSearch, BlocksConcatenateToTheWholeSearch) {
  Rng rng(5);
  std::vector<uint64_t> words;
  for (int i = 0; i < 300; ++i) {
    const uint64_t w = (rng.next() & rng.next() & rng.next()) | 1;
    words.push_back(w);
    words.push_back(w ^ (uint64_t{1} << rng.below(64)));
  }
  std::sort(words.begin(), words.end());
  words.erase(std::unique(words.begin(), words.end()), words.end());
  std::vector<std::pair<uint32_t, uint32_t>> pieces;
  for (size_t b = 0; b < words.size(); b += 37)
    oneBitFlipPairs(words, b, std::min(words.size(), b + 37), pieces);
  EXPECT_EQ(pieces, oneBitFlipPairs(words));
  EXPECT_GT(pieces.size(), 100u);
}

// Subtrees of height h at the corners where the scene places them: node id by corner.
std::map<Voxel, uint32_t> nodesByCorner(const Dag& dag, int h) {
  std::map<Voxel, uint32_t> out;
  forEachNodeAt(dag, h, [&](uint32_t node, uint32_t x, uint32_t y, uint32_t z) {
    out[{x, y, z}] = node;
  });
  return out;
}

// Places a pattern of 8^3 voxels (a height-3 subtree) at corner (cx, 0, 0).
void place(std::vector<Voxel>& voxels, uint32_t cx, const std::vector<Voxel>& pattern) {
  for (const Voxel& v : pattern) voxels.push_back({cx + v[0], v[1], v[2]});
}

TEST(TopologyHash, EqualExactlyWhenStructureAboveTheBricksIsEqual) {
  // Base: voxels spread over several 2^3 blocks of several leaves.
  const std::vector<Voxel> base = {{0, 0, 0}, {1, 1, 0}, {3, 0, 0}, {5, 4, 2}, {6, 7, 7}};
  std::vector<Voxel> sameBlocks = base;  // other voxels, same 2^3 blocks
  sameBlocks[0] = {1, 0, 1};
  sameBlocks[3] = {4, 5, 3};
  std::vector<Voxel> otherBlock = base;  // one voxel moves to another block of its leaf
  otherBlock[2] = {3, 2, 0};
  std::vector<Voxel> otherLeaf = base;  // one voxel moves to another leaf
  otherLeaf[4] = {2, 7, 7};
  std::vector<Voxel> extraBlock = base;  // one voxel added in an empty block
  extraBlock.push_back({0, 3, 3});

  std::vector<Voxel> voxels;
  place(voxels, 0, base);
  place(voxels, 8, sameBlocks);
  place(voxels, 16, otherBlock);
  place(voxels, 24, otherLeaf);
  place(voxels, 32, extraBlock);
  const Dag dag = buildFromVoxels(6, voxels);
  const auto t = detail::topologyHashes(dag);
  const auto at = nodesByCorner(dag, 3);
  auto hashAt = [&](uint32_t cx) { return t[3][at.at({cx, 0, 0})]; };
  EXPECT_NE(at.at({0, 0, 0}), at.at({8, 0, 0})) << "distinct subtrees";
  EXPECT_EQ(hashAt(0), hashAt(8));
  EXPECT_NE(hashAt(0), hashAt(16));
  EXPECT_NE(hashAt(0), hashAt(24));
  EXPECT_NE(hashAt(0), hashAt(32));

  // Leaf hashes depend on the block mask only.
  EXPECT_EQ(detail::leafTopologyHash(0x01), detail::leafTopologyHash(0x80));
  EXPECT_NE(detail::leafTopologyHash(0x01), detail::leafTopologyHash(0x0100));
  EXPECT_EQ(detail::blockMask(0x0100'0000'0000'0001ULL), 0x81);
  Rng rng(3);
  for (int i = 0; i < 10000; ++i) {
    const uint64_t w = rng.next() & rng.next() & rng.next();
    uint8_t expected = 0;
    for (int b = 0; b < 8; ++b) {
      if ((w >> (8 * b)) & 0xff) expected = static_cast<uint8_t>(expected | 1u << b);
    }
    ASSERT_EQ(detail::blockMask(w), expected) << std::hex << w;
  }

  // Higher up: the same arrangement of equal-topology subtrees hashes equal.
  std::vector<Voxel> up;
  place(up, 0, base);
  place(up, 64, sameBlocks);  // the second height-6 subtree holds the other pattern
  const Dag dag2 = buildFromVoxels(8, up);
  const auto t2 = detail::topologyHashes(dag2);
  const auto at6 = nodesByCorner(dag2, 6);
  ASSERT_EQ(at6.size(), 2u);
  EXPECT_NE(at6.at({0, 0, 0}), at6.at({64, 0, 0}));
  EXPECT_EQ(t2[6][at6.at({0, 0, 0})], t2[6][at6.at({64, 0, 0})]);
}

// Voxels of the subtree of height h at `corner`, relative to it.
std::set<Voxel> subtreeVoxels(const std::set<Voxel>& all, const Voxel& corner, int h) {
  std::set<Voxel> s;
  const uint32_t side = 1u << h;
  for (const Voxel& v : all) {
    if (v[0] >= corner[0] && v[0] < corner[0] + side && v[1] >= corner[1] &&
        v[1] < corner[1] + side && v[2] >= corner[2] && v[2] < corner[2] + side)
      s.insert({v[0] - corner[0], v[1] - corner[1], v[2] - corner[2]});
  }
  return s;
}

// The brute-force distance, and whether the two have equal topology.
std::pair<uint64_t, bool> bruteDistance(const std::set<Voxel>& a, const std::set<Voxel>& b) {
  uint64_t d = 0;
  for (const Voxel& v : a) d += b.count(v) ? 0 : 1;
  for (const Voxel& v : b) d += a.count(v) ? 0 : 1;
  std::set<Voxel> ba, bb;  // occupied 2^3 blocks
  for (const Voxel& v : a) ba.insert({v[0] / 2, v[1] / 2, v[2] / 2});
  for (const Voxel& v : b) bb.insert({v[0] / 2, v[1] / 2, v[2] / 2});
  return {d, ba == bb};
}

TEST(SubtreeDistance, EqualsBruteForceAndAbortsEarly) {
  Rng rng(7);
  for (int trial = 0; trial < 6; ++trial) {
    // Height-4 subtrees that share a block layout and differ inside the blocks.
    std::vector<Voxel> layout;
    for (int i = 0; i < 12; ++i) layout.push_back({rng.below(8), rng.below(8), rng.below(8)});
    std::vector<Voxel> voxels;
    for (uint32_t s = 0; s < 8; ++s) {
      for (const Voxel& b : layout) {
        voxels.push_back({s * 16 + 2 * b[0], 2 * b[1], 2 * b[2]});  // one voxel per block
        if (rng.below(3) == 0)
          voxels.push_back(
              {s * 16 + 2 * b[0] + rng.below(2), 2 * b[1] + 1, 2 * b[2] + rng.below(2)});
      }
      if (s == 7) voxels.push_back({s * 16 + 15, 15, 15});  // another topology
    }
    const Dag dag = buildFromVoxels(7, voxels);
    const std::set<Voxel> all = voxelSet(dag);
    const auto at = nodesByCorner(dag, 4);
    uint64_t compared = 0;
    for (const auto& [ca, a] : at) {
      for (const auto& [cb, b] : at) {
        const auto [d, sameTopology] =
            bruteDistance(subtreeVoxels(all, ca, 4), subtreeVoxels(all, cb, 4));
        const uint64_t got = detail::subtreeDistance(dag, 4, a, b);
        if (!sameTopology) {
          EXPECT_EQ(got, detail::kTopologyDiffers);
          continue;
        }
        ++compared;
        EXPECT_EQ(got, d);
        for (uint64_t limit : {uint64_t{0}, d / 2, d}) {
          const uint64_t early = detail::subtreeDistance(dag, 4, a, b, limit);
          if (d > limit) {
            EXPECT_GT(early, limit);
          } else {
            EXPECT_EQ(early, d);
          }
        }
      }
    }
    EXPECT_GT(compared, 8u);
  }
}

TEST(Islands, ComponentsOrderedByLowestVertex) {
  using detail::WeightedEdge;
  // Components {1,4,6}, {2,3}, {5,7,8}; 0 and 9 are isolated.
  const std::vector<WeightedEdge> edges = {
      {7, 8, 0.5}, {4, 6, 1.0}, {2, 3, 0.25}, {1, 4, 0.75}, {5, 8, 0.5}};
  const auto islands = detail::findIslands(10, edges);
  ASSERT_EQ(islands.size(), 3u);
  EXPECT_EQ(islands[0].vertices, (std::vector<uint32_t>{1, 4, 6}));
  EXPECT_EQ(islands[1].vertices, (std::vector<uint32_t>{2, 3}));
  EXPECT_EQ(islands[2].vertices, (std::vector<uint32_t>{5, 7, 8}));
  // Local edges, in input order.
  ASSERT_EQ(islands[0].edges.size(), 2u);
  EXPECT_EQ(islands[0].edges[0].a, 1u);  // 4 -> local 1
  EXPECT_EQ(islands[0].edges[0].b, 2u);  // 6 -> local 2
  EXPECT_EQ(islands[0].edges[1].a, 0u);
  EXPECT_EQ(islands[0].edges[1].weight, 0.75);
  ASSERT_EQ(islands[2].edges.size(), 2u);
  EXPECT_EQ(islands[2].edges[0].a, 1u);
  EXPECT_EQ(islands[2].edges[0].b, 2u);
  EXPECT_TRUE(detail::findIslands(4, std::vector<WeightedEdge>{}).empty());
}

TEST(Islands, UnionFindAgreesWithAFloodFill) {
  Rng rng(11);
  const uint32_t n = 500;
  std::vector<detail::WeightedEdge> edges;
  for (int i = 0; i < 300; ++i) {
    const uint32_t a = rng.below(n), b = rng.below(n);
    if (a != b) edges.push_back({a, b, 1.0});
  }
  std::vector<std::vector<uint32_t>> adj(n);
  for (const auto& e : edges) {
    adj[e.a].push_back(e.b);
    adj[e.b].push_back(e.a);
  }
  std::vector<int> comp(n, -1);
  std::vector<std::vector<uint32_t>> expected;
  for (uint32_t v = 0; v < n; ++v) {
    if (comp[v] >= 0 || adj[v].empty()) continue;
    std::vector<uint32_t> stack{v}, members;
    comp[v] = static_cast<int>(expected.size());
    while (!stack.empty()) {
      const uint32_t u = stack.back();
      stack.pop_back();
      members.push_back(u);
      for (uint32_t w : adj[u]) {
        if (comp[w] < 0) {
          comp[w] = comp[v];
          stack.push_back(w);
        }
      }
    }
    std::sort(members.begin(), members.end());
    expected.push_back(members);
  }
  const auto islands = detail::findIslands(n, edges);
  ASSERT_EQ(islands.size(), expected.size());
  size_t edgeCount = 0;
  for (size_t i = 0; i < islands.size(); ++i) {
    EXPECT_EQ(islands[i].vertices, expected[i]);
    edgeCount += islands[i].edges.size();
  }
  EXPECT_EQ(edgeCount, edges.size());

  // Handed over in uneven parts (some empty), the edges give the same islands.
  std::vector<std::vector<detail::WeightedEdge>> parts(1);
  for (size_t i = 0; i < edges.size(); ++i) {
    if (rng.below(5) == 0) parts.emplace_back();
    parts.back().push_back(edges[i]);
  }
  parts.emplace_back();
  ASSERT_GT(parts.size(), 10u);
  const auto fromParts = detail::findIslands(n, std::move(parts));
  ASSERT_EQ(fromParts.size(), islands.size());
  for (size_t i = 0; i < islands.size(); ++i) {
    EXPECT_EQ(fromParts[i].vertices, islands[i].vertices);
    ASSERT_EQ(fromParts[i].edges.size(), islands[i].edges.size());
    for (size_t k = 0; k < islands[i].edges.size(); ++k) {
      EXPECT_EQ(fromParts[i].edges[k].a, islands[i].edges[k].a);
      EXPECT_EQ(fromParts[i].edges[k].b, islands[i].edges[k].b);
    }
  }
}

TEST(Representatives, LargestWeightSumWithTiesToTheLowestVertex) {
  using detail::WeightedEdge;
  // Cluster 0 = {0,1,2,3}: a path 0-1-2-3 with a heavy 2-3 edge; cluster 1 = {4,5} (tie);
  // the 3-4 edge crosses clusters and must not count.
  const std::vector<uint32_t> cluster = {0, 0, 0, 0, 1, 1};
  const std::vector<WeightedEdge> edges = {
      {0, 1, 0.5}, {1, 2, 0.5}, {2, 3, 0.9}, {3, 4, 1.0}, {4, 5, 0.7}};
  const auto reps = detail::chooseRepresentatives(cluster, edges);
  ASSERT_EQ(reps.size(), 2u);
  EXPECT_EQ(reps[0], 2u);  // 0.5 + 0.9 beats 1's 1.0 and 3's 0.9
  EXPECT_EQ(reps[1], 4u);  // tie: the lower vertex
  // A star's centre.
  EXPECT_EQ(detail::chooseRepresentatives({0, 0, 0, 0}, {{3, 0, 1}, {3, 1, 1}, {3, 2, 1}})[0], 3u);
}

TEST(ReduceRewired, EqualsReducingARewiredCopy) {
  Rng rng(17);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Voxel> voxels;
    for (int i = 0; i < 200; ++i) voxels.push_back({rng.below(64), rng.below(64), rng.below(64)});
    const Dag dag = buildFromVoxels(6, voxels);
    EXPECT_TRUE(identicalDags(detail::reduceRewired(dag, {}), reduce(dag)));
    // Redirect some references at heights 2 and 4 to other nodes of the same height.
    std::vector<std::vector<uint32_t>> rewire(6);
    Dag copy = dag;
    for (int h : {2, 4}) {
      std::vector<uint32_t>& map = rewire[static_cast<size_t>(h)];
      for (uint32_t n = 0; n < dag.nodeCount(h); ++n)
        map.push_back(rng.below(4) == 0 ? rng.below(dag.nodeCount(h)) : n);
      for (uint32_t& c : copy.level(h + 1).children) c = map[c];
    }
    const Dag expected = reduce(copy);
    EXPECT_TRUE(identicalDags(detail::reduceRewired(dag, rewire), expected)) << trial;
    EXPECT_TRUE(isCanonical(expected));
  }
}

}  // namespace
}  // namespace lsvdag::testing
