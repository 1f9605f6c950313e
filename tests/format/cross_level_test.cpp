// Cross-level merging (format-spec §12.2, format 1.2): the scenes made for
// it merge and shrink, the merge against a brute-force search of
// truncations, and damaged XCRL sections. (The round trips of compact-cross
// and symmetric-cross are those of compact_test.cpp.)
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/node_transform.h"
#include "format/compact/cross_level.h"
#include "format/compact/symmetry.h"
#include "lsvdag/encoding.h"
#include "lsvdag/format.h"
#include "support/expect.h"
#include "support/raw_file.h"
#include "support/scenes.h"
#include "support/test_support.h"

namespace lsvdag {
namespace {

using detail::NodeTransform;
using detail::compact::RefDag;
using test::failsWith;
using test::Voxel;

WriteOptions with(NodeEncoding e, SectionCompression c = SectionCompression::kRaw) {
  WriteOptions w;
  w.encoding = e;
  w.nodeCompression = c;
  return w;
}

// The number of XCRL entries of a file (0 when it has none).
uint64_t crossEntries(const std::vector<uint8_t>& file) {
  test::RawFile raw = test::parseRaw(file);
  test::RawSection* x = raw.find("XCRL");
  if (x == nullptr) return 0;
  const std::vector<uint8_t> p = test::payloadOf(*x);
  return (p.size() - 8 - 4 * uint64_t{test::getLE32(p, 0)}) / 4;
}

TEST(CrossLevel, MergesTheScenesMadeForItAndTheyShrink) {
  struct Case {
    std::string name;
    int levels;
    std::vector<Voxel> voxels;
    bool exact;  // the copy is not turned: compact-cross finds it too
  };
  const std::vector<Case> cases = {{"sierpinski", 8, test::sierpinskiScene(8), true},
                                   {"self_copy", 8, test::selfCopyScene(8, 7), true},
                                   {"self_copy_turned", 8, test::selfCopyScene(8, 8, 29), false}};
  for (const Case& s : cases) {
    SCOPED_TRACE(s.name);
    const Dag dag = test::dagFromVoxels(s.levels, s.voxels);
    auto compact = encodedBytes(dag, NodeEncoding::kCompact);
    auto compactCross = encodedBytes(dag, NodeEncoding::kCompactCross);
    auto symmetric = encodedBytes(dag, NodeEncoding::kSymmetric);
    auto symmetricCross = encodedBytes(dag, NodeEncoding::kSymmetricCross);
    ASSERT_TRUE(compact && compactCross && symmetric && symmetricCross);
    EXPECT_LT(*symmetricCross, *symmetric);
    auto file = encodeFile(dag, {}, with(NodeEncoding::kSymmetricCross));
    ASSERT_TRUE(file);
    EXPECT_GT(crossEntries(*file), 0u);
    if (s.exact) {
      EXPECT_LT(*compactCross, *compact);
    } else {
      EXPECT_LE(*compactCross, *compact);
    }
    // The pass alone, in svdag words, never grows.
    auto alone = crossLevelAloneBytes(dag);
    auto svdag = encodedBytes(dag, NodeEncoding::kSvdag);
    ASSERT_TRUE(alone && svdag);
    EXPECT_LT(*alone, *svdag);
  }
  // The fractal collapses: every node below the root is the root truncated,
  // so only the root is stored and the heights below hold nothing.
  const Dag fractal = test::dagFromVoxels(8, test::sierpinskiScene(8));
  auto file = encodeFile(fractal, {}, with(NodeEncoding::kCompactCross));
  ASSERT_TRUE(file);
  auto info = decodeFileInfo(file->data(), file->size());
  ASSERT_TRUE(info);
  for (const LevelInfo& lv : info->heights) {
    EXPECT_EQ(lv.nodeCount, lv.height == 8 ? 1u : 0u) << "height " << lv.height;
  }
  auto back = decodeFile(file->data(), file->size());
  ASSERT_TRUE(back) << back.status().toString();
  EXPECT_TRUE(test::sameDag(back->dag, fractal));
}

// Brute force: the voxels of a RefDag node of stored height g truncated to
// height a (a <= g), as sorted coordinates in a cube of side 2^a.
class Truncations {
 public:
  explicit Truncations(const RefDag& r) : r_(r) {}

  const std::vector<Voxel>& of(int g, uint32_t id, int a) {
    const auto key = std::make_tuple(g, id, a);
    auto it = memo_.find(key);
    if (it != memo_.end()) return it->second;
    std::set<Voxel> full;
    collect(g, id, NodeTransform::identity(), {0, 0, 0}, g, full);
    std::set<Voxel> cut;
    for (const Voxel& v : full) cut.insert({v[0] >> (g - a), v[1] >> (g - a), v[2] >> (g - a)});
    return memo_[key] = std::vector<Voxel>(cut.begin(), cut.end());
  }

 private:
  // The voxels of stored node (g, id) read at height h (its truncation when
  // h < g), with `t` applied, at `corner` in a cube of side 2^h.
  void collect(int g, uint32_t id, NodeTransform t, Voxel corner, int h, std::set<Voxel>& out) {
    const uint32_t side = 1u << h;
    auto place = [&](Voxel local) {
      Voxel m{};
      for (int a = 0; a < 3; ++a) {
        const uint32_t q = local[static_cast<size_t>(t.sourceAxis(a))];
        m[static_cast<size_t>(a)] = t.reflects(a) ? side - 1 - q : q;
      }
      return m;
    };
    std::set<Voxel> local;
    if (g == kLeafHeight) {
      const uint64_t w = r_.leaves[id];
      for (uint32_t z = 0; z < 4; ++z)
        for (uint32_t y = 0; y < 4; ++y)
          for (uint32_t x = 0; x < 4; ++x)
            if (w >> leafBit(x, y, z) & 1) {
              const int s = kLeafHeight - h;  // a leaf read truncated
              local.insert({x >> s, y >> s, z >> s});
            }
    } else if (h == 0) {
      local.insert({0, 0, 0});
    } else {
      const auto& lv = r_.level(g);
      uint32_t k = lv.firstChild[id];
      const uint32_t half = side / 2;
      for (int o = 0; o < 8; ++o) {
        if (!(lv.masks[id] >> o & 1)) continue;
        const auto c = lv.children[k++];
        const int cg = c.level != 0 ? c.level : g - 1;
        std::set<Voxel> sub;
        collect(cg, c.id, NodeTransform::fromIndex(c.transform), {0, 0, 0}, h - 1, sub);
        for (const Voxel& v : sub) {
          local.insert(
              {v[0] + (o & 1 ? half : 0), v[1] + (o & 2 ? half : 0), v[2] + (o & 4 ? half : 0)});
        }
      }
    }
    for (const Voxel& v : local) {
      const Voxel m = place(v);
      out.insert({corner[0] + m[0], corner[1] + m[1], corner[2] + m[2]});
    }
  }

  static uint32_t leafBit(uint32_t x, uint32_t y, uint32_t z) {
    return 8 * ((x >> 1) | (y >> 1) << 1 | (z >> 1) << 2) + ((x & 1) | (y & 1) << 1 | (z & 1) << 2);
  }

  const RefDag& r_;
  std::map<std::tuple<int, uint32_t, int>, std::vector<Voxel>> memo_;
};

std::vector<Voxel> turned(const std::vector<Voxel>& vs, int t, int a) {
  const NodeTransform tt = NodeTransform::fromIndex(t);
  const uint32_t side = 1u << a;
  std::vector<Voxel> out;
  for (const Voxel& v : vs) {
    Voxel m{};
    for (int k = 0; k < 3; ++k) {
      const uint32_t q = v[static_cast<size_t>(tt.sourceAxis(k))];
      m[static_cast<size_t>(k)] = tt.reflects(k) ? side - 1 - q : q;
    }
    out.push_back(m);
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(CrossLevel, TakingEveryMatchLeavesNoNodeEqualToATruncationAbove) {
  for (const bool transforms : {false, true}) {
    for (uint64_t seed : {1u, 2u}) {
      SCOPED_TRACE(std::string(transforms ? "symmetric" : "exact") + " seed " +
                   std::to_string(seed));
      const Dag dag =
          test::dagFromVoxels(6, seed == 1 ? test::selfCopyScene(6, 5, transforms ? 13 : 0)
                                           : test::randomScene(6, 1500, 40 + seed));
      RefDag r =
          transforms ? detail::compact::reduceSymmetric(dag) : detail::compact::refDagOf(dag);
      uint64_t before = 0, after = 0;
      for (int h = kLeafHeight; h <= r.levels; ++h) before += r.nodeCount(h);
      detail::compact::mergeAcrossLevels(r, transforms, 2, /*everyMatch=*/true);
      for (int h = kLeafHeight; h <= r.levels; ++h) after += r.nodeCount(h);
      if (seed == 1) {
        EXPECT_LT(after, before);
      }
      // The voxels are unchanged.
      EXPECT_TRUE(test::sameDag(detail::compact::expand(r), dag));
      if (!transforms) {
        // The merge on the Dag itself (compact-cross's) gives the same nodes,
        // its cross-level references in side tables.
        Dag d = dag;
        std::vector<std::vector<detail::compact::Ref>> side;
        detail::compact::mergeAcrossLevels(d, side, 2, /*everyMatch=*/true);
        EXPECT_EQ(d.leaves, r.leaves);
        for (int h = kLeafHeight + 1; h <= r.levels; ++h) {
          const auto& want = r.level(h);
          const InteriorLevel& got = d.level(h);
          ASSERT_EQ(got.masks, want.masks) << "height " << h;
          ASSERT_EQ(got.firstChild, want.firstChild) << "height " << h;
          for (size_t k = 0; k < got.children.size(); ++k) {
            const uint32_t c = got.children[k];
            const detail::compact::Ref ref =
                (c & detail::compact::kCrossBit) != 0
                    ? side[static_cast<size_t>(h)][c & ~detail::compact::kCrossBit]
                    : detail::compact::Ref{c, 0};
            ASSERT_TRUE(ref == want.children[k]) << "height " << h << " child " << k;
          }
        }
      }
      // No stored node below the root equals (up to a symmetry) the
      // truncation of a stored node of a greater height.
      Truncations tr(r);
      const int transformsTried = transforms ? NodeTransform::kCount : 1;
      for (int a = kLeafHeight; a < r.levels; ++a) {
        for (uint32_t i = 0; i < r.nodeCount(a); ++i) {
          const std::vector<Voxel>& mine = tr.of(a, i, a);
          for (int g = a + 1; g <= r.levels; ++g) {
            for (uint32_t j = 0; j < r.nodeCount(g); ++j) {
              const std::vector<Voxel>& cut = tr.of(g, j, a);
              if (cut.size() != mine.size()) continue;
              for (int t = 0; t < transformsTried; ++t) {
                ASSERT_NE(turned(cut, t, a), mine)
                    << "height " << a << " node " << i << " is node " << j << " of height " << g
                    << " truncated, with transform " << t;
              }
            }
          }
        }
      }
    }
  }
}

// A cross-level file of the self-copy scene, parsed, with its XCRL payload.
struct CrossFile {
  test::RawFile raw;
  std::vector<uint8_t> xcrl;
};
CrossFile crossFile() {
  const Dag dag = test::dagFromVoxels(7, test::selfCopyScene(7, 3));
  auto bytes = encodeFile(dag, {}, with(NodeEncoding::kSymmetricCross));
  EXPECT_TRUE(bytes);
  CrossFile f{test::parseRaw(*bytes), {}};
  f.xcrl = test::payloadOf(*f.raw.find("XCRL"));
  return f;
}

::testing::AssertionResult rejected(CrossFile f, const std::string& why) {
  test::setRawPayload(*f.raw.find("XCRL"), f.xcrl);
  const std::vector<uint8_t> b = test::assembleRaw(f.raw);
  return failsWith(decodeFile(b.data(), b.size()), StatusCode::kCorruptFile, why);
}

TEST(CrossLevel, DamagedCrossSectionsAreRejectedByName) {
  const CrossFile good = crossFile();
  ASSERT_GE(good.xcrl.size(), 8u + 4 * 5 + 4);
  {
    CrossFile f = good;
    test::putLE32(f.xcrl, 0, 99);
    EXPECT_TRUE(rejected(f, "XCRL section: height count 99"));
  }
  {
    CrossFile f = good;
    test::putLE32(f.xcrl, 4, 1);
    EXPECT_TRUE(rejected(f, "XCRL section: reserved field"));
  }
  {
    CrossFile f = good;
    f.xcrl.resize(6);
    EXPECT_TRUE(rejected(f, "XCRL section: length 6"));
  }
  {
    CrossFile f = good;
    f.xcrl.push_back(0);
    f.xcrl.push_back(0);
    f.xcrl.push_back(0);
    f.xcrl.push_back(0);
    EXPECT_TRUE(rejected(f, "XCRL section: length"));
  }
  {
    // An entry that is no node's first byte.
    CrossFile f = good;
    const size_t last = f.xcrl.size() - 4;
    test::putLE32(f.xcrl, last, test::getLE32(f.xcrl, last) + 1);
    EXPECT_TRUE(rejected(f, "not a node of height"));
  }
  {
    // Unsorted entries of one height.
    CrossFile f = good;
    std::vector<uint32_t> counts;
    const uint32_t heights = test::getLE32(f.xcrl, 0);
    size_t at = 8 + 4 * heights;
    bool swapped = false;
    for (uint32_t k = 0; k < heights && !swapped; ++k) {
      const uint32_t n = test::getLE32(f.xcrl, 8 + 4 * k);
      if (n >= 2) {
        const uint32_t a = test::getLE32(f.xcrl, at), b = test::getLE32(f.xcrl, at + 4);
        test::putLE32(f.xcrl, at, b);
        test::putLE32(f.xcrl, at + 4, a);
        swapped = true;
      }
      at += 4 * n;
    }
    ASSERT_TRUE(swapped);
    EXPECT_TRUE(rejected(f, "the entries of a height ascend"));
  }
  {
    // An entry moved to the height below its own: the pointers that used it
    // may reach only entries of their height or greater, so they point past
    // what they may.
    CrossFile f = good;
    const uint32_t heights = test::getLE32(f.xcrl, 0);
    bool moved = false;
    for (uint32_t k = 0; k + 1 < heights && !moved; ++k) {
      const uint32_t n = test::getLE32(f.xcrl, 8 + 4 * k);
      if (n == 0) continue;
      test::putLE32(f.xcrl, 8 + 4 * k, n - 1);
      test::putLE32(f.xcrl, 8 + 4 * (k + 1), test::getLE32(f.xcrl, 8 + 4 * (k + 1)) + 1);
      moved = true;
    }
    ASSERT_TRUE(moved);
    EXPECT_TRUE(rejected(f, "nor a cross-level entry"));
  }
  {
    // XCRL in a 1.1 file: a 1.1 reader does not know it.
    test::RawFile raw = good.raw;
    raw.minor = 1;
    const std::vector<uint8_t> b = test::assembleRaw(raw);
    EXPECT_TRUE(failsWith(decodeFile(b.data(), b.size()), StatusCode::kUnsupportedFormat,
                          "unknown required section 'XCRL'"));
  }
  {
    // Without XCRL the cross-level pointers point nowhere.
    test::RawFile raw = good.raw;
    raw.sections.erase(raw.sections.begin() + static_cast<long>(raw.indexOf("XCRL")));
    const std::vector<uint8_t> b = test::assembleRaw(raw);
    EXPECT_TRUE(failsWith(decodeFile(b.data(), b.size()), StatusCode::kCorruptFile,
                          "not a node of height"));
  }
  {
    // XCRL beside NODE: it belongs to XNOD only.
    const Dag dag = test::dagFromVoxels(5, test::fewVoxelsScene());
    auto bytes = encodeFile(dag, {});
    ASSERT_TRUE(bytes);
    test::RawFile raw = test::parseRaw(*bytes);
    raw.minor = 2;
    test::RawSection x = good.raw.sections[good.raw.indexOf("XCRL")];
    raw.sections.insert(raw.sections.begin() + 1, x);
    const std::vector<uint8_t> b = test::assembleRaw(raw);
    EXPECT_TRUE(failsWith(decodeFile(b.data(), b.size()), StatusCode::kCorruptFile,
                          "in a file without XNOD/XLVL"));
  }
}

}  // namespace
}  // namespace lsvdag
