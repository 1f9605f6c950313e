// .vdb files: grids chosen by name, written and read back, export placement,
// refused transforms, levels and modes, bad files and failed writes.
#include "io/vdb/vdb_test_support.h"

namespace lsvdag {
namespace {

using namespace vdbtest;  // NOLINT: the shared helpers of these tests

// ---------------------------------------------------------------------------
// Files.

std::string writeGrids(const TempDir& dir, const std::string& name, openvdb::GridPtrVec grids) {
  const std::string path = dir.file(name);
  openvdb::io::File(path).write(grids);
  return path;
}

TEST_F(VdbTest, FileImportChoosesGridsByName) {
  TempDir dir;
  auto a = gridOf<openvdb::MaskGrid>({{1, 2, 3}});
  a->setName("first");
  auto b = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(4.0f, openvdb::Vec3f(0.0f),
                                                                    0.5f, 2.0f);
  b->setName("ball");
  const std::string path = writeGrids(dir, "two.vdb", {a, b});

  auto names = io::listVdbGrids(path);
  ASSERT_TRUE(names.isOk()) << names.status().toString();
  EXPECT_EQ(*names, (std::vector<std::string>{"ball", "first"}));  // OpenVDB lists by name

  auto def = io::openVdb(path, {});
  ASSERT_TRUE(def.isOk()) << def.status().toString();
  EXPECT_EQ(def->gridName, "ball");
  ASSERT_EQ(def->notes.size(), 1u);
  EXPECT_THAT(def->notes[0], HasSubstr("\"first\""));
  EXPECT_THAT(def->notes[0], HasSubstr("\"ball\""));
  EXPECT_EQ(def->voxels, VdbVoxels::kSurface);
  // The file is closed and the values are delay-loaded: the source still reads them.
  Dag dag = buildOk(*def->source);
  const Coords expected = sorted(bruteForce(*b, VdbVoxels::kSurface, valueRegion(*b)));
  EXPECT_TRUE(sameCoords(expected, dagCoords(dag, def->indexOrigin)));

  VdbImportOptions opt;
  opt.grid = "first";
  auto first = io::openVdb(path, opt);
  ASSERT_TRUE(first.isOk()) << first.status().toString();
  EXPECT_TRUE(first->notes.empty());
  EXPECT_EQ(first->voxelCount, 1u);

  opt.grid = "nope";
  auto missing = io::openVdb(path, opt);
  ASSERT_FALSE(missing.isOk());
  EXPECT_EQ(missing.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(missing.status().message(), HasSubstr("\"nope\""));
  EXPECT_THAT(missing.status().message(), HasSubstr("\"ball\", \"first\""));
  EXPECT_THAT(missing.status().message(), HasSubstr(path));
}

TEST_F(VdbTest, WriteMaskAndBoolFilesAndReadThemBack) {
  TempDir dir;
  Rng rng(6);
  const Coords voxels = randomVoxels(rng, Coord(-30, 40, 2), 70, 200);
  auto grid = gridOf<openvdb::BoolGrid>(voxels);
  grid->setTransform(makeTransform(0.125, {3.0, 4.0, 5.0}));
  VdbImport imp = importOk(grid);
  Dag dag = buildOk(*imp.source);
  for (VdbGridType type : {VdbGridType::kMask, VdbGridType::kBool}) {
    VdbExportOptions ex;
    ex.type = type;
    ex.gridName = "scene";
    ex.metadata = imp.metadata;
    ex.metadata[kMetaError] = "0.0125";
    ex.metadata[kMetaSource] = "bunny.obj";
    const std::string path = dir.file(type == VdbGridType::kBool ? "b.vdb" : "m.vdb");
    Status s = io::writeVdb(path, dag, ex);
    ASSERT_TRUE(s.isOk()) << s.toString();

    openvdb::io::File file(path);
    file.open(false);
    openvdb::GridPtrVecPtr grids = file.getGrids();
    file.close();
    ASSERT_EQ(grids->size(), 1u);
    openvdb::GridBase::Ptr back = grids->front();
    EXPECT_EQ(back->getName(), "scene");
    if (type == VdbGridType::kBool) {
      ASSERT_TRUE(back->isType<openvdb::BoolGrid>());
      const auto& bg = static_cast<const openvdb::BoolGrid&>(*back);
      for (auto it = bg.cbeginValueOn(); it; ++it) EXPECT_TRUE(*it);
    } else {
      EXPECT_TRUE(back->isType<openvdb::MaskGrid>());
    }
    EXPECT_TRUE(sameCoords(voxels, activeCoordsAny(*back)));
    EXPECT_TRUE(sameMatrix(grid->transform(), back->transform()));
    EXPECT_THAT(back->getCreator(), HasSubstr("liblsvdag "));
    auto err = back->getMetadata<openvdb::FloatMetadata>("lsvdag_error");
    ASSERT_TRUE(err);
    EXPECT_FLOAT_EQ(err->value(), 0.0125f);
    auto src = back->getMetadata<openvdb::StringMetadata>("lsvdag_source");
    ASSERT_TRUE(src);
    EXPECT_EQ(src->value(), "bunny.obj");
    // The written file imports again to the same voxels.
    auto again = io::openVdb(path, {});
    ASSERT_TRUE(again.isOk()) << again.status().toString();
    Dag dag2 = buildOk(*again->source);
    EXPECT_TRUE(testing::identicalDags(dag, dag2));
  }
  // Only the two files: no temporary file left behind.
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 2u);
}

TEST_F(VdbTest, ExportWithoutImportMetadataCentresVoxels) {
  Dag dag = testing::buildFromVoxels(4, {{0, 0, 0}, {15, 3, 9}});
  dag.transform.origin[0] = -1.0;
  dag.transform.origin[1] = 2.0;
  dag.transform.origin[2] = 0.5;
  dag.transform.voxelSize = 0.25;
  auto back = exportOk(dag);
  ASSERT_TRUE(back);
  // The default grid: a BoolGrid (every reader opens it), class fog volume.
  EXPECT_TRUE(back->isType<openvdb::BoolGrid>());
  EXPECT_EQ(back->getGridClass(), openvdb::GRID_FOG_VOLUME);
  EXPECT_TRUE(sameCoords({{0, 0, 0}, {15, 3, 9}}, activeCoordsAny(*back)));
  const openvdb::Vec3d w = back->transform().indexToWorld(Coord(0, 0, 0));
  EXPECT_DOUBLE_EQ(w.x(), -1.0 + 0.125);
  EXPECT_DOUBLE_EQ(w.y(), 2.0 + 0.125);
  EXPECT_DOUBLE_EQ(w.z(), 0.5 + 0.125);
  EXPECT_DOUBLE_EQ(back->voxelSize().x(), 0.25);
  // Import metadata that does not match the transform is ignored.
  VdbExportOptions ex;
  ex.metadata[io::kVdbMetaIndexOrigin] = "800 0 0";
  ex.metadata[io::kVdbMetaTranslation] = "0 0 0";
  auto ignored = exportOk(dag, ex);
  ASSERT_TRUE(ignored);
  EXPECT_TRUE(sameCoords({{0, 0, 0}, {15, 3, 9}}, activeCoordsAny(*ignored)));
}

TEST_F(VdbTest, LodExportIsMaxPooling) {
  Rng rng(7);
  std::vector<testing::Voxel> voxels;
  for (int i = 0; i < 3000; ++i) voxels.push_back({rng.below(64), rng.below(64), rng.below(64)});
  Dag dag = testing::buildFromVoxels(6, voxels);
  dag.transform.voxelSize = 0.5;
  dag.transform.origin[0] = 10.0;
  for (int lod : {1, 2, 3}) {
    SCOPED_TRACE(lod);
    Coords expected;
    for (const auto& v : voxels) expected.push_back({v[0] >> lod, v[1] >> lod, v[2] >> lod});
    expected = sorted(expected);
    VdbExportOptions ex;
    ex.lod = lod;
    auto back = exportOk(dag, ex);
    ASSERT_TRUE(back);
    EXPECT_TRUE(sameCoords(expected, activeCoordsAny(*back)));
    const double vs = 0.5 * (1 << lod);
    EXPECT_DOUBLE_EQ(back->voxelSize().x(), vs);
    EXPECT_DOUBLE_EQ(back->transform().indexToWorld(Coord(0, 0, 0)).x(), 10.0 + 0.5 * vs);
  }
  VdbExportOptions bad;
  bad.lod = 7;
  auto r = io::exportGrid(dag, bad);
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
}

TEST_F(VdbTest, ExportBuildsLeavesFromHeightThreeNodes) {
  // A solid 128^3 cube (2^21 voxels) is one distinct height-3 node reached
  // 4096 times: the export makes 4096 leaves from one memoised mask.
  auto grid = openvdb::MaskGrid::create();
  grid->tree().addTile(2, Coord(0, 0, 0), true, true);
  VdbImport imp = importOk(grid);
  Dag solid = buildOk(*imp.source);
  EXPECT_EQ(solid.leaves.size(), 1u);
  EXPECT_EQ(solid.nodeCount(3), 1u);
  for (VdbGridType type : {VdbGridType::kMask, VdbGridType::kBool}) {
    VdbExportOptions ex;
    ex.type = type;
    auto back = exportOk(solid, ex);
    ASSERT_TRUE(back);
    EXPECT_EQ(back->activeVoxelCount(), 128u * 128 * 128);
    EXPECT_EQ(back->baseTree().leafCount(), 16u * 16 * 16);
  }
}

// ---------------------------------------------------------------------------
// Errors.

TEST_F(VdbTest, RefusesTransformsOtherThanUniformScale) {
  auto grid = gridOf<openvdb::MaskGrid>({{1, 1, 1}});
  grid->setName("odd");
  openvdb::Mat4d nonUniform = openvdb::Mat4d::identity();
  nonUniform(0, 0) = 1.0;
  nonUniform(1, 1) = 2.0;
  nonUniform(2, 2) = 1.0;
  grid->setTransform(openvdb::math::Transform::createLinearTransform(nonUniform));
  auto r = io::importGrid(grid, {});
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidInput);
  EXPECT_THAT(r.status().message(), HasSubstr("\"odd\""));
  EXPECT_THAT(r.status().message(), HasSubstr("uniform"));

  auto rotated = openvdb::math::Transform::createLinearTransform(0.5);
  rotated->preRotate(0.3, openvdb::math::Y_AXIS);
  grid->setTransform(rotated);
  r = io::importGrid(grid, {});
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidInput);
  EXPECT_THAT(r.status().message(), HasSubstr("\"odd\""));

  auto mirrored = openvdb::math::Transform::createLinearTransform(-0.5);
  grid->setTransform(mirrored);
  EXPECT_FALSE(io::importGrid(grid, {}).isOk());

  grid->setTransform(openvdb::math::Transform::createFrustumTransform(
      openvdb::BBoxd(openvdb::Vec3d(0), openvdb::Vec3d(10)), 0.5, 2.0, 1.0));
  r = io::importGrid(grid, {});
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidInput);
  EXPECT_THAT(r.status().message(), HasSubstr("not linear"));
}

TEST_F(VdbTest, RefusesScenesBeyondTwentyLevels) {
  auto grid = gridOf<openvdb::MaskGrid>({{0, 0, 0}, {1 << 20, 5, 5}});
  auto r = io::importGrid(grid, {});
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kOutOfRange);
  EXPECT_THAT(r.status().message(), HasSubstr("1048577"));

  auto fits = gridOf<openvdb::MaskGrid>({{-8, 0, 0}, {(1 << 20) - 9, 5, 5}});
  VdbImport imp = importOk(fits);
  EXPECT_EQ(imp.source->levels(), 20);

  VdbImportOptions opt;
  opt.minLevels = 21;
  r = io::importGrid(fits, opt);
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kOutOfRange);
  opt.minLevels = -1;
  r = io::importGrid(fits, opt);
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
}

TEST_F(VdbTest, RefusesModesTheGridCannotHave) {
  auto boolGrid = gridOf<openvdb::BoolGrid>({{1, 2, 3}});
  boolGrid->setName("flags");
  VdbImportOptions opt;
  opt.threshold = 0.5;
  auto r = io::importGrid(boolGrid, opt);
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(r.status().message(), HasSubstr("threshold"));
  EXPECT_THAT(r.status().message(), HasSubstr("\"flags\""));

  auto mask = gridOf<openvdb::MaskGrid>({{1, 2, 3}});
  for (VdbVoxels mode : {VdbVoxels::kSurface, VdbVoxels::kInterior}) {
    VdbImportOptions m;
    m.voxels = mode;
    r = io::importGrid(mask, m);
    ASSERT_FALSE(r.isOk());
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(r.status().message(), HasSubstr("scalar"));
  }

  auto fog = openvdb::FloatGrid::create(0.0f);
  fog->tree().setValueOn(Coord(0, 0, 0), 1.0f);
  VdbImportOptions both;
  both.voxels = VdbVoxels::kSurface;
  both.threshold = 0.1;
  EXPECT_EQ(io::importGrid(fog, both).status().code(), StatusCode::kInvalidArgument);
  VdbImportOptions nan;
  nan.threshold = std::nan("");
  EXPECT_EQ(io::importGrid(fog, nan).status().code(), StatusCode::kInvalidArgument);
  VdbImportOptions high;
  high.threshold = 2.0;  // nothing left
  r = io::importGrid(fog, high);
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidInput);
  EXPECT_THAT(r.status().message(), HasSubstr("no voxel"));

  auto inverted = openvdb::FloatGrid::create(-1.0f);
  inverted->tree().setValueOn(Coord(0, 0, 0), 1.0f);
  VdbImportOptions interior;
  interior.voxels = VdbVoxels::kInterior;
  r = io::importGrid(inverted, interior);
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidInput);
  EXPECT_THAT(r.status().message(), HasSubstr("background"));

  auto ints = openvdb::Int32Grid::create(0);
  ints->setName("labels");
  ints->tree().setValueOn(Coord(0, 0, 0), 7);
  r = io::importGrid(ints, {});
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidInput);
  EXPECT_THAT(r.status().message(), HasSubstr("int32"));
  EXPECT_THAT(r.status().message(), HasSubstr("\"labels\""));

  EXPECT_EQ(io::importGrid(nullptr, {}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(io::importGrid(openvdb::MaskGrid::create(), {}).status().code(),
            StatusCode::kInvalidInput);  // empty
}

TEST_F(VdbTest, BadFilesFailCleanly) {
  TempDir dir;
  const std::string missing = dir.file("missing.vdb");
  auto r = io::openVdb(missing, {});
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kIoError);
  EXPECT_THAT(r.status().message(), HasSubstr(missing));
  EXPECT_EQ(io::listVdbGrids(missing).status().code(), StatusCode::kIoError);
  EXPECT_EQ(io::openVdb(dir.path(), {}).status().code(), StatusCode::kIoError);

  const std::string garbage = dir.write("garbage.vdb", std::string(1000, 'x'));
  r = io::openVdb(garbage, {});
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidInput);
  EXPECT_THAT(r.status().message(), HasSubstr(garbage));
  const std::string empty = dir.write("empty.vdb", "");
  EXPECT_EQ(io::openVdb(empty, {}).status().code(), StatusCode::kInvalidInput);

  // Every kind of truncation of a real file: an error naming the file, or a
  // grid that still builds; never a crash.
  auto sphere = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(6.0f, openvdb::Vec3f(0.0f),
                                                                         0.5f, 3.0f);
  const std::string good = writeGrids(dir, "good.vdb", {sphere});
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000u);
  {
    auto whole = io::openVdb(good, {});  // an unnamed grid is listed as "[0]"
    ASSERT_TRUE(whole.isOk()) << whole.status().toString();
    EXPECT_GT(whole->voxelCount, 0u);
  }
  std::vector<size_t> cuts{4, 8, 20, 60, 100, 300};
  for (size_t k = 1; k < 16; ++k) cuts.push_back(bytes.size() * k / 16);
  cuts.push_back(bytes.size() - 1);
  for (size_t cut : cuts) {
    SCOPED_TRACE(cut);
    const std::string path = dir.write("cut.vdb", bytes.substr(0, cut));
    auto imp = io::openVdb(path, {});
    if (!imp.isOk()) {
      EXPECT_THAT(imp.status().message(), HasSubstr(path));
      continue;
    }
    auto dag = buildDag(*imp->source);
    if (!dag.isOk()) {
      EXPECT_THAT(dag.status().message(), HasSubstr(path));
    }
  }
  // An empty file without grids.
  const std::string none = writeGrids(dir, "none.vdb", {});
  r = io::openVdb(none, {});
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidInput);
}

TEST_F(VdbTest, WriteFailuresLeaveNoFile) {
  TempDir dir;
  Dag dag = testing::buildFromVoxels(3, {{1, 1, 1}});
  const std::string path = dir.file("no/such/dir/out.vdb");
  Status s = io::writeVdb(path, dag, {});
  ASSERT_FALSE(s.isOk());
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_THAT(s.message(), HasSubstr(path));
  EXPECT_FALSE(std::filesystem::exists(path));

  Dag broken = dag;
  broken.leaves[0] = 0;  // malformed: an empty leaf
  const std::string out = dir.file("broken.vdb");
  s = io::writeVdb(out, broken, {});
  ASSERT_FALSE(s.isOk());
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr(out));
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST_F(VdbTest, ShortWritesLeaveNoFile) {
  // A file-size limit makes every write past it fail (EFBIG), as a full disk would.
  TempDir dir;
  Rng rng(8);
  std::vector<testing::Voxel> voxels;
  for (int i = 0; i < 20000; ++i)
    voxels.push_back({rng.below(256), rng.below(256), rng.below(256)});
  Dag dag = testing::buildFromVoxels(8, voxels);
  const std::string path = dir.file("big.vdb");
  struct rlimit old;
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
  struct rlimit small = old;
  small.rlim_cur = 4096;
  void (*oldHandler)(int) = std::signal(SIGXFSZ, SIG_IGN);
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  const Status s = io::writeVdb(path, dag, {});
  setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, oldHandler);
  ASSERT_FALSE(s.isOk());
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_THAT(s.message(), HasSubstr(path));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
  // Without the limit it works.
  EXPECT_TRUE(io::writeVdb(path, dag, {}).isOk());
}

TEST_F(VdbTest, VoxelModeNames) {
  for (VdbVoxels v :
       {VdbVoxels::kAuto, VdbVoxels::kActive, VdbVoxels::kSurface, VdbVoxels::kInterior}) {
    auto parsed = io::parseVdbVoxels(io::vdbVoxelsName(v));
    ASSERT_TRUE(parsed.isOk());
    EXPECT_EQ(*parsed, v);
  }
  EXPECT_EQ(io::parseVdbVoxels("solid").status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(io::isVdbPath("a/b/Smoke.VDB"));
  EXPECT_FALSE(io::isVdbPath("smoke.vdb.gz"));
}

}  // namespace
}  // namespace lsvdag
