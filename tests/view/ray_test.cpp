// DagView::castRay against a brute-force DDA over the max-pooled grid at every
// level of detail, and castRays against castRay on several thread counts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "lsvdag/format.h"
#include "lsvdag/view.h"
#include "support/test_support.h"
#include "view/view_reference.h"

namespace lsvdag {
namespace {

using testing::PooledGrid;
using testing::ReferenceHit;
using testing::Rng;
using testing::TempDir;
using testing::ViewScene;

std::string describe(const Ray& r) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "origin (%.17g, %.17g, %.17g) direction (%.17g, %.17g, %.17g) t [%.17g, %.17g]",
                r.origin[0], r.origin[1], r.origin[2], r.direction[0], r.direction[1],
                r.direction[2], r.tMin, r.tMax);
  return buf;
}

struct RayStats {
  size_t rays = 0;
  size_t hits = 0;
  size_t ties = 0;
  size_t wrong = 0;
};

// Casts every ray at `lod` (the grid's) and compares with the reference.
void compareRays(const DagView& view, const PooledGrid& grid, const std::vector<Ray>& rays, int lod,
                 RayStats& stats) {
  for (const Ray& r : rays) {
    const ReferenceHit ref = testing::referenceCast(grid, r);
    ++stats.rays;
    if (ref.tie) {
      ++stats.ties;
      continue;
    }
    const RayHit hit = view.castRay(r, lod);
    const bool same =
        hit.hit == ref.hit &&
        (!ref.hit || (hit.cell == ref.cell && hit.normal == ref.normal &&
                      std::fabs(hit.t - ref.t) <= 1e-9 * std::max(1.0, std::fabs(ref.t))));
    if (ref.hit) ++stats.hits;
    if (!same && stats.wrong++ < 5) {
      ADD_FAILURE() << "lod " << lod << " " << describe(r) << "\n  view: hit " << hit.hit << " t "
                    << hit.t << " cell (" << hit.cell[0] << "," << hit.cell[1] << "," << hit.cell[2]
                    << ") normal (" << hit.normal[0] << "," << hit.normal[1] << "," << hit.normal[2]
                    << ")\n  reference: hit " << ref.hit << " t " << ref.t << " cell ("
                    << ref.cell[0] << "," << ref.cell[1] << "," << ref.cell[2] << ") normal ("
                    << ref.normal[0] << "," << ref.normal[1] << "," << ref.normal[2] << ")";
    }
  }
}

TEST(ViewRays, EveryLodMatchesAVoxelWalk) {
  RayStats stats;
  for (int L = 3; L <= 6; ++L) {
    for (uint64_t seed : {11, 12}) {
      const ViewScene scene = testing::randomViewScene(seed * 31 + L, L);
      auto view = DagView::fromDag(scene.dag);
      ASSERT_TRUE(view) << view.status().toString();
      Rng rng(seed + 1000 * L);
      for (int lod = 0; lod <= L; ++lod) {
        SCOPED_TRACE("L " + std::to_string(L) + " seed " + std::to_string(seed));
        const PooledGrid grid(L, scene.voxels, lod);
        compareRays(*view, grid, testing::randomRays(rng, scene, 400), lod, stats);
      }
    }
  }
  EXPECT_EQ(stats.wrong, 0u);
  EXPECT_GT(stats.rays, 15000u);
  // Enough of both outcomes, and ties (rays through an edge or corner) rare.
  EXPECT_GT(stats.hits, stats.rays / 4);
  EXPECT_LT(stats.hits, stats.rays * 9 / 10);
  EXPECT_LT(stats.ties, stats.rays / 200) << stats.ties << " ties";
}

TEST(ViewRays, HandPickedRays) {
  // One voxel at (2, 3, 1) in a scene of 8^3.
  const ViewScene scene{3, {{2, 3, 1}}, testing::buildFromVoxels(3, {{2, 3, 1}})};
  auto view = DagView::fromDag(scene.dag);
  ASSERT_TRUE(view);
  Ray r;
  r.origin = {2.5, 3.5, -4.0};
  r.direction = {0, 0, 2};
  RayHit h = view->castRay(r);
  ASSERT_TRUE(h.hit);
  EXPECT_DOUBLE_EQ(h.t, 2.5);  // z = -4 + 2t = 1
  EXPECT_EQ(h.cell, (std::array<uint32_t, 3>{2, 3, 1}));
  EXPECT_EQ(h.normal, (std::array<int, 3>{0, 0, -1}));
  // Cut short before the voxel.
  r.tMax = 2.4;
  EXPECT_FALSE(view->castRay(r).hit);
  // Starting inside the voxel.
  r.tMax = 1e300;
  r.tMin = 2.6;
  h = view->castRay(r);
  ASSERT_TRUE(h.hit);
  EXPECT_DOUBLE_EQ(h.t, 2.6);
  EXPECT_EQ(h.normal, (std::array<int, 3>{0, 0, 0}));
  // Past it.
  r.tMin = 3.1;
  EXPECT_FALSE(view->castRay(r).hit);
  // From the other side along -x.
  r = Ray{};
  r.origin = {20.25, 3.75, 1.5};
  r.direction = {-1, 0, 0};
  h = view->castRay(r);
  ASSERT_TRUE(h.hit);
  EXPECT_DOUBLE_EQ(h.t, 17.25);
  EXPECT_EQ(h.normal, (std::array<int, 3>{1, 0, 0}));
  // At lod 2 the cell is (0, 0, 0) covering [0, 4)^3, entered at x = 4.
  h = view->castRay(r, 2);
  ASSERT_TRUE(h.hit);
  EXPECT_EQ(h.cell, (std::array<uint32_t, 3>{0, 0, 0}));
  EXPECT_DOUBLE_EQ(h.t, 16.25);
  // At lod 3 the whole scene, entered at x = 8.
  h = view->castRay(r, 3);
  ASSERT_TRUE(h.hit);
  EXPECT_DOUBLE_EQ(h.t, 12.25);
  EXPECT_EQ(h.normal, (std::array<int, 3>{1, 0, 0}));
  // Parallel to the scene, outside it.
  r.origin = {20.25, 9.0, 1.5};
  EXPECT_FALSE(view->castRay(r, 3).hit);
  // A zero direction: a hit only where the origin is solid.
  r.direction = {0, 0, 0};
  r.origin = {2.5, 3.5, 1.5};
  h = view->castRay(r);
  EXPECT_TRUE(h.hit);
  EXPECT_EQ(h.normal, (std::array<int, 3>{0, 0, 0}));
  r.origin = {3.5, 3.5, 1.5};
  EXPECT_FALSE(view->castRay(r).hit);
}

TEST(ViewRays, FinestLodOptionAnswersAtThatLod) {
  const int L = 6;
  const ViewScene scene = testing::randomViewScene(77, L);
  TempDir dir;
  const std::string path = dir.file("s.lsvdag");
  ASSERT_TRUE(writeFile(path, scene.dag, {}).isOk());
  RayStats stats;
  Rng rng(5);
  for (int F : {1, 3, 5}) {
    ViewOptions opt;
    opt.lod = F;
    auto view = DagView::openFile(path, opt);
    ASSERT_TRUE(view) << view.status().toString();
    for (int lod : {0, F, L}) {
      const PooledGrid grid(L, scene.voxels, std::max(lod, F));
      compareRays(*view, grid, testing::randomRays(rng, scene, 300), lod, stats);
    }
  }
  EXPECT_EQ(stats.wrong, 0u);
  EXPECT_LT(stats.ties, stats.rays / 100);
}

TEST(ViewRays, CastRaysEqualsCastRayOnAnyThreadCount) {
  const ViewScene scene = testing::randomViewScene(99, 6);
  TempDir dir;
  const std::string path = dir.file("s.lsvdag");
  WriteOptions w;
  w.nodeCompression = SectionCompression::kZstd;
  ASSERT_TRUE(writeFile(path, scene.dag, {}, w).isOk());
  auto view = DagView::openFile(path);
  ASSERT_TRUE(view);
  Rng rng(3);
  const std::vector<Ray> rays = testing::randomRays(rng, scene, 3000);
  for (int lod : {0, 2}) {
    std::vector<RayHit> expected;
    for (const Ray& r : rays) expected.push_back(view->castRay(r, lod));
    size_t hits = 0;
    for (const RayHit& h : expected) hits += h.hit;
    EXPECT_GT(hits, 100u);
    for (int threads : {1, 2, 8, 0}) {
      std::vector<RayHit> got(rays.size());
      view->castRays(rays.data(), rays.size(), got.data(), {lod, threads});
      size_t differ = 0;
      for (size_t i = 0; i < rays.size(); ++i) {
        const RayHit& a = expected[i];
        const RayHit& b = got[i];
        if (a.hit != b.hit || a.t != b.t || a.cell != b.cell || a.normal != b.normal) ++differ;
      }
      EXPECT_EQ(differ, 0u) << "lod " << lod << " threads " << threads;
    }
  }
  view->castRays(rays.data(), 0, nullptr, {0, 4});  // nothing to do
}

}  // namespace
}  // namespace lsvdag

namespace lsvdag {
namespace {

// A cone of constant width w (no spread) stops the walk at the cells of
// height floor(log2 w): the hit is castRay's at that lod, field for field,
// and RayHit::lod says so.
TEST(ViewRayCones, AConstantWidthIsALevelOfDetail) {
  const ViewScene scene = testing::randomViewScene(31, 7);
  Result<DagView> view = DagView::fromDag(scene.dag);
  ASSERT_TRUE(view);
  Rng rng(4);
  const std::vector<Ray> rays = testing::randomRays(rng, scene, 3000);
  for (int k = 0; k <= 7; ++k) {
    size_t hits = 0;
    for (Ray r : rays) {
      const RayHit plain = view->castRay(r, k);
      r.coneWidth = std::ldexp(1.0, k) * 1.5;  // 2^k <= w < 2^(k+1)
      const RayHit coned = view->castRay(r);
      ASSERT_EQ(coned.hit, plain.hit) << "lod " << k;
      hits += plain.hit;
      if (!plain.hit) continue;
      EXPECT_EQ(coned.lod, k);
      EXPECT_EQ(plain.lod, k);
      EXPECT_EQ(coned.cell, plain.cell);
      EXPECT_EQ(coned.normal, plain.normal);
      EXPECT_EQ(coned.t, plain.t);
    }
    EXPECT_GT(hits, 0u);
  }
}

// A spreading cone: each hit is a solid cell of its lod, no finer than the
// cast's, no larger than the cone where the ray enters it, and the cell's
// children would have fitted the cone too only when it is the cast's lod.
TEST(ViewRayCones, ASpreadingConeStopsAtTheFirstCellThatFits) {
  const ViewScene scene = testing::randomViewScene(12, 8);
  Result<DagView> view = DagView::fromDag(scene.dag);
  ASSERT_TRUE(view);
  Rng rng(6);
  std::vector<Ray> rays = testing::randomRays(rng, scene, 4000);
  size_t coarser = 0, hits = 0;
  for (Ray& r : rays) {
    const double length =
        std::sqrt(r.direction[0] * r.direction[0] + r.direction[1] * r.direction[1] +
                  r.direction[2] * r.direction[2]);
    r.coneSpread = length * rng.uniform(1e-3, 0.1);
    for (int lod : {0, 2}) {
      const RayHit h = view->castRay(r, lod);
      if (!h.hit) continue;
      ++hits;
      ASSERT_GE(h.lod, lod);
      coarser += h.lod > lod;
      const double reach = r.coneSpread * std::max(h.t, r.tMin);
      if (h.lod > lod) {
        EXPECT_LE(std::ldexp(1.0, h.lod), reach);
      }
      EXPECT_TRUE(
          view->contains(h.cell[0] << h.lod, h.cell[1] << h.lod, h.cell[2] << h.lod, h.lod));
      // Never past the first hit of the cast without a cone at the hit's lod.
      Ray plain = r;
      plain.coneSpread = 0;
      const RayHit at = view->castRay(plain, h.lod);
      ASSERT_TRUE(at.hit);
      EXPECT_LE(at.t, h.t);
    }
  }
  EXPECT_GT(hits, 1000u);
  EXPECT_GT(coarser, 100u);
}

// Shadows: RayHit::shadowed is the hit of shadowRay() at the hit's lod; a
// floor under a roof is in shadow, the floor beside it is lit; hits without
// a normal (rays starting inside) are never shadowed.
TEST(ViewRayShadows, ShadowedIsTheShadowRaysHit) {
  std::vector<testing::Voxel> v;
  for (uint32_t x = 0; x < 32; ++x)
    for (uint32_t z = 0; z < 32; ++z) v.push_back({x, 0, z});  // floor
  for (uint32_t x = 8; x < 16; ++x)
    for (uint32_t z = 8; z < 16; ++z) v.push_back({x, 10, z});  // roof
  Dag dag = testing::buildFromVoxels(5, v);
  Result<DagView> view = DagView::fromDag(dag);
  ASSERT_TRUE(view);
  // Straight down onto the floor under the roof's edge and beside it.
  RayCastOptions o;
  o.shadows = true;
  o.toLight = {0, 1, 0};
  std::vector<Ray> rays;
  for (double x : {4.5, 12.5, 20.5}) {
    Ray r;
    r.origin = {x, 5.5, 12.5};  // between floor and roof
    r.direction = {0, -1, 0};
    rays.push_back(r);
  }
  std::vector<RayHit> hits(rays.size());
  view->castRays(rays.data(), rays.size(), hits.data(), o);
  for (const RayHit& h : hits) ASSERT_TRUE(h.hit);
  EXPECT_FALSE(hits[0].shadowed);
  EXPECT_TRUE(hits[1].shadowed);
  EXPECT_FALSE(hits[2].shadowed);
  const Ray s = shadowRay(rays[1], hits[1], o.toLight);
  EXPECT_EQ(s.origin[1], 1.0 + std::ldexp(1.0, -8));  // off the floor's top face
  EXPECT_EQ(s.origin[0], 12.5);
  // Random rays at several lods: shadowed == the shadow ray's hit.
  const ViewScene scene = testing::randomViewScene(77, 6);
  Result<DagView> random = DagView::fromDag(scene.dag);
  ASSERT_TRUE(random);
  Rng rng(8);
  const std::vector<Ray> many = testing::randomRays(rng, scene, 2000);
  std::vector<RayHit> got(many.size());
  size_t shadowed = 0, lit = 0;
  for (int lod : {0, 1, 3}) {
    o.lod = lod;
    o.toLight = {0.4, 1.0, -0.3};
    random->castRays(many.data(), many.size(), got.data(), o);
    for (size_t i = 0; i < many.size(); ++i) {
      const RayHit plain = random->castRay(many[i], lod);
      ASSERT_EQ(got[i].hit, plain.hit);
      if (!plain.hit) continue;
      if (plain.normal == std::array<int, 3>{0, 0, 0}) {
        EXPECT_FALSE(got[i].shadowed);
        continue;
      }
      const bool want = random->castRay(shadowRay(many[i], plain, o.toLight), plain.lod).hit;
      EXPECT_EQ(got[i].shadowed, want);
      shadowed += want;
      lit += !want;
    }
  }
  EXPECT_GT(shadowed, 100u);
  EXPECT_GT(lit, 100u);
}

}  // namespace
}  // namespace lsvdag
