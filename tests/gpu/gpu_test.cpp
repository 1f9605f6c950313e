// lsvdag::gpu: the compute shaders' hits equal DagView::castRays()'s (hit,
// lod, cell, normal, t, node, shadowed, corrupt) for every node encoding, raw
// and zstd, at several levels of detail, with cones, node heights and shadow
// rays, on random scenes, on hostile files, and on real models at L = 12.
// They run on whatever Vulkan implementation the machine has (CI: Mesa's
// lavapipe); without one they fail and say what to install.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "lsvdag/encoding.h"
#include "lsvdag/format.h"
#include "lsvdag/gpu.h"
#include "lsvdag/view.h"
#include "support/run_app.h"
#include "support/test_support.h"
#include "view/view_reference.h"

namespace lsvdag {
namespace {

using testing::Rng;

using testing::kSanitized;

std::string hitText(const RayHit& h) {
  char line[256];
  std::snprintf(line, sizeof line,
                "hit %d corrupt %d t %.17g lod %d cell %u %u %u normal %d %d %d node %llu "
                "shadowed %d",
                h.hit, h.corrupt, h.t, h.lod, h.cell[0], h.cell[1], h.cell[2], h.normal[0],
                h.normal[1], h.normal[2], static_cast<unsigned long long>(h.node), h.shadowed);
  return line;
}

// Equal in every field; t within 1e-12 relative (the walks run the same
// double operations: equal in practice, to the bit).
bool sameHit(const RayHit& a, const RayHit& b) {
  if (a.hit != b.hit || a.corrupt != b.corrupt || a.shadowed != b.shadowed) return false;
  if (!a.hit) return true;
  return a.lod == b.lod && a.cell == b.cell && a.normal == b.normal && a.node == b.node &&
         std::fabs(a.t - b.t) <= 1e-12 * std::max(1.0, std::fabs(a.t));
}

// Casts `rays` on the CPU and the GPU with `options` and counts the rays
// whose hits differ (printing the first few); also counts hits.
struct Compared {
  size_t differ = 0, hits = 0, shadowed = 0, coarser = 0;
};

Compared compare(const DagView& view, GpuRayCaster& gpu, const std::vector<Ray>& rays,
                 const RayCastOptions& options, const std::string& what) {
  std::vector<RayHit> want(rays.size()), got(rays.size());
  view.castRays(rays.data(), rays.size(), want.data(), options);
  const Status s = gpu.castRays(rays.data(), rays.size(), got.data(), options);
  EXPECT_TRUE(s.isOk()) << what << ": " << s.toString();
  Compared c;
  for (size_t i = 0; i < rays.size(); ++i) {
    c.hits += want[i].hit;
    c.shadowed += want[i].shadowed;
    c.coarser += want[i].hit && want[i].lod > options.lod;
    if (sameHit(want[i], got[i])) continue;
    if (++c.differ <= 3) {
      const Ray& r = rays[i];
      ADD_FAILURE() << what << ": ray " << i << " (" << r.origin[0] << " " << r.origin[1] << " "
                    << r.origin[2] << " dir " << r.direction[0] << " " << r.direction[1] << " "
                    << r.direction[2] << ")\n  cpu " << hitText(want[i]) << "\n  gpu "
                    << hitText(got[i]);
    }
  }
  return c;
}

// The first device (a GPU, else lavapipe); fails the test without one.
GpuRayCaster casterOf(const DagView& view) {
  Result<GpuRayCaster> gpu = GpuRayCaster::create(view);
  if (!gpu) {
    ADD_FAILURE() << "no Vulkan device for the GPU tests (install mesa-vulkan-drivers for the "
                     "software one): "
                  << gpu.status().toString();
    std::abort();
  }
  return std::move(gpu).value();
}

// Random cones on a share of the rays: a pixel-like spread, or a width.
void addCones(Rng& rng, std::vector<Ray>& rays) {
  for (Ray& r : rays) {
    const uint32_t k = rng.below(4);
    const double length =
        std::sqrt(r.direction[0] * r.direction[0] + r.direction[1] * r.direction[1] +
                  r.direction[2] * r.direction[2]);
    if (k == 1) r.coneSpread = length * rng.uniform(1e-4, 0.05);
    if (k == 2) r.coneWidth = rng.uniform(0.5, 40.0);
  }
}

TEST(GpuDevices, ListsAUsableDevice) {
  Result<std::vector<GpuDevice>> devices = gpuDevices();
  ASSERT_TRUE(devices) << devices.status().toString();
  ASSERT_FALSE(devices->empty()) << "no Vulkan device with float64 and int64 in shaders";
  for (const GpuDevice& d : *devices) {
    EXPECT_FALSE(d.name.empty());
    EXPECT_GT(d.maxBufferBytes, 0u);
  }
}

// Every encoding, raw and zstd, lods 0 to 3, random rays of every kind
// (testing::randomRays), with and without cones, node heights and shadows.
TEST(GpuRayCaster, EveryEncodingEqualsTheCpuWalk) {
  for (int which = 0; which < 3; ++which) {
    // A random scene, and scenes of shared tops (which the cross-level
    // encodings merge), one with a symmetry.
    const testing::ViewScene scene = which == 0   ? testing::randomViewScene(71, 7)
                                     : which == 1 ? testing::selfSimilarViewScene(5, 7, 0, true)
                                                  : testing::selfSimilarViewScene(9, 7, 13);
    for (NodeEncoding e : kNodeEncodings) {
      for (SectionCompression c : {SectionCompression::kRaw, SectionCompression::kZstd}) {
        Result<DagView> view = DagView::fromEncoded(testing::encodedFile(scene.dag, e, c));
        ASSERT_TRUE(view) << view.status().toString();
        GpuRayCaster gpu = casterOf(*view);
        EXPECT_EQ(gpu.encoding(), e);
        Rng rng(1000 + static_cast<uint64_t>(e) * 10 + which);
        std::vector<Ray> rays = testing::randomRays(rng, scene, kSanitized ? 1500 : 6000);
        for (int lod = 0; lod <= 3; ++lod) {
          const std::string what = std::string(encodingName(e)) + " scene " +
                                   std::to_string(which) + " lod " + std::to_string(lod) +
                                   (c == SectionCompression::kZstd ? " zstd" : " raw");
          RayCastOptions o;
          o.lod = lod;
          Compared plain = compare(*view, gpu, rays, o, what);
          EXPECT_EQ(plain.differ, 0u) << what;
          EXPECT_GT(plain.hits, rays.size() / 10) << what;
          // Cones, the node of the lowest height served, shadows.
          std::vector<Ray> coned = rays;
          addCones(rng, coned);
          o.nodeHeight = std::max(2, lod + 1);
          o.shadows = true;
          o.toLight = {0.3, 1.0, -0.5};
          Compared all = compare(*view, gpu, coned, o, what + " cones, nodes, shadows");
          EXPECT_EQ(all.differ, 0u) << what;
          EXPECT_GT(all.coarser, 0u) << what << ": no cone stopped a ray";
          EXPECT_GT(all.shadowed, 0u) << what << ": no hit in shadow";
          EXPECT_LT(all.shadowed, all.hits) << what << ": every hit in shadow";
        }
      }
    }
  }
}

// A view opened at a coarse lod serves a prefix of the section; the GPU
// gets that prefix and answers at that lod.
TEST(GpuRayCaster, ViewOfACoarseLodUploadsItsPrefix) {
  const testing::ViewScene scene = testing::randomViewScene(3, 7);
  for (NodeEncoding e : kNodeEncodings) {
    Result<DagView> view = DagView::fromEncoded(
        testing::encodedFile(scene.dag, e, SectionCompression::kRaw), ViewOptions{3});
    ASSERT_TRUE(view) << view.status().toString();
    Result<NodeSection> section = view->nodeSection();
    ASSERT_TRUE(section);
    EXPECT_EQ(section->finestLod, 3);
    EXPECT_EQ(section->rows.back().height, 4);
    GpuRayCaster gpu = casterOf(*view);
    Rng rng(17);
    const std::vector<Ray> rays = testing::randomRays(rng, scene, 3000);
    RayCastOptions o;  // lod 0 asked: answered at 3, as the view does
    const Compared c = compare(*view, gpu, rays, o, encodingName(e));
    EXPECT_EQ(c.differ, 0u);
    EXPECT_GT(c.hits, 0u);
  }
}

// Damaged files that a view opens (pointers, masks, leaves): the GPU walk
// reports the same damage at the same rays as the CPU walk, and reads
// nothing outside the buffers (it never crashes).
TEST(GpuRayCaster, HostileFilesGiveTheCpuAnswers) {
  const std::string dir = std::string(LSVDAG_GOLDEN_DIR) + "/invalid/";
  int opened = 0;
  for (const char* name : {"bad_child_pointer", "empty_child_mask", "empty_leaf",
                           "non_canonical_order", "duplicate_leaves"}) {
    Result<DagView> view = DagView::openFile(dir + name + ".lsvdag");
    if (!view) continue;
    ++opened;
    GpuRayCaster gpu = casterOf(*view);
    Rng rng(5);
    const double side = std::ldexp(1.0, view->levels());
    std::vector<Ray> rays(4000);
    for (Ray& r : rays) {
      r.origin = {rng.uniform(-side, 2 * side), rng.uniform(-side, 2 * side),
                  rng.uniform(-side, 2 * side)};
      const std::array<double, 3> to{rng.uniform(0, side), rng.uniform(0, side),
                                     rng.uniform(0, side)};
      for (size_t a = 0; a < 3; ++a) r.direction[a] = to[a] - r.origin[a];
    }
    RayCastOptions o;
    o.shadows = true;
    o.nodeHeight = 2;
    const Compared c = compare(*view, gpu, rays, o, name);
    EXPECT_EQ(c.differ, 0u) << name;
  }
  EXPECT_GE(opened, 3);
}

TEST(GpuRayCaster, RefusesWhatItCannotServe) {
  const testing::ViewScene scene = testing::randomViewScene(3, 5);
  Result<DagView> fromDag = DagView::fromDag(scene.dag);
  ASSERT_TRUE(fromDag);
  Result<GpuRayCaster> a = GpuRayCaster::create(*fromDag);
  ASSERT_FALSE(a);
  EXPECT_EQ(a.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(a.status().message().find("fromEncoded"), std::string::npos) << a.status().message();

  Result<DagView> view = DagView::fromEncoded(
      testing::encodedFile(scene.dag, NodeEncoding::kSvdag, SectionCompression::kRaw));
  ASSERT_TRUE(view);
  GpuOptions none;
  none.raysPerDispatch = 0;
  Result<GpuRayCaster> b = GpuRayCaster::create(*view, none);
  ASSERT_FALSE(b);
  EXPECT_EQ(b.status().code(), StatusCode::kInvalidArgument);
  GpuOptions far;
  far.device = 1000;
  Result<GpuRayCaster> c = GpuRayCaster::create(*view, far);
  ASSERT_FALSE(c);
  EXPECT_EQ(c.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(c.status().message().find("device 1000"), std::string::npos) << c.status().message();
}

// Several dispatches in one call: the batches meet without a seam.
TEST(GpuRayCaster, SmallDispatchesGiveTheSameHits) {
  const testing::ViewScene scene = testing::randomViewScene(8, 6);
  Result<DagView> view = DagView::fromEncoded(
      testing::encodedFile(scene.dag, NodeEncoding::kSymmetric, SectionCompression::kRaw));
  ASSERT_TRUE(view);
  GpuOptions small;
  small.raysPerDispatch = 77;
  Result<GpuRayCaster> gpu = GpuRayCaster::create(*view, small);
  ASSERT_TRUE(gpu) << gpu.status().toString();
  Rng rng(2);
  const std::vector<Ray> rays = testing::randomRays(rng, scene, 1000);
  EXPECT_EQ(compare(*view, *gpu, rays, {}, "77 rays per dispatch").differ, 0u);
}

// The real models: bunny and dragon at L = 12, lossless and lossy, every
// encoding, lods 0, 2 and 5: 40,000 random rays each, aimed
// at the occupied box from outside, from inside it, axis-parallel, cut by
// tMin and tMax, a quarter with cones; with node heights and shadows.
std::vector<Ray> modelRays(const DagView& view, uint64_t seed, size_t count) {
  Rng rng(seed);
  const VoxelBox box = view.occupiedBox();
  const double side = std::ldexp(1.0, view.levels());
  auto inBox = [&] {
    std::array<double, 3> p;
    for (size_t a = 0; a < 3; ++a) p[a] = rng.uniform(box.lo[a], box.hi[a]);
    return p;
  };
  std::vector<Ray> rays(count);
  for (Ray& r : rays) {
    const uint32_t kind = rng.below(6);
    const std::array<double, 3> to = inBox();
    if (kind <= 2) {
      for (size_t a = 0; a < 3; ++a) r.origin[a] = rng.uniform(-0.5 * side, 1.5 * side);
    } else if (kind == 3) {
      r.origin = inBox();
    } else {
      // Axis-parallel: from outside along one axis.
      r.origin = to;
      const size_t a = rng.below(3);
      r.origin[a] = rng.below(2) ? -1.5 : side + 1.5;
    }
    for (size_t a = 0; a < 3; ++a) r.direction[a] = to[a] - r.origin[a];
    if (kind == 5) {
      r.tMin = rng.uniform(0.0, 0.5);
      r.tMax = r.tMin + rng.uniform(0.0, 1.0);
    }
  }
  addCones(rng, rays);
  return rays;
}

// One model: lossless and lossy, every encoding, lods 0, 2 and 5.
void checkModel(const std::string& model) {
#ifndef LSVDAG_CONVERT_EXE
  GTEST_SKIP() << "needs lsvdag-convert (LSVDAG_BUILD_APPS)";
#else
  const std::string data = LSVDAG_DATA_DIR;
  if (data.empty()) GTEST_SKIP() << "LSVDAG_DATA_DIR not set (tests/benchmarks/SOURCES.md)";
  if (kSanitized) {
    GTEST_SKIP() << "runs in the release build: under the sanitizers its builds and CPU walk "
                    "take minutes (the random scenes above cover the host code there)";
  }
  char tmpl[] = "/tmp/lsvdag-gpu-XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::string dir = tmpl;
  const std::string base = dir + "/" + model.substr(0, model.find('.'));
  const testing::AppRun built = testing::runApp(
      LSVDAG_CONVERT_EXE, {data + "/" + model, base + ".lsvdag", "--levels", "12", "-q"});
  ASSERT_EQ(built.exitCode, 0) << built.err;
  const testing::AppRun lossy = testing::runApp(
      LSVDAG_CONVERT_EXE, {base + ".lsvdag", base + "-lossy.lsvdag", "--lossy", "-q"});
  ASSERT_EQ(lossy.exitCode, 0) << lossy.err;
  for (const std::string kind : {"", "-lossy"}) {
    for (NodeEncoding e : kNodeEncodings) {
      const std::string path = base + kind + "-" + encodingName(e) + ".lsvdag";
      const testing::AppRun enc = testing::runApp(
          LSVDAG_CONVERT_EXE, {base + kind + ".lsvdag", path, "--encoding", encodingName(e), "-q"});
      ASSERT_EQ(enc.exitCode, 0) << enc.err;
      Result<DagView> view = DagView::openFile(path);
      ASSERT_TRUE(view) << view.status().toString();
      GpuRayCaster gpu = casterOf(*view);
      const std::vector<Ray> rays = modelRays(*view, 99, 40000);
      for (int lod : {0, 2, 5}) {
        RayCastOptions o;
        o.lod = lod;
        o.nodeHeight = std::max(2, lod + 1);
        o.shadows = true;
        o.toLight = {0.3, 1.0, 0.5};
        const std::string what =
            model + kind + " " + encodingName(e) + " lod " + std::to_string(lod);
        const Compared c = compare(*view, gpu, rays, o, what);
        EXPECT_EQ(c.differ, 0u) << what;
        EXPECT_GT(c.hits, rays.size() / 5) << what;
        EXPECT_GT(c.shadowed, 0u) << what;
        EXPECT_GT(c.coarser, 0u) << what << ": no cone stopped a ray";
      }
      std::remove(path.c_str());
    }
    std::remove((base + kind + ".lsvdag").c_str());
  }
  std::remove(dir.c_str());
#endif
}

TEST(GpuRayCaster, BunnyAtLevel12EqualsTheCpuWalk) { checkModel("bunny.obj"); }
TEST(GpuRayCaster, DragonAtLevel12EqualsTheCpuWalk) { checkModel("dragon.ply"); }

}  // namespace
}  // namespace lsvdag
