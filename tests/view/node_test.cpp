// DagView::occupiedBox(), nodeAt(), referenceCounts() and the node of each
// hit of castRays(): against references computed from the voxels alone, over
// a Dag, raw and zstd files and every node encoding.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "lsvdag/encoding.h"
#include "lsvdag/format.h"
#include "lsvdag/view.h"
#include "support/test_support.h"
#include "view/view_reference.h"

namespace lsvdag {
namespace {

using testing::Rng;
using testing::ViewScene;
using testing::Voxel;

// Every kind of view of `dag` at finest lod 0: fromDag, then each encoding raw
// and zstd in memory.
std::vector<std::pair<std::string, DagView>> allViews(const Dag& dag) {
  std::vector<std::pair<std::string, DagView>> views;
  auto d = DagView::fromDag(dag);
  EXPECT_TRUE(d) << d.status().toString();
  if (d) views.emplace_back("fromDag", std::move(d).value());
  for (NodeEncoding e : kNodeEncodings) {
    for (SectionCompression c : {SectionCompression::kRaw, SectionCompression::kZstd}) {
      WriteOptions w;
      w.encoding = e;
      w.nodeCompression = c;
      auto bytes = encodeFile(dag, {}, w);
      EXPECT_TRUE(bytes) << bytes.status().toString();
      if (!bytes) continue;
      auto v = DagView::fromEncoded(std::move(bytes).value());
      EXPECT_TRUE(v) << v.status().toString();
      const std::string name =
          std::string(encodingName(e)) + (c == SectionCompression::kZstd ? " zstd" : " raw");
      if (v) views.emplace_back(name, std::move(v).value());
    }
  }
  return views;
}

bool symmetric(const std::string& viewName) {
  return viewName.find("symmetric") != std::string::npos;
}

// The voxels of each non-empty cube of height g, relative to its corner,
// sorted; keyed by the cube's corner.
std::map<Voxel, std::vector<Voxel>> cubes(const std::vector<Voxel>& voxels, int g) {
  std::map<Voxel, std::vector<Voxel>> out;
  const uint32_t mask = (1u << g) - 1;
  for (const Voxel& v : voxels) {
    out[{v[0] & ~mask, v[1] & ~mask, v[2] & ~mask}].push_back(
        {v[0] & mask, v[1] & mask, v[2] & mask});
  }
  for (auto& [corner, content] : out) std::sort(content.begin(), content.end());
  return out;
}

VoxelBox referenceBox(const std::vector<Voxel>& voxels, int lod) {
  VoxelBox b;
  if (voxels.empty()) return b;
  b.lo = {UINT32_MAX, UINT32_MAX, UINT32_MAX};
  for (const Voxel& v : voxels) {
    for (size_t a = 0; a < 3; ++a) {
      b.lo[a] = std::min(b.lo[a], v[a] >> lod << lod);
      b.hi[a] = std::max(b.hi[a], ((v[a] >> lod) + 1) << lod);
    }
  }
  return b;
}

std::vector<ViewScene> scenes() {
  std::vector<ViewScene> s;
  for (int L = 3; L <= 6; ++L) s.push_back(testing::randomViewScene(300 + L, L));
  // A lone voxel off the centre, and two far corners.
  for (const std::vector<Voxel>& v :
       {std::vector<Voxel>{{5, 9, 2}}, std::vector<Voxel>{{0, 31, 1}, {30, 2, 31}}}) {
    ViewScene one;
    one.levels = 5;
    one.voxels = v;
    one.dag = testing::buildFromVoxels(5, v);
    s.push_back(std::move(one));
  }
  return s;
}

TEST(ViewNodes, OccupiedBoxIsTheTightBoxOfTheSolidCellsAtEveryLod) {
  for (const ViewScene& scene : scenes()) {
    SCOPED_TRACE("L " + std::to_string(scene.levels) + ", " + std::to_string(scene.voxels.size()) +
                 " voxels");
    for (const auto& [name, view] : allViews(scene.dag)) {
      SCOPED_TRACE(name);
      for (int lod = 0; lod <= scene.levels + 1; ++lod) {
        const VoxelBox want = referenceBox(scene.voxels, std::min(lod, scene.levels));
        const VoxelBox got = view.occupiedBox(lod);
        EXPECT_EQ(got.lo, want.lo) << "lod " << lod;
        EXPECT_EQ(got.hi, want.hi) << "lod " << lod;
      }
    }
  }
}

TEST(ViewNodes, ReferenceCountsCountTheCubesOfEqualContent) {
  for (const ViewScene& scene : scenes()) {
    SCOPED_TRACE("L " + std::to_string(scene.levels));
    for (const auto& [name, view] : allViews(scene.dag)) {
      SCOPED_TRACE(name);
      for (int g = 2; g <= scene.levels; ++g) {
        SCOPED_TRACE("height " + std::to_string(g));
        auto counts = view.referenceCounts(g);
        ASSERT_TRUE(counts) << counts.status().toString();
        ASSERT_TRUE(
            std::is_sorted(counts->begin(), counts->end(),
                           [](const NodeCount& a, const NodeCount& b) { return a.node < b.node; }));
        auto countOf = [&](uint64_t node) -> uint64_t {
          auto it = std::lower_bound(counts->begin(), counts->end(), node,
                                     [](const NodeCount& c, uint64_t n) { return c.node < n; });
          return it != counts->end() && it->node == node ? it->count : 0;
        };
        const auto all = cubes(scene.voxels, g);
        std::map<std::vector<Voxel>, uint64_t> sameContent;
        for (const auto& [corner, content] : all) ++sameContent[content];
        std::map<uint64_t, std::vector<Voxel>> contentOf;
        uint64_t total = 0;
        for (const NodeCount& c : *counts) total += c.count;
        EXPECT_EQ(total, all.size());
        for (const auto& [corner, content] : all) {
          const uint64_t node = view.nodeAt(corner[0], corner[1], corner[2], g);
          ASSERT_NE(node, kNoNode);
          // Any voxel of the cube names the same node.
          const uint32_t last = (1u << g) - 1;
          EXPECT_EQ(view.nodeAt(corner[0] + last, corner[1], corner[2] + last, g), node);
          ASSERT_GT(countOf(node), 0u);
          if (symmetric(name)) continue;  // mirror images may share a node
          EXPECT_EQ(countOf(node), sameContent[content]);
          const auto [it, added] = contentOf.emplace(node, content);
          EXPECT_TRUE(added || it->second == content) << "one node, two contents";
        }
        if (!symmetric(name)) {
          EXPECT_EQ(contentOf.size(), counts->size());
        }
      }
      // The root occurs once; empty cubes and bad heights name no node.
      auto root = view.referenceCounts(scene.levels);
      ASSERT_TRUE(root);
      ASSERT_EQ(root->size(), 1u);
      EXPECT_EQ(root->front().count, 1u);
      for (int bad : {-1, 0, 1, scene.levels + 1}) {
        auto r = view.referenceCounts(bad);
        ASSERT_FALSE(r) << bad;
        EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
        EXPECT_EQ(view.nodeAt(0, 0, 0, bad), kNoNode);
      }
      const uint32_t side = 1u << scene.levels;
      EXPECT_EQ(view.nodeAt(side, 0, 0, scene.levels), kNoNode);
    }
  }
}

TEST(ViewNodes, EmptyCubesAndCoarseViewsNameNoNode) {
  const std::vector<Voxel> voxels = {{1, 1, 1}};
  const Dag dag = testing::buildFromVoxels(5, voxels);
  auto view = DagView::fromDag(dag);
  ASSERT_TRUE(view);
  EXPECT_NE(view->nodeAt(1, 1, 1, 2), kNoNode);
  EXPECT_EQ(view->nodeAt(20, 1, 1, 2), kNoNode);
  EXPECT_EQ(view->nodeAt(20, 20, 20, 4), kNoNode);
  auto bytes = encodeFile(dag, {}, {});
  ASSERT_TRUE(bytes);
  // A view of finest lod 3 serves heights 4 and 5 only.
  auto coarse = DagView::fromEncoded(*bytes, ViewOptions{3});
  ASSERT_TRUE(coarse);
  EXPECT_EQ(coarse->nodeAt(1, 1, 1, 3), kNoNode);
  EXPECT_NE(coarse->nodeAt(1, 1, 1, 4), kNoNode);
  EXPECT_FALSE(coarse->referenceCounts(3));
  EXPECT_TRUE(coarse->referenceCounts(4));
}

TEST(ViewNodes, CastRaysNamesTheNodeOfEachHit) {
  const ViewScene scene = testing::randomViewScene(42, 6);
  Rng rng(7);
  const std::vector<Ray> rays = testing::randomRays(rng, scene, 2000);
  for (const auto& [name, view] : allViews(scene.dag)) {
    SCOPED_TRACE(name);
    for (int lod = 0; lod <= 3; ++lod) {
      for (int g : {-1, 2, 3, 5, 6, 7}) {
        std::vector<RayHit> hits(rays.size()), plain(rays.size());
        RayCastOptions o;
        o.lod = lod;
        o.threads = 2;
        view.castRays(rays.data(), rays.size(), plain.data(), o);
        o.nodeHeight = g;
        view.castRays(rays.data(), rays.size(), hits.data(), o);
        int named = 0;
        for (size_t i = 0; i < rays.size(); ++i) {
          const RayHit& h = hits[i];
          ASSERT_EQ(h.hit, plain[i].hit);
          ASSERT_EQ(h.cell, plain[i].cell);
          EXPECT_EQ(plain[i].node, kNoNode);
          const bool served = g >= lod && g >= 2 && g <= 6;
          if (!h.hit || !served) {
            EXPECT_EQ(h.node, kNoNode) << "lod " << lod << " height " << g;
            continue;
          }
          EXPECT_EQ(h.node, view.nodeAt(h.cell[0] << lod, h.cell[1] << lod, h.cell[2] << lod, g));
          EXPECT_NE(h.node, kNoNode);
          ++named;
        }
        if (g >= lod && g >= 2 && g <= 6) {
          EXPECT_GT(named, 0);
        }
      }
    }
  }
}

}  // namespace
}  // namespace lsvdag
