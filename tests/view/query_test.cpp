// DagView point and box queries at every level of detail against a dense
// max-pooled reference grid, over every way of making a view; ViewOptions::lod
// and the prefix of NODE it serves; zero copy; open errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "lsvdag/format.h"
#include "lsvdag/view.h"
#include "support/test_support.h"
#include "view/view_reference.h"

namespace lsvdag {
namespace {

using ::testing::HasSubstr;
using testing::PooledGrid;
using testing::Rng;
using testing::TempDir;
using testing::ViewScene;
using testing::Voxel;

std::vector<uint8_t> readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
}

void writeAll(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << path;
}

std::string writeScene(const TempDir& dir, const std::string& name, const Dag& dag,
                       SectionCompression compression) {
  WriteOptions w;
  w.nodeCompression = compression;
  const std::string path = dir.file(name);
  const Status s = writeFile(path, dag, {}, w);
  EXPECT_TRUE(s.isOk()) << s.toString();
  return path;
}

// Every kind of view of `scene`, at finest level of detail `lod`.
std::vector<std::pair<std::string, DagView>> allViews(const ViewScene& scene, const TempDir& dir,
                                                      int lod) {
  std::vector<std::pair<std::string, DagView>> views;
  ViewOptions opt;
  opt.lod = lod;
  if (lod == 0) {
    auto v = DagView::fromDag(scene.dag);
    EXPECT_TRUE(v) << v.status().toString();
    if (v) views.emplace_back("fromDag", std::move(v).value());
  }
  for (SectionCompression c : {SectionCompression::kRaw, SectionCompression::kZstd}) {
    const bool zstd = c == SectionCompression::kZstd;
    const std::string path = writeScene(dir, zstd ? "z.lsvdag" : "r.lsvdag", scene.dag, c);
    auto v = DagView::openFile(path, opt);
    EXPECT_TRUE(v) << v.status().toString();
    if (v) views.emplace_back(zstd ? "zstd file" : "raw file", std::move(v).value());
    auto m = DagView::fromEncoded(readAll(path), opt, path);
    EXPECT_TRUE(m) << m.status().toString();
    if (m) views.emplace_back(zstd ? "zstd memory" : "raw memory", std::move(m).value());
  }
  return views;
}

std::string str(const Voxel& v) {
  return "(" + std::to_string(v[0]) + "," + std::to_string(v[1]) + "," + std::to_string(v[2]) + ")";
}

// contains, countInBox and forEachInBox at every lod (and out-of-range lods)
// equal the reference grids; `finest` is the view's finest lod.
void checkQueries(const DagView& view, const ViewScene& scene, int finest, uint64_t seed) {
  const int L = scene.levels;
  const uint32_t n = 1u << L;
  ASSERT_EQ(view.levels(), L);
  ASSERT_EQ(view.finestLod(), finest);
  EXPECT_EQ(view.voxelCount(), scene.voxels.size());
  std::vector<std::unique_ptr<PooledGrid>> grids;
  for (int h = 0; h <= L; ++h) grids.push_back(std::make_unique<PooledGrid>(L, scene.voxels, h));
  Rng rng(seed);
  for (int q = -1; q <= L + 1; ++q) {
    SCOPED_TRACE("query lod " + std::to_string(q));
    const PooledGrid& g = *grids[static_cast<size_t>(std::clamp(q, finest, L))];
    const int H = g.lod();
    // contains: every voxel of small scenes, a sample of larger ones.
    std::vector<Voxel> points;
    if (L <= 5) {
      for (uint32_t z = 0; z < n; ++z)
        for (uint32_t y = 0; y < n; ++y)
          for (uint32_t x = 0; x < n; ++x) points.push_back({x, y, z});
    } else {
      points = scene.voxels;
      for (int i = 0; i < 20000; ++i) points.push_back({rng.below(n), rng.below(n), rng.below(n)});
    }
    size_t wrong = 0;
    std::string first;
    for (const Voxel& p : points) {
      const bool expected = g.solid(p[0] >> H, p[1] >> H, p[2] >> H);
      if (view.contains(p[0], p[1], p[2], q) != expected) {
        if (wrong++ == 0) first = str(p) + " expected " + (expected ? "solid" : "empty");
      }
    }
    EXPECT_EQ(wrong, 0u) << "first: " << first;
    for (const Voxel& p : std::vector<Voxel>{{n, 0, 0}, {0, n, 0}, {0, 0, n}, {UINT32_MAX, 0, 0}}) {
      EXPECT_FALSE(view.contains(p[0], p[1], p[2], q)) << str(p);
    }
    // Boxes: random, empty, inverted, clipped at the scene's end, the whole scene.
    std::vector<std::pair<Voxel, Voxel>> boxes = {{{0, 0, 0}, {n, n, n}},
                                                  {{0, 0, 0}, {UINT32_MAX, UINT32_MAX, UINT32_MAX}},
                                                  {{3, 3, 3}, {3, 9, 9}},
                                                  {{5, 1, 1}, {2, 7, 7}},
                                                  {{n, 0, 0}, {n + 5, n, n}}};
    for (int i = 0; i < 40; ++i) {
      Voxel lo{}, hi{};
      for (int a = 0; a < 3; ++a) {
        lo[a] = rng.below(n + 2);
        hi[a] = rng.below(4) == 0 ? rng.below(n + 4) : lo[a] + 1 + rng.below(n / 2 + 1);
      }
      boxes.push_back({lo, hi});
    }
    for (size_t b = 0; b < boxes.size(); ++b) {
      const auto& [lo, hi] = boxes[b];
      const std::vector<Voxel> expected = g.cellsInBox(lo, hi);
      EXPECT_EQ(view.countInBox(lo, hi, q), expected.size()) << str(lo) << " " << str(hi);
      if (b % 3 == 0) {
        std::vector<Voxel> visited;
        view.forEachInBox(
            lo, hi, [&](const std::array<uint32_t, 3>& c) { visited.push_back(c); }, q);
        EXPECT_EQ(visited, expected) << str(lo) << " " << str(hi);
      }
    }
  }
}

TEST(ViewQueries, EveryLodMatchesTheReferenceOverEveryKindOfView) {
  for (int L = 3; L <= 6; ++L) {
    for (uint64_t seed : {1, 2}) {
      SCOPED_TRACE("L " + std::to_string(L) + " seed " + std::to_string(seed));
      const ViewScene scene = testing::randomViewScene(100 * seed + L, L);
      ASSERT_FALSE(scene.dag.empty());
      TempDir dir;
      auto views = allViews(scene, dir, 0);
      ASSERT_EQ(views.size(), 5u);
      for (const auto& [name, view] : views) {
        SCOPED_TRACE(name);
        checkQueries(view, scene, 0, seed);
      }
    }
  }
}

uint64_t prefixBytes(const FileInfo& info, int lod) {
  uint64_t words = 0;
  for (const LevelInfo& lv : info.heights) {
    if (lv.height >= std::max(lod + 1, 2)) words += lv.wordCount;
  }
  return 4 * words;
}

TEST(ViewQueries, FinestLodServesAPrefixOfTheNodeWords) {
  for (int L : {4, 6}) {
    const ViewScene scene = testing::randomViewScene(7 + L, L);
    TempDir dir;
    const std::string raw = writeScene(dir, "r.lsvdag", scene.dag, SectionCompression::kRaw);
    auto info = readFileInfo(raw);
    ASSERT_TRUE(info) << info.status().toString();
    for (int F = 0; F <= L; ++F) {
      SCOPED_TRACE("L " + std::to_string(L) + " finest lod " + std::to_string(F));
      const uint64_t prefix = prefixBytes(*info, F);
      for (const auto& [name, view] : allViews(scene, dir, F)) {
        SCOPED_TRACE(name);
        EXPECT_EQ(view.nodeBytes(), prefix);
        EXPECT_EQ(view.mapped(), name == "raw file");
        checkQueries(view, scene, F, 50 + static_cast<uint64_t>(F));
      }
      // The words past the prefix are never read: garbage there changes nothing.
      const SectionInfo* node = info->section("NODE");
      ASSERT_NE(node, nullptr);
      std::vector<uint8_t> bytes = readAll(raw);
      for (uint64_t i = node->offset + prefix; i < node->offset + node->storedLength; ++i) {
        bytes[i] = static_cast<uint8_t>(0xA5 ^ i);
      }
      const std::string damaged = dir.file("tail.lsvdag");
      writeAll(damaged, bytes);
      ViewOptions opt;
      opt.lod = F;
      auto view = DagView::openFile(damaged, opt);
      ASSERT_TRUE(view) << view.status().toString();
      checkQueries(*view, scene, F, 90 + static_cast<uint64_t>(F));
    }
  }
}

TEST(ViewFiles, RawFilesAreMappedNotCopied) {
  const ViewScene scene = testing::randomViewScene(3, 5);
  TempDir dir;
  for (SectionCompression c : {SectionCompression::kRaw, SectionCompression::kZstd}) {
    const std::string path = writeScene(dir, "s.lsvdag", scene.dag, c);
    auto info = readFileInfo(path);
    ASSERT_TRUE(info);
    auto view = DagView::openFile(path);
    ASSERT_TRUE(view) << view.status().toString();
    EXPECT_EQ(view->mapped(), c == SectionCompression::kRaw);
    EXPECT_EQ(view->nodeBytes(), info->section("NODE")->rawLength);
    EXPECT_EQ(view->nodeBytes(), 4 * info->nodeWords());
  }
  auto fromDag = DagView::fromDag(scene.dag);
  ASSERT_TRUE(fromDag);
  EXPECT_FALSE(fromDag->mapped());
  EXPECT_EQ(fromDag->nodeBytes(), dagSizes(scene.dag).svdagBytes());
}

TEST(ViewFiles, TransformAndCounts) {
  ViewScene scene = testing::randomViewScene(4, 4);
  scene.dag.transform.origin[0] = 1.5;
  scene.dag.transform.origin[1] = -2.0;
  scene.dag.transform.origin[2] = 10.0;
  scene.dag.transform.voxelSize = 0.25;
  auto view = DagView::fromDag(scene.dag);
  ASSERT_TRUE(view);
  EXPECT_EQ(view->levels(), 4);
  EXPECT_EQ(view->finestLod(), 0);
  EXPECT_EQ(view->voxelCount(), scene.voxels.size());
  EXPECT_EQ(view->transform().voxelSize, 0.25);
  const std::array<double, 3> w = view->voxelToWorld({4, 8, 2});
  EXPECT_DOUBLE_EQ(w[0], 2.5);
  EXPECT_DOUBLE_EQ(w[1], 0.0);
  EXPECT_DOUBLE_EQ(w[2], 10.5);
  const std::array<double, 3> v = view->worldToVoxel(w);
  EXPECT_DOUBLE_EQ(v[0], 4);
  EXPECT_DOUBLE_EQ(v[1], 8);
  EXPECT_DOUBLE_EQ(v[2], 2);
  // A moved view keeps answering.
  DagView moved = std::move(view).value();
  EXPECT_EQ(moved.voxelCount(), scene.voxels.size());
  EXPECT_EQ(moved.countInBox({0, 0, 0}, {16, 16, 16}), scene.voxels.size());
}

TEST(ViewFiles, OpenErrorsNameThePath) {
  TempDir dir;
  const std::string missing = dir.file("missing.lsvdag");
  auto a = DagView::openFile(missing);
  ASSERT_FALSE(a);
  EXPECT_EQ(a.status().code(), StatusCode::kIoError);
  EXPECT_THAT(a.status().message(), HasSubstr(missing));

  auto b = DagView::openFile(dir.path());
  ASSERT_FALSE(b);
  EXPECT_EQ(b.status().code(), StatusCode::kIoError);
  EXPECT_THAT(b.status().message(), HasSubstr(dir.path()));
  EXPECT_THAT(b.status().message(), HasSubstr("directory"));

  // An empty file is readable but not a valid file: the code readFileInfo() gives.
  const std::string empty = dir.write("empty.lsvdag", "");
  auto c = DagView::openFile(empty);
  ASSERT_FALSE(c);
  EXPECT_EQ(c.status().code(), StatusCode::kCorruptFile);
  EXPECT_EQ(c.status().code(), readFileInfo(empty).status().code());
  EXPECT_THAT(c.status().message(), HasSubstr(empty));
  EXPECT_THAT(c.status().message(), HasSubstr("empty"));

  const std::string text = dir.write("text.lsvdag", "solid cube\nfacet normal 0 0 1\n");
  auto d = DagView::openFile(text);
  ASSERT_FALSE(d);
  EXPECT_EQ(d.status().code(), StatusCode::kUnsupportedFormat);
  EXPECT_THAT(d.status().message(), HasSubstr(text));

  auto e = DagView::fromEncoded({1, 2, 3}, {}, "bytes.lsvdag");
  ASSERT_FALSE(e);
  EXPECT_EQ(e.status().code(), StatusCode::kUnsupportedFormat);
  EXPECT_THAT(e.status().message(), HasSubstr("bytes.lsvdag"));
}

TEST(ViewFiles, OptionsAndDagsOutOfRange) {
  const ViewScene scene = testing::randomViewScene(5, 4);
  TempDir dir;
  const std::string path = writeScene(dir, "s.lsvdag", scene.dag, SectionCompression::kRaw);
  for (int lod : {-1, 5, 21, 1000}) {
    ViewOptions opt;
    opt.lod = lod;
    auto v = DagView::openFile(path, opt);
    ASSERT_FALSE(v) << lod;
    EXPECT_EQ(v.status().code(), StatusCode::kInvalidArgument) << lod;
  }
  ViewOptions top;
  top.lod = 4;
  auto v = DagView::openFile(path, top);
  ASSERT_TRUE(v) << v.status().toString();
  EXPECT_EQ(v->nodeBytes(), 0u);
  EXPECT_TRUE(v->contains(0, 0, 0));
  EXPECT_EQ(v->countInBox({0, 0, 0}, {1, 1, 1}, 0), 1u);

  Dag empty;
  empty.levels = 4;
  empty.interior.resize(2);
  auto e = DagView::fromDag(empty);
  ASSERT_FALSE(e);
  EXPECT_EQ(e.status().code(), StatusCode::kInvalidArgument);

  Dag bad = scene.dag;
  bad.leaves[0] = 0;
  auto b = DagView::fromDag(bad);
  ASSERT_FALSE(b);
  EXPECT_EQ(b.status().code(), StatusCode::kInvalidArgument);

  Dag dangling = scene.dag;
  dangling.level(3).children[0] = static_cast<uint32_t>(dangling.leaves.size());
  auto d = DagView::fromDag(dangling);
  ASSERT_FALSE(d);
  EXPECT_EQ(d.status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace lsvdag
