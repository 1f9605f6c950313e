// DagView over every node encoding (svdag, compact, symmetric): the same
// answers as the svdag view of the same scene for random points, boxes and
// rays at every level of detail, raw and zstd, and on hostile compact files
// (damaged pointers, transforms, heads, tables) wrong answers only, never a
// read outside the section (run under AddressSanitizer: the in-memory views
// sit in buffers of exactly the file's size).
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "lsvdag/encoding.h"
#include "lsvdag/format.h"
#include "lsvdag/view.h"
#include "support/raw_file.h"
#include "support/test_support.h"
#include "view/view_reference.h"

namespace lsvdag {
namespace {

using testing::Rng;
using testing::ViewScene;

bool sameHit(const RayHit& a, const RayHit& b) {
  return a.hit == b.hit && (!a.hit || (a.t == b.t && a.cell == b.cell && a.normal == b.normal));
}

void compareViews(const DagView& want, const DagView& got, const ViewScene& scene, int lod,
                  uint64_t seed) {
  Rng rng(seed);
  const uint32_t side = 1u << scene.levels;
  for (int i = 0; i < 300; ++i) {
    const uint32_t x = rng.below(side), y = rng.below(side), z = rng.below(side);
    ASSERT_EQ(got.contains(x, y, z, lod), want.contains(x, y, z, lod)) << x << " " << y << " " << z;
  }
  for (const auto& v : scene.voxels) ASSERT_TRUE(got.contains(v[0], v[1], v[2], lod));
  for (int i = 0; i < 40; ++i) {
    std::array<uint32_t, 3> lo{}, hi{};
    for (int a = 0; a < 3; ++a) {
      lo[static_cast<size_t>(a)] = rng.below(side);
      hi[static_cast<size_t>(a)] = lo[static_cast<size_t>(a)] + 1 + rng.below(side);
    }
    ASSERT_EQ(got.countInBox(lo, hi, lod), want.countInBox(lo, hi, lod));
  }
  for (const Ray& r : testing::randomRays(rng, scene, 300)) {
    ASSERT_TRUE(sameHit(got.castRay(r, lod), want.castRay(r, lod)));
  }
}

// Opens a damaged file `b` of `scene`; when it opens, queries points, a box
// and rays over the whole scene, answers unchecked (only the reads matter:
// AddressSanitizer checks them). A file that does not open must be refused
// as corrupt. Returns whether it opened.
bool openAndQuery(const std::vector<uint8_t>& b, const ViewScene& scene, Rng& rng) {
  auto view = DagView::fromEncoded(b);
  if (!view) {
    EXPECT_EQ(view.status().code(), StatusCode::kCorruptFile) << view.status().toString();
    return false;
  }
  const uint32_t side = 1u << scene.levels;
  for (int i = 0; i < 50; ++i) {
    (void)view->contains(rng.below(side), rng.below(side), rng.below(side),
                         static_cast<int>(rng.below(3)));
  }
  (void)view->countInBox({0, 0, 0}, {side, side, side});
  for (const Ray& r : testing::randomRays(rng, scene, 30)) (void)view->castRay(r);
  (void)view->occupiedBox();
  for (int g = 2; g <= scene.levels; ++g) {
    (void)view->referenceCounts(g);
    (void)view->nodeAt(rng.below(side), rng.below(side), rng.below(side), g);
  }
  return true;
}

TEST(ViewEncodings, EveryEncodingAnswersAsTheSvdagView) {
  for (int L = 3; L <= 7; ++L) {
    SCOPED_TRACE("L " + std::to_string(L));
    const ViewScene scene = testing::randomViewScene(300 + L, L);
    auto reference = DagView::fromDag(scene.dag);
    ASSERT_TRUE(reference);
    for (NodeEncoding e : kNodeEncodings) {
      for (SectionCompression c : {SectionCompression::kRaw, SectionCompression::kZstd}) {
        SCOPED_TRACE(std::string(encodingName(e)) +
                     (c == SectionCompression::kZstd ? " zstd" : ""));
        const std::vector<uint8_t> bytes = testing::encodedFile(scene.dag, e, c);
        for (int lod = 0; lod <= L; ++lod) {
          auto view = DagView::fromEncoded(bytes, ViewOptions{lod});
          ASSERT_TRUE(view) << view.status().toString();
          EXPECT_EQ(view->voxelCount(), reference->voxelCount());
          compareViews(*reference, *view, scene, lod, 7 * L + lod);
        }
      }
    }
  }
}

TEST(ViewEncodings, CrossLevelFilesAnswerAsTheSvdagView) {
  // Scenes made of nodes that are the tops of others, so that the files hold
  // cross-level pointers (and, for the fractal, empty heights), traversed
  // truncated, leaves made from interior nodes.
  const std::vector<ViewScene> scenes = {testing::selfSimilarViewScene(5, 7, 0),
                                         testing::selfSimilarViewScene(6, 7, 21),
                                         testing::selfSimilarViewScene(0, 6, 0, true)};
  for (size_t k = 0; k < scenes.size(); ++k) {
    SCOPED_TRACE("scene " + std::to_string(k));
    const ViewScene& scene = scenes[k];
    auto reference = DagView::fromDag(scene.dag);
    ASSERT_TRUE(reference);
    for (NodeEncoding e : {NodeEncoding::kCompactCross, NodeEncoding::kSymmetricCross}) {
      for (SectionCompression c : {SectionCompression::kRaw, SectionCompression::kZstd}) {
        SCOPED_TRACE(std::string(encodingName(e)) +
                     (c == SectionCompression::kZstd ? " zstd" : ""));
        const std::vector<uint8_t> bytes = testing::encodedFile(scene.dag, e, c);
        auto info = decodeFileInfo(bytes.data(), bytes.size());
        ASSERT_TRUE(info);
        const SectionInfo* x = info->section("XCRL");
        ASSERT_NE(x, nullptr);
        if (e == NodeEncoding::kSymmetricCross || k != 1) {
          EXPECT_GT(x->rawLength, 8u + 4u * static_cast<uint64_t>(scene.levels - 2))
              << "no cross-level entries";
        }
        for (int lod = 0; lod <= scene.levels; ++lod) {
          auto view = DagView::fromEncoded(bytes, ViewOptions{lod});
          ASSERT_TRUE(view) << view.status().toString();
          compareViews(*reference, *view, scene, lod, 11 * k + lod);
        }
      }
    }
  }
}

TEST(ViewEncodings, TheCoarseLodsReadAPrefixOfTheCompactSection) {
  const ViewScene scene = testing::randomViewScene(41, 7);
  const std::vector<uint8_t> bytes =
      testing::encodedFile(scene.dag, NodeEncoding::kSymmetric, SectionCompression::kRaw);
  auto info = decodeFileInfo(bytes.data(), bytes.size());
  ASSERT_TRUE(info);
  const SectionInfo* nodes = info->section("XNOD");
  ASSERT_NE(nodes, nullptr);
  for (int lod = 2; lod <= 5; ++lod) {
    uint64_t words = 0;
    for (const LevelInfo& lv : info->heights) {
      if (lv.height >= lod + 1) words += lv.wordCount;
    }
    // Cut the file right after the heights the lod needs: the view still
    // answers at that lod (its checks keep it inside what is there).
    std::vector<uint8_t> cut = bytes;
    for (size_t i = static_cast<size_t>(nodes->offset + 4 * words); i < cut.size(); ++i)
      cut[i] = 0xEE;
    auto view = DagView::fromEncoded(cut, ViewOptions{lod});
    ASSERT_TRUE(view) << view.status().toString();
    auto reference = DagView::fromDag(scene.dag);
    compareViews(*reference, *view, scene, lod, 90 + lod);
  }
}

TEST(ViewEncodings, DamagedCompactFilesGiveWrongAnswersNeverBadReads) {
  for (NodeEncoding e : {NodeEncoding::kCompact, NodeEncoding::kSymmetric,
                         NodeEncoding::kCompactCross, NodeEncoding::kSymmetricCross}) {
    SCOPED_TRACE(encodingName(e));
    const bool cross = e == NodeEncoding::kCompactCross || e == NodeEncoding::kSymmetricCross;
    const ViewScene scene =
        cross ? testing::selfSimilarViewScene(77, 6, 13) : testing::randomViewScene(77, 6);
    const std::vector<uint8_t> bytes = testing::encodedFile(scene.dag, e, SectionCompression::kRaw);
    auto info = decodeFileInfo(bytes.data(), bytes.size());
    ASSERT_TRUE(info);
    const SectionInfo* nodes = info->section("XNOD");
    Rng rng(5);
    int opened = 0;
    for (int trial = 0; trial < 300; ++trial) {
      std::vector<uint8_t> b = bytes;
      const int flips = 1 + static_cast<int>(rng.below(8));
      for (int k = 0; k < flips; ++k) {
        const size_t at =
            static_cast<size_t>(nodes->offset + rng.below(static_cast<uint32_t>(nodes->rawLength)));
        b[at] = static_cast<uint8_t>(rng.below(256));
      }
      if (openAndQuery(b, scene, rng)) ++opened;
    }
    EXPECT_GT(opened, 100);
  }
}

TEST(ViewEncodings, HostileCrossLevelEntriesGiveWrongAnswersNeverBadReads) {
  // Entries anywhere (each height's still ascending, so the file opens):
  // pointers through them land anywhere in a height, or past its end.
  for (NodeEncoding e : {NodeEncoding::kCompactCross, NodeEncoding::kSymmetricCross}) {
    SCOPED_TRACE(encodingName(e));
    const ViewScene scene = testing::selfSimilarViewScene(9, 6, 5);
    const std::vector<uint8_t> bytes = testing::encodedFile(scene.dag, e, SectionCompression::kRaw);
    const test::RawFile raw = test::parseRaw(bytes);
    const std::vector<uint8_t> xcrl = test::payloadOf(raw.sections[raw.indexOf("XCRL")]);
    const uint32_t heights = test::getLE32(xcrl, 0);
    Rng rng(17);
    int opened = 0;
    for (int trial = 0; trial < 200; ++trial) {
      std::vector<uint8_t> x = xcrl;
      size_t at = 8 + 4 * size_t{heights};
      for (uint32_t k = 0; k < heights; ++k) {
        const uint32_t n = test::getLE32(x, 8 + 4 * k);
        std::set<uint32_t> values;
        while (values.size() < n) {
          values.insert(trial % 2 == 0 ? rng.below(64) : rng.below(1u << 20));
        }
        for (uint32_t v : values) {
          test::putLE32(x, at, v);
          at += 4;
        }
      }
      test::RawFile damaged = raw;
      test::setRawPayload(damaged.sections[damaged.indexOf("XCRL")], x);
      const std::vector<uint8_t> b = test::assembleRaw(damaged);
      if (!openAndQuery(b, scene, rng)) continue;
      ++opened;
      // The whole-file decoder rejects what the view reads without checking.
      EXPECT_FALSE(decodeFile(b.data(), b.size()));
    }
    EXPECT_GT(opened, 150);
  }
}

}  // namespace
}  // namespace lsvdag
