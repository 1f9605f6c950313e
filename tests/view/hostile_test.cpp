// DagView on hostile input: NODE words with random values and pointers out of
// range, into the wrong height or to the node itself (raw and zstd), resealed
// LVLS damage, truncated files, damaged headers. A view must fail cleanly at
// open or answer (possibly wrongly) without reading outside its words; run
// under AddressSanitizer, the in-memory views sit in buffers of exactly the
// file's size.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "core/checksum.h"
#include "format/zstd_codec.h"
#include "lsvdag/format.h"
#include "lsvdag/view.h"
#include "support/test_support.h"
#include "view/view_reference.h"

namespace lsvdag {
namespace {

using testing::Rng;
using testing::TempDir;
using testing::ViewScene;

uint32_t get32(const std::vector<uint8_t>& b, uint64_t at) {
  return static_cast<uint32_t>(b[at]) | static_cast<uint32_t>(b[at + 1]) << 8 |
         static_cast<uint32_t>(b[at + 2]) << 16 | static_cast<uint32_t>(b[at + 3]) << 24;
}
uint64_t get64(const std::vector<uint8_t>& b, uint64_t at) {
  return uint64_t{get32(b, at)} | uint64_t{get32(b, at + 4)} << 32;
}
void put32(std::vector<uint8_t>& b, uint64_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<uint8_t>(v >> (8 * i));
}
void put64(std::vector<uint8_t>& b, uint64_t at, uint64_t v) {
  put32(b, at, static_cast<uint32_t>(v));
  put32(b, at + 4, static_cast<uint32_t>(v >> 32));
}

// Where things are in a valid raw file, from the spec's layout.
struct Layout {
  FileInfo info;
  size_t nodeIndex = 0;  // TOC entry of NODE
  uint64_t nodeAt = 0;   // byte offset of NODE
  uint64_t words = 0;
  std::vector<uint64_t> headers;   // word index of every interior node
  std::vector<uint64_t> pointers;  // word index of every child pointer
};

Layout layoutOf(const std::vector<uint8_t>& bytes) {
  Layout l;
  auto info = decodeFileInfo(bytes.data(), bytes.size());
  EXPECT_TRUE(info) << info.status().toString();
  if (!info) return l;
  l.info = *info;
  for (size_t i = 0; i < l.info.sections.size(); ++i) {
    if (l.info.sections[i].tag == "NODE") l.nodeIndex = i;
  }
  const SectionInfo& s = l.info.sections[l.nodeIndex];
  l.nodeAt = s.offset;
  l.words = s.rawLength / 4;
  for (const LevelInfo& lv : l.info.heights) {
    if (lv.height == 2) continue;
    uint64_t w = lv.wordOffset;
    for (uint32_t i = 0; i < lv.nodeCount; ++i) {
      l.headers.push_back(w);
      const int k = __builtin_popcount(get32(bytes, l.nodeAt + 4 * w) & 0xFFu);
      for (int c = 1; c <= k; ++c) {
        l.pointers.push_back(w + static_cast<uint64_t>(c));
      }
      w += 1 + static_cast<uint64_t>(k);
    }
  }
  return l;
}

// Recomputes the checksum of TOC entry `index` and the header checksum.
void reseal(std::vector<uint8_t>& b, size_t index) {
  const uint64_t entry = 32 + 40 * index;
  const uint64_t at = get64(b, entry + 8), len = get64(b, entry + 16);
  put64(b, entry + 32, xxh64(b.data() + at, static_cast<size_t>(len)));
  const uint32_t headerSize = get32(b, 12);
  put64(b, headerSize - 8, xxh64(b.data(), headerSize - 8));
}

// The file with NODE's words replaced by `words` (the same count), stored as
// a zstd frame; NODE is the last section of the library's files.
std::vector<uint8_t> withZstdNodes(const std::vector<uint8_t>& file, const Layout& l,
                                   const std::vector<uint8_t>& nodeBytes) {
  auto z = detail::zstdCompress(nodeBytes.data(), nodeBytes.size(), 3);
  EXPECT_TRUE(z);
  std::vector<uint8_t> b(file.begin(), file.begin() + static_cast<std::ptrdiff_t>(l.nodeAt));
  b.insert(b.end(), z->begin(), z->end());
  while (b.size() % 8 != 0) b.push_back(0);
  const uint64_t entry = 32 + 40 * l.nodeIndex;
  put32(b, entry + 4, get32(b, entry + 4) | 1u << 4);  // compression method 1
  put64(b, entry + 16, z->size());
  put64(b, 24, b.size());
  reseal(b, l.nodeIndex);
  return b;
}

// Every query at every lod; the answers must at least agree with each other.
void exercise(const DagView& v, const ViewScene& scene, Rng& rng) {
  const int L = v.levels();
  const uint32_t n = 1u << L;
  for (int lod = 0; lod <= L; ++lod) {
    const int H = std::max(lod, v.finestLod());
    const uint32_t cells = 1u << (L - H);
    uint64_t solid = 0;
    for (uint32_t z = 0; z < cells; ++z)
      for (uint32_t y = 0; y < cells; ++y)
        for (uint32_t x = 0; x < cells; ++x) solid += v.contains(x << H, y << H, z << H, lod);
    uint64_t visited = 0;
    size_t notSolid = 0, outsideBox = 0;
    const VoxelBox bounds = v.occupiedBox(lod);
    v.forEachInBox(
        {0, 0, 0}, {n, n, n},
        [&](const std::array<uint32_t, 3>& c) {
          ++visited;
          notSolid += !v.contains(c[0] << H, c[1] << H, c[2] << H, lod);
          for (int a = 0; a < 3; ++a) {
            outsideBox += (c[a] << H) < bounds.lo[a] || (c[a] << H) >= bounds.hi[a];
          }
        },
        lod);
    EXPECT_EQ(outsideBox, 0u);
    // Reference counts and the nodes of hits: any answer, read in bounds.
    const int g = std::max({2, lod, v.finestLod() + 1});
    if (g <= L) {
      EXPECT_TRUE(v.referenceCounts(g));
      (void)v.nodeAt(rng.below(n), rng.below(n), rng.below(n), g);
    }
    EXPECT_EQ(v.countInBox({0, 0, 0}, {n, n, n}, lod), solid);
    EXPECT_EQ(visited, solid);
    EXPECT_EQ(notSolid, 0u);
    for (int i = 0; i < 4; ++i) {
      const std::array<uint32_t, 3> lo{rng.below(n), rng.below(n), rng.below(n)};
      const std::array<uint32_t, 3> hi{lo[0] + rng.below(n), lo[1] + rng.below(n),
                                       lo[2] + rng.below(n)};
      uint64_t inBox = 0;
      v.forEachInBox(
          lo, hi, [&](const std::array<uint32_t, 3>&) { ++inBox; }, lod);
      EXPECT_EQ(v.countInBox(lo, hi, lod), inBox);
    }
    for (const Ray& r : testing::randomRays(rng, scene, 40)) {
      const RayHit h = v.castRay(r, lod);
      if (!h.hit) continue;
      EXPECT_TRUE(h.t >= r.tMin && h.t <= r.tMax) << h.t;
      EXPECT_TRUE(v.contains(h.cell[0] << H, h.cell[1] << H, h.cell[2] << H, lod));
    }
  }
}

// A buffer of exactly `b.size()` bytes, so that a read past its end is caught.
std::vector<uint8_t> exact(const std::vector<uint8_t>& b) { return {b.begin(), b.end()}; }

class Hostile : public ::testing::Test {
 protected:
  void SetUp() override {
    scene_ = testing::randomViewScene(4242, 5);
    auto b = encodeFile(scene_.dag, {});
    ASSERT_TRUE(b) << b.status().toString();
    file_ = *b;
    layout_ = layoutOf(file_);
    ASSERT_FALSE(layout_.pointers.empty());
  }

  // One random damage of the NODE words of `b`.
  void damage(std::vector<uint8_t>& b, Rng& rng) const {
    const Layout& l = layout_;
    auto at = [&](uint64_t w) { return l.nodeAt + 4 * w; };
    const uint64_t leafBegin = l.info.heights.back().wordOffset;
    switch (rng.below(5)) {
      case 0:  // any word, any value
        put32(b, at(rng.below(static_cast<uint32_t>(l.words))), static_cast<uint32_t>(rng.next()));
        break;
      case 1:
      case 2: {  // a pointer
        const size_t p = rng.below(static_cast<uint32_t>(l.pointers.size()));
        const uint64_t w = l.pointers[p];
        uint64_t self = 0;
        for (uint64_t hdr : l.headers) {
          if (hdr < w) self = hdr;
        }
        const uint64_t targets[] = {0xFFFFFFFFu,
                                    l.words,
                                    l.words - 1,
                                    l.words - 2,
                                    0,
                                    self,
                                    w,
                                    self + 1,
                                    leafBegin - 1,
                                    leafBegin + 1,
                                    rng.below(static_cast<uint32_t>(l.words)),
                                    l.headers[rng.below(static_cast<uint32_t>(l.headers.size()))]};
        put32(b, at(w),
              static_cast<uint32_t>(targets[rng.below(static_cast<uint32_t>(std::size(targets)))]));
        break;
      }
      case 3: {  // a header: every mask bit, none, or random
        const uint64_t w = l.headers[rng.below(static_cast<uint32_t>(l.headers.size()))];
        const uint32_t values[] = {0xFFu, 0u, static_cast<uint32_t>(rng.next()), 0x80u, 0x01u};
        put32(b, at(w), values[rng.below(static_cast<uint32_t>(std::size(values)))]);
        break;
      }
      default: {  // the last words, so that nodes would run past the end
        const uint64_t w = l.words - 1 - rng.below(4);
        put32(b, at(w), rng.below(2) ? 0xFFu : static_cast<uint32_t>(rng.next()));
        break;
      }
    }
  }

  ViewScene scene_;
  std::vector<uint8_t> file_;
  Layout layout_;
};

TEST_F(Hostile, DamagedNodeWordsNeverReadOutOfBounds) {
  Rng rng(1);
  TempDir dir;
  const uint64_t nodeEnd = layout_.nodeAt + 4 * layout_.words;
  for (int round = 0; round < 160; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    std::vector<uint8_t> b = file_;
    const int edits = round % 4 == 0 ? 1 + static_cast<int>(rng.below(12)) : 1;
    for (int e = 0; e < edits; ++e) damage(b, rng);
    if (round == 7) {
      for (uint64_t i = layout_.nodeAt; i < nodeEnd; ++i) b[i] = static_cast<uint8_t>(rng.next());
    }
    ViewOptions opt;
    opt.lod = round % 3 == 0 ? static_cast<int>(rng.below(4)) : 0;
    // The view does not read NODE at open: damage there is found by no one.
    auto view = DagView::fromEncoded(exact(b), opt, "hostile.lsvdag");
    ASSERT_TRUE(view) << view.status().toString();
    exercise(*view, scene_, rng);
    // The same words decoded from zstd.
    const std::vector<uint8_t> words(b.begin() + static_cast<std::ptrdiff_t>(layout_.nodeAt),
                                     b.begin() + static_cast<std::ptrdiff_t>(nodeEnd));
    auto zview = DagView::fromEncoded(exact(withZstdNodes(b, layout_, words)), opt, "z.lsvdag");
    ASSERT_TRUE(zview) << zview.status().toString();
    exercise(*zview, scene_, rng);
    if (round % 10 == 0) {
      const std::string path = dir.file("hostile.lsvdag");
      std::ofstream(path, std::ios::binary | std::ios::trunc)
          .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
      auto mapped = DagView::openFile(path, opt);
      ASSERT_TRUE(mapped) << mapped.status().toString();
      EXPECT_TRUE(mapped->mapped());
      exercise(*mapped, scene_, rng);
    }
  }
}

TEST_F(Hostile, ResealedLevelTableDamageFailsAtOpenOrIsSafe) {
  Rng rng(2);
  size_t index = 0;
  for (size_t i = 0; i < layout_.info.sections.size(); ++i) {
    if (layout_.info.sections[i].tag == "LVLS") index = i;
  }
  const SectionInfo& s = layout_.info.sections[index];
  size_t opened = 0;
  for (int round = 0; round < 300; ++round) {
    std::vector<uint8_t> b = file_;
    const uint64_t at = s.offset + rng.below(static_cast<uint32_t>(s.storedLength));
    b[at] = static_cast<uint8_t>(b[at] ^ (1u + rng.below(255)));
    reseal(b, index);
    auto view = DagView::fromEncoded(exact(b));
    if (!view) {
      EXPECT_EQ(view.status().code(), StatusCode::kCorruptFile) << view.status().toString();
      continue;
    }
    ++opened;
    exercise(*view, scene_, rng);
  }
  EXPECT_LT(opened, 300u);
}

TEST_F(Hostile, EveryTruncatedFileFailsAtOpen) {
  TempDir dir;
  for (size_t size = 0; size < file_.size(); ++size) {
    const std::vector<uint8_t> b(file_.begin(), file_.begin() + static_cast<std::ptrdiff_t>(size));
    auto view = DagView::fromEncoded(b, {}, "cut.lsvdag");
    ASSERT_FALSE(view) << size;
    const StatusCode c = view.status().code();
    EXPECT_TRUE(c == StatusCode::kCorruptFile || c == StatusCode::kUnsupportedFormat)
        << size << ": " << view.status().toString();
    if (size % 97 == 0) {
      const std::string path = dir.file("cut.lsvdag");
      std::ofstream(path, std::ios::binary | std::ios::trunc)
          .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
      auto mapped = DagView::openFile(path);
      ASSERT_FALSE(mapped) << size;
      EXPECT_EQ(mapped.status().code(), c) << mapped.status().toString();
      EXPECT_NE(mapped.status().message().find(path), std::string::npos);
    }
  }
}

TEST_F(Hostile, DamagedHeaderGridOrLevelsFailAtOpen) {
  Rng rng(3);
  // Every byte the header checksum or a section checksum covers, except NODE.
  std::vector<uint64_t> covered;
  for (uint64_t i = 0; i < get32(file_, 12); ++i) covered.push_back(i);
  for (const SectionInfo& s : layout_.info.sections) {
    if (s.tag == "NODE") continue;
    for (uint64_t i = s.offset; i < s.offset + s.storedLength; ++i) covered.push_back(i);
  }
  for (uint64_t at : covered) {
    std::vector<uint8_t> b = file_;
    b[at] = static_cast<uint8_t>(b[at] ^ (1u + rng.below(255)));
    auto view = DagView::fromEncoded(exact(b));
    ASSERT_FALSE(view) << "byte " << at;
    const StatusCode c = view.status().code();
    EXPECT_TRUE(c == StatusCode::kCorruptFile || c == StatusCode::kUnsupportedFormat)
        << view.status().toString();
  }
  // A damaged zstd frame fails at open too.
  const std::vector<uint8_t> words(
      file_.begin() + static_cast<std::ptrdiff_t>(layout_.nodeAt),
      file_.begin() + static_cast<std::ptrdiff_t>(layout_.nodeAt + 4 * layout_.words));
  std::vector<uint8_t> z = withZstdNodes(file_, layout_, words);
  ASSERT_TRUE(DagView::fromEncoded(z));
  for (ViewOptions opt : {ViewOptions{0}, ViewOptions{3}}) {
    std::vector<uint8_t> cut = z;
    const uint64_t entry = 32 + 40 * layout_.nodeIndex;
    put64(cut, entry + 16, 6);  // only the frame header
    reseal(cut, layout_.nodeIndex);
    auto view = DagView::fromEncoded(exact(cut), opt);
    ASSERT_FALSE(view);
    EXPECT_EQ(view.status().code(), StatusCode::kCorruptFile) << view.status().toString();
  }
}

}  // namespace
}  // namespace lsvdag

namespace lsvdag {
namespace {

// Rays from outside the scene's cube towards points inside it.
std::vector<Ray> raysInto(const DagView& view, int count) {
  const double side = static_cast<double>(uint64_t{1} << view.levels());
  std::vector<Ray> rays;
  testing::Rng rng(7);
  for (int i = 0; i < count; ++i) {
    Ray r;
    r.origin = {-0.25 * side, 1.1 * side, -0.5 * side};
    const double to[3] = {side * (rng.below(1000) + 0.5) / 1000.0,
                          side * (rng.below(1000) + 0.5) / 1000.0,
                          side * (rng.below(1000) + 0.5) / 1000.0};
    for (int a = 0; a < 3; ++a) r.direction[static_cast<size_t>(a)] = to[a] - r.origin[a];
    rays.push_back(r);
  }
  return rays;
}

// A leaf word of zero (a leaf without voxels) is in no valid file: a ray
// that meets one stops there, marked corrupt, instead of searching a scene
// that such leaves have hollowed out (an hour of rendering for one picture).
TEST(HostileNodes, ARayThatMeetsAnEmptyLeafStopsAsCorrupt) {
  auto hollow = DagView::openFile(LSVDAG_HOSTILE_DIR "/hollow-L20-zero-leaf.lsvdag");
  ASSERT_TRUE(hollow) << hollow.status().toString();
  auto valid = DagView::openFile(LSVDAG_HOSTILE_DIR "/lattice-L20-valid.lsvdag");
  ASSERT_TRUE(valid) << valid.status().toString();
  const std::vector<Ray> rays = raysInto(*hollow, 256);
  std::vector<RayHit> hits(rays.size()), validHits(rays.size());
  hollow->castRays(rays.data(), rays.size(), hits.data());
  valid->castRays(rays.data(), rays.size(), validHits.data());
  int corrupt = 0, hit = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    EXPECT_FALSE(validHits[i].corrupt);
    hit += validHits[i].hit ? 1 : 0;
    if (hits[i].corrupt) {
      EXPECT_FALSE(hits[i].hit);
      ++corrupt;
    }
  }
  EXPECT_GT(hit, 0);
  EXPECT_GT(corrupt, 0);
}

// An interior node without children (mask 0) is corrupt wherever a ray meets it.
TEST(HostileNodes, ARayThatMeetsAChildlessNodeStopsAsCorrupt) {
  auto encoded = encodeFile(testing::handDag(), {});
  ASSERT_TRUE(encoded) << encoded.status().toString();
  std::vector<uint8_t> bytes = *encoded;
  auto info = decodeFileInfo(bytes.data(), bytes.size());
  ASSERT_TRUE(info);
  uint64_t nodeAt = 0;
  for (const auto& s : info->sections) {
    if (s.tag == "NODE") nodeAt = s.offset;
  }
  ASSERT_NE(nodeAt, 0u);
  // Word 0 is the root's header: its child mask in the low byte.
  bytes[nodeAt] = 0;
  auto view = DagView::fromEncoded(bytes, {}, "childless.lsvdag");
  ASSERT_TRUE(view) << view.status().toString();
  const std::vector<Ray> rays = raysInto(*view, 16);
  for (const Ray& r : rays) {
    const RayHit h = view->castRay(r);
    EXPECT_TRUE(h.corrupt);
    EXPECT_FALSE(h.hit);
  }
}

}  // namespace
}  // namespace lsvdag
