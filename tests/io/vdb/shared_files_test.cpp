// The real .vdb files of the benchmark data folder (LSVDAG_DATA_DIR; the
// tests skip without it), imported in every mode and checked.
#include "io/vdb/vdb_test_support.h"

namespace lsvdag {
namespace {

using namespace vdbtest;  // NOLINT: the shared helpers of these tests

// ---------------------------------------------------------------------------
// The shared files (skipped when the folder is absent).

struct SharedMode {
  VdbVoxels voxels;
  std::optional<double> threshold;
};

// Imports one shared file in each mode, builds it, exports it again and
// checks the exported voxels: against the grid's own active voxels, or the
// selection rule on a random sample of the grid's box.
void checkSharedFile(const std::string& name, const std::vector<SharedMode>& modes) {
  const std::string path = sharedData(name);
  if (!std::filesystem::exists(path)) {
    GTEST_SKIP() << "shared data absent: " << path;
  }
  // The original grid, read in full, for the checks.
  openvdb::FloatGrid::Ptr grid;
  {
    auto names = io::listVdbGrids(path);
    ASSERT_TRUE(names.isOk()) << names.status().toString();
    ASSERT_EQ(names->size(), 1u);
    openvdb::io::File file(path);
    file.open(false);
    grid = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid(names->front()));
    file.close();
    ASSERT_TRUE(grid);
  }
  const CoordBBox region = valueRegion(*grid);
  for (const SharedMode& m : modes) {
    SCOPED_TRACE(io::vdbVoxelsName(m.voxels));
    VdbImportOptions opt;
    opt.voxels = m.voxels;
    opt.threshold = m.threshold;
    auto imp = io::openVdb(path, opt);
    ASSERT_TRUE(imp.isOk()) << imp.status().toString();
    Dag dag = buildOk(*imp->source);
    ASSERT_EQ(voxelCount(dag), imp->voxelCount);
    std::printf("[ vdb      ] %s %s%s: %llu voxels, L=%d, index origin %d %d %d\n", name.c_str(),
                io::vdbVoxelsName(imp->voxels),
                m.threshold ? (" > " + std::to_string(*m.threshold)).c_str() : "",
                static_cast<unsigned long long>(imp->voxelCount), dag.levels, imp->indexOrigin[0],
                imp->indexOrigin[1], imp->indexOrigin[2]);

    VdbExportOptions ex;
    ex.type = VdbGridType::kMask;
    ex.metadata = imp->metadata;
    auto back = exportOk(dag, ex);
    ASSERT_TRUE(back);
    ASSERT_TRUE(back->isType<openvdb::MaskGrid>());
    const auto& mask = static_cast<const openvdb::MaskGrid&>(*back);
    EXPECT_EQ(mask.activeVoxelCount(), imp->voxelCount);
    EXPECT_TRUE(sameMatrix(grid->transform(), back->transform()));
    if (imp->voxels == VdbVoxels::kActive && !m.threshold) {
      EXPECT_EQ(imp->voxelCount, grid->activeVoxelCount());
      EXPECT_EQ(topologyMinus(*grid, mask), 0u);
      EXPECT_EQ(topologyMinus(mask, *grid), 0u);
      continue;
    }
    auto acc = grid->getConstAccessor();
    auto macc = mask.getConstAccessor();
    Rng rng(11);
    const Coord d = region.dim();
    int selected = 0;
    for (int i = 0; i < 20000; ++i) {
      const Coord c =
          region.min() + Coord(static_cast<int32_t>(rng.below(static_cast<uint32_t>(d.x()))),
                               static_cast<int32_t>(rng.below(static_cast<uint32_t>(d.y()))),
                               static_cast<int32_t>(rng.below(static_cast<uint32_t>(d.z()))));
      const float v = acc.getValue(c);
      bool expected = false;
      if (imp->voxels == VdbVoxels::kActive) {
        expected = acc.isValueOn(c) && static_cast<double>(v) > *m.threshold;
      } else if (v < 0) {
        expected = imp->voxels == VdbVoxels::kInterior;
        for (int a = 0; a < 3 && !expected; ++a) {
          for (int sgn = -1; sgn <= 1 && !expected; sgn += 2) {
            Coord n = c;
            n[a] += sgn;
            expected = acc.getValue(n) >= 0;
          }
        }
      }
      selected += expected;
      ASSERT_EQ(macc.isValueOn(c), expected) << c;
    }
    EXPECT_GT(selected, 0);
  }
}

TEST_F(VdbTest, SharedCubeLevelSet) {
  checkSharedFile("cube.vdb",
                  {{VdbVoxels::kAuto, {}}, {VdbVoxels::kInterior, {}}, {VdbVoxels::kActive, {}}});
}

TEST_F(VdbTest, SharedSphereLevelSet) {
  checkSharedFile("sphere.vdb",
                  {{VdbVoxels::kAuto, {}}, {VdbVoxels::kInterior, {}}, {VdbVoxels::kActive, {}}});
}

TEST_F(VdbTest, SharedSmokeFogVolume) {
  checkSharedFile("smoke.vdb", {{VdbVoxels::kAuto, {}}, {VdbVoxels::kActive, 0.5}});
}

}  // namespace
}  // namespace lsvdag
