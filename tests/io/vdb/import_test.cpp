// OpenVDB import: round trips grid -> Dag -> grid on generated grids, the
// voxel-selection rules against brute force, placement and determinism.
#include "io/vdb/vdb_test_support.h"

namespace lsvdag {
namespace {

using namespace vdbtest;  // NOLINT: the shared helpers of these tests

TEST_F(VdbTest, RandomBoolGridRoundTrip) {
  Rng rng(1);
  const Coords voxels = randomVoxels(rng, Coord(-40, -7, 13), 90, 400);
  auto grid = gridOf<openvdb::BoolGrid>(voxels);
  grid->setName("bools");
  grid->setTransform(makeTransform(0.25, {0.1, -3.7, 12.0}));
  roundTrip(grid, {}, voxels, VdbGridType::kBool);
  roundTrip(grid, {}, voxels, VdbGridType::kMask);
}

TEST_F(VdbTest, RandomMaskGridRoundTrip) {
  Rng rng(2);
  const Coords voxels = randomVoxels(rng, Coord(5, 300, -260), 200, 500);
  auto grid = gridOf<openvdb::MaskGrid>(voxels);
  grid->setTransform(makeTransform(1.5, {-2.25, 0.0, 1e3}));
  roundTrip(grid, {}, voxels);
}

TEST_F(VdbTest, EveryLeafBitMapsToItsVoxel) {
  // One voxel per leaf, at every one of the 512 offsets, in leaves spread
  // over space: checks the bit layout leaf word by leaf word.
  Coords voxels;
  for (int n = 0; n < 512; ++n) {
    const int64_t bx = 8 * (n % 8), by = 8 * ((n / 8) % 8), bz = 8 * (n / 64);
    voxels.push_back({bx + (n >> 6), by + ((n >> 3) & 7), bz + (n & 7)});
  }
  voxels = sorted(voxels);
  auto grid = gridOf<openvdb::MaskGrid>(voxels);
  VdbImport imp = importOk(grid);
  Dag dag = buildOk(*imp.source);
  for (const auto& v : voxels) {
    EXPECT_TRUE(contains(dag, static_cast<uint32_t>(v[0]), static_cast<uint32_t>(v[1]),
                         static_cast<uint32_t>(v[2])))
        << text(v);
  }
  roundTrip(grid, {}, voxels);
}

TEST_F(VdbTest, FarOffAndNegativeCoordinates) {
  Rng rng(3);
  const Coords voxels = randomVoxels(rng, Coord(-1000000, 5000000, -3 - 20), 64, 150);
  auto grid = gridOf<openvdb::BoolGrid>(voxels);
  grid->setTransform(makeTransform(0.01, {1e4, -2e5, 0.5}));
  VdbImport imp = importOk(grid);
  const auto lo = voxels.front();  // x is the first key: the lowest x
  EXPECT_EQ(imp.indexOrigin[0],
            static_cast<int32_t>(std::floor(static_cast<double>(lo[0]) / 8.0) * 8));
  int64_t minY = INT64_MAX, minZ = INT64_MAX;
  for (const auto& v : voxels) {
    minY = std::min(minY, v[1]);
    minZ = std::min(minZ, v[2]);
  }
  EXPECT_EQ(imp.indexOrigin[1],
            static_cast<int32_t>(std::floor(static_cast<double>(minY) / 8.0) * 8));
  EXPECT_EQ(imp.indexOrigin[2],
            static_cast<int32_t>(std::floor(static_cast<double>(minZ) / 8.0) * 8));
  roundTrip(grid, {}, voxels);
}

TEST_F(VdbTest, ChosenLevelsOffsetAndTransform) {
  auto grid = gridOf<openvdb::MaskGrid>({{-3, 10, 7}, {20, 10, 8}, {0, 12, 0}});
  grid->setTransform(makeTransform(0.5, {1.0, 2.0, -3.0}));
  VdbImport imp = importOk(grid);
  // Box (-3,10,0)..(20,12,8): origin rounded down to (-8,8,0); extent 29 -> L = 5.
  EXPECT_EQ(imp.indexOrigin, (std::array<int32_t, 3>{-8, 8, 0}));
  EXPECT_EQ(imp.source->levels(), 5);
  EXPECT_EQ(imp.voxelCount, 3u);
  const GridTransform t = imp.source->transform();
  EXPECT_DOUBLE_EQ(t.voxelSize, 0.5);
  // Voxel -8 is centred at 1 + 0.5 * -8 = -3, so it starts half a voxel lower.
  EXPECT_DOUBLE_EQ(t.origin[0], 1.0 + 0.5 * (-8 - 0.5));
  EXPECT_DOUBLE_EQ(t.origin[1], 2.0 + 0.5 * (8 - 0.5));
  EXPECT_DOUBLE_EQ(t.origin[2], -3.0 + 0.5 * (0 - 0.5));
  EXPECT_EQ(imp.metadata.at(io::kVdbMetaIndexOrigin), "-8 8 0");
  EXPECT_EQ(imp.metadata.at(io::kVdbMetaTranslation), "1 2 -3");
  EXPECT_EQ(imp.metadata.at(io::kVdbMetaVoxels), "active");
  EXPECT_EQ(imp.metadata.at(io::kVdbMetaClass), "unknown");

  VdbImportOptions raise;
  raise.minLevels = 7;
  EXPECT_EQ(importOk(grid, raise).source->levels(), 7);
  raise.minLevels = 2;  // never lowers
  EXPECT_EQ(importOk(grid, raise).source->levels(), 5);

  // A single voxel still makes a scene of kMinLevels.
  auto one = gridOf<openvdb::MaskGrid>({{17, -1, 100}});
  VdbImport single = importOk(one);
  EXPECT_EQ(single.source->levels(), 3);
  EXPECT_EQ(single.indexOrigin, (std::array<int32_t, 3>{16, -8, 96}));

  // An extent of exactly 2^L fits L; one more voxel needs L + 1.
  auto exact = gridOf<openvdb::MaskGrid>({{0, 0, 0}, {63, 0, 0}});
  EXPECT_EQ(importOk(exact).source->levels(), 6);
  auto over = gridOf<openvdb::MaskGrid>({{0, 0, 0}, {64, 0, 0}});
  EXPECT_EQ(importOk(over).source->levels(), 7);
}

TEST_F(VdbTest, ActiveTilesFillTheirBricks) {
  auto grid = openvdb::MaskGrid::create();
  auto& tree = grid->tree();
  tree.addTile(1, Coord(-16, 0, 8), true, true);     // 8^3 active tile
  tree.addTile(1, Coord(64, 64, 64), true, true);    // another
  tree.addTile(1, Coord(72, 64, 64), false, false);  // inactive: not selected
  tree.setValueOn(Coord(-17, 3, 3));
  tree.setValueOn(Coord(100, 2, 9));
  Coords expected = activeCoords(*grid);
  ASSERT_EQ(expected.size(), 2u * 512 + 2);
  roundTrip(grid, {}, expected);

  auto boolGrid = openvdb::BoolGrid::create(false);
  boolGrid->tree().addTile(1, Coord(8, 8, 8), false, true);  // active, value false: still active
  boolGrid->tree().setValueOn(Coord(0, 0, 0), true);
  roundTrip(boolGrid, {}, activeCoords(*boolGrid), VdbGridType::kBool);
}

TEST_F(VdbTest, LargeActiveTileThroughChunks) {
  // A 128^3 tile (2,097,152 voxels) next to a few voxels, built with small
  // chunks so that the tile spans many of them.
  auto grid = openvdb::MaskGrid::create();
  grid->tree().addTile(2, Coord(-128, 0, 128), true, true);
  grid->tree().setValueOn(Coord(0, 0, 127));
  grid->tree().setValueOn(Coord(-129, 200, 128));
  VdbImport imp = importOk(grid);
  EXPECT_EQ(imp.voxelCount, 128u * 128 * 128 + 2);
  ASSERT_EQ(imp.source->levels(), 8);
  for (int c : {4, 8}) {
    BuildOptions bo;
    bo.chunkLevels = c;
    Dag dag = buildOk(*imp.source, bo);
    EXPECT_EQ(voxelCount(dag), imp.voxelCount);
    VdbExportOptions ex;
    ex.type = VdbGridType::kMask;
    ex.metadata = imp.metadata;
    auto back = exportOk(dag, ex);
    ASSERT_TRUE(back);
    ASSERT_TRUE(back->isType<openvdb::MaskGrid>());
    const auto& mask = static_cast<const openvdb::MaskGrid&>(*back);
    EXPECT_EQ(topologyMinus(*grid, mask), 0u);
    EXPECT_EQ(topologyMinus(mask, *grid), 0u);
  }
}

// ---------------------------------------------------------------------------
// Level sets: surface and interior against brute force.

TEST_F(VdbTest, LevelSetSphereSurfaceAndInterior) {
  auto sphere = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
      9.0f, openvdb::Vec3f(1.3f, -2.1f, 0.7f), 0.5f, 3.0f);
  sphere->setName("ball");
  const CoordBBox region = valueRegion(*sphere);
  for (VdbVoxels mode : {VdbVoxels::kSurface, VdbVoxels::kInterior}) {
    SCOPED_TRACE(io::vdbVoxelsName(mode));
    const Coords expected = sorted(bruteForce(*sphere, mode, region));
    ASSERT_GT(expected.size(), 1000u);
    VdbImportOptions opt;
    opt.voxels = mode;
    roundTrip(sphere, opt, expected);
  }
  // auto picks surface for a level set.
  VdbImport imp = importOk(sphere);
  EXPECT_EQ(imp.voxels, VdbVoxels::kSurface);
  EXPECT_EQ(imp.gridClass, "level set");
  EXPECT_EQ(imp.metadata.at(io::kVdbMetaVoxels), "surface");
  EXPECT_EQ(imp.metadata.at(io::kVdbMetaGrid), "ball");
  // active mode is the narrow band.
  VdbImportOptions active;
  active.voxels = VdbVoxels::kActive;
  roundTrip(sphere, active, activeCoords(*sphere));
}

TEST_F(VdbTest, ScalarGridWithTilesSurfaceAndInterior) {
  // A double grid with negative tiles (inactive and active), negative
  // inactive voxels and positive voxels against tile faces: values come from
  // the whole tree.
  auto grid = openvdb::DoubleGrid::create(2.0);
  auto& tree = grid->tree();
  tree.addTile(1, Coord(0, 0, 0), -1.0, false);
  tree.addTile(1, Coord(8, 0, 0), -1.0, true);
  tree.addTile(1, Coord(0, 8, 0), -1.0, false);
  tree.addTile(1, Coord(16, 0, 0), 3.0, false);  // positive: an outside next to the tile at x=8
  Rng rng(4);
  for (int i = 0; i < 300; ++i) {  // a leaf-covered shell with random signs
    const Coord c(static_cast<int32_t>(rng.below(24)) - 8, static_cast<int32_t>(rng.below(24)) - 8,
                  static_cast<int32_t>(rng.below(16)) + 8);
    const double v = rng.uniform(-1.0, 1.0);
    if (i % 3 == 0) {
      tree.setValueOff(c, v);
    } else {
      tree.setValueOn(c, v);
    }
  }
  tree.setValueOff(Coord(-1, 3, 3), 0.0);  // zero counts as outside
  const CoordBBox region = valueRegion(*grid);
  for (VdbVoxels mode : {VdbVoxels::kSurface, VdbVoxels::kInterior}) {
    SCOPED_TRACE(io::vdbVoxelsName(mode));
    VdbImportOptions opt;
    opt.voxels = mode;
    roundTrip(grid, opt, sorted(bruteForce(*grid, mode, region)));
  }
}

TEST_F(VdbTest, NegativeTileSurfaceIsItsShell) {
  // A 128^3 negative tile in a positive background: its surface is the outer
  // shell of the cube, its interior the whole cube.
  auto grid = openvdb::FloatGrid::create(1.0f);
  grid->setGridClass(openvdb::GRID_LEVEL_SET);
  grid->tree().addTile(2, Coord(0, -128, 128), -1.0f, false);
  VdbImport surface = importOk(grid);
  EXPECT_EQ(surface.voxels, VdbVoxels::kSurface);
  EXPECT_EQ(surface.voxelCount, 128u * 128 * 128 - 126u * 126 * 126);
  EXPECT_EQ(surface.indexOrigin, (std::array<int32_t, 3>{0, -128, 128}));
  EXPECT_EQ(surface.source->levels(), 7);
  BuildOptions small;
  small.chunkLevels = 4;  // most chunks lie inside the tile and hold no surface
  Dag dag = buildOk(*surface.source, small);
  EXPECT_EQ(voxelCount(dag), surface.voxelCount);
  EXPECT_TRUE(contains(dag, 0, 5, 9));
  EXPECT_TRUE(contains(dag, 127, 127, 127));
  EXPECT_FALSE(contains(dag, 1, 1, 1));
  EXPECT_FALSE(contains(dag, 64, 64, 126));
  Coords shell;
  forEachVoxel(dag, [&](uint32_t x, uint32_t y, uint32_t z) {
    const bool onFace = x == 0 || y == 0 || z == 0 || x == 127 || y == 127 || z == 127;
    if (!onFace) shell.push_back({x, y, z});
  });
  EXPECT_TRUE(shell.empty()) << shell.size() << " voxels off the shell";

  VdbImportOptions interior;
  interior.voxels = VdbVoxels::kInterior;
  VdbImport inside = importOk(grid, interior);
  EXPECT_EQ(inside.voxelCount, 128u * 128 * 128);
  Dag full = buildOk(*inside.source);
  EXPECT_EQ(voxelCount(full), 128u * 128 * 128);
  EXPECT_EQ(full.leaves.size(), 1u);  // one all-ones brick, shared
}

TEST_F(VdbTest, NanIsNeitherInsideNorOutside) {
  // A negative 128^3 tile walled in by NaN tiles on five sides: only its +x
  // face has an outside (the background), so the scene is that face alone
  // and the tile reaches far past the scene's cube.
  const float nan = std::nanf("");
  auto grid = openvdb::FloatGrid::create(1.0f);
  auto& tree = grid->tree();
  tree.addTile(2, Coord(0, 0, 0), -1.0f, false);
  for (const Coord& c : {Coord(-128, 0, 0), Coord(0, -128, 0), Coord(0, 128, 0), Coord(0, 0, -128),
                         Coord(0, 0, 128)}) {
    tree.addTile(2, c, nan, false);
  }
  VdbImportOptions surface;
  surface.voxels = VdbVoxels::kSurface;
  VdbImport imp = importOk(grid, surface);
  EXPECT_EQ(imp.voxelCount, 128u * 128);
  EXPECT_EQ(imp.indexOrigin, (std::array<int32_t, 3>{120, 0, 0}));
  EXPECT_EQ(imp.source->levels(), 7);
  for (int c : {3, 5, 7}) {
    BuildOptions bo;
    bo.chunkLevels = c;
    Dag dag = buildOk(*imp.source, bo);
    EXPECT_EQ(voxelCount(dag), 128u * 128);
    Coords off;
    forEachVoxel(dag, [&](uint32_t x, uint32_t, uint32_t) {
      if (x != 7) off.push_back({x, 0, 0});
    });
    EXPECT_TRUE(off.empty());
  }
  VdbImportOptions interior;
  interior.voxels = VdbVoxels::kInterior;
  EXPECT_EQ(importOk(grid, interior).voxelCount, 128u * 128 * 128);
}

TEST_F(VdbTest, FogVolumeThreshold) {
  auto fog = openvdb::FloatGrid::create(0.0f);
  fog->setName("density");
  fog->setGridClass(openvdb::GRID_FOG_VOLUME);
  auto& tree = fog->tree();
  Rng rng(5);
  for (int i = 0; i < 3000; ++i) {
    const Coord c(static_cast<int32_t>(rng.below(40)), static_cast<int32_t>(rng.below(40)) - 20,
                  static_cast<int32_t>(rng.below(40)));
    const float v = static_cast<float>(rng.uniform(0.0, 1.0));
    if (i % 4 == 0) {
      tree.setValueOff(c, 0.9f);  // inactive values never count
    } else {
      tree.setValueOn(c, v);
    }
  }
  tree.addTile(1, Coord(64, 0, 0), 0.7f, true);  // above the threshold
  tree.addTile(1, Coord(72, 0, 0), 0.2f, true);  // below
  const double threshold = 0.5;
  Coords expected;
  for (auto it = fog->cbeginValueOn(); it; ++it) {
    if (!(static_cast<double>(*it) > threshold)) continue;
    const CoordBBox b = it.getBoundingBox();
    for (auto c = b.begin(); c; ++c) expected.push_back({(*c).x(), (*c).y(), (*c).z()});
  }
  expected = sorted(expected);
  VdbImportOptions opt;
  opt.threshold = threshold;
  roundTrip(fog, opt, expected);
  VdbImport imp = importOk(fog, opt);
  EXPECT_EQ(imp.voxels, VdbVoxels::kActive);
  EXPECT_EQ(imp.metadata.at(io::kVdbMetaThreshold), "0.5");
  EXPECT_EQ(imp.metadata.at(io::kVdbMetaClass), "fog volume");
  // Without a threshold: every active voxel.
  roundTrip(fog, {}, activeCoords(*fog));
}

// ---------------------------------------------------------------------------
// Determinism.

TEST_F(VdbTest, ByteIdenticalForThreadsAndChunkLevels) {
  auto sphere = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
      14.0f, openvdb::Vec3f(-3.0f, 2.0f, 5.0f), 0.5f, 3.0f);
  for (VdbVoxels mode : {VdbVoxels::kSurface, VdbVoxels::kInterior}) {
    VdbImportOptions opt;
    opt.voxels = mode;
    VdbImport imp = importOk(sphere, opt);
    const int L = imp.source->levels();
    ASSERT_GE(L, 6);
    std::vector<uint8_t> reference;
    for (int threads : {1, 2}) {
      for (int c = 3; c <= L; ++c) {
        BuildOptions bo;
        bo.threads = threads;
        bo.chunkLevels = c;
        Dag dag = buildOk(*imp.source, bo);
        auto bytes = encodeFile(dag, imp.metadata);
        ASSERT_TRUE(bytes.isOk()) << bytes.status().toString();
        if (reference.empty()) {
          reference = *bytes;
        } else {
          EXPECT_EQ(*bytes, reference) << "threads " << threads << ", chunk levels " << c;
        }
      }
    }
  }
}

}  // namespace
}  // namespace lsvdag
