// .nvdb export (lsvdag/io/nanovdb_io.h): read back with nanovdb::io::readGrid,
// the same active voxels, voxel for voxel, and the same transform as the
// .vdb export of the same scene, at several levels, with a level of detail,
// after the lossy pass and for an imported grid's index coordinates; NanoVDB's
// validator and full checksum; the size estimates; and the refusals, which
// leave no file.
#include <gmock/gmock.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "io/vdb/vdb_test_support.h"
#include "lsvdag/io/nanovdb_io.h"
#include "lsvdag/io/scene_io.h"
#include "lsvdag/lossy.h"
#include "support/nanovdb_reader.h"
#include "support/run_app.h"

namespace lsvdag {
namespace {

using io::NanoVdbExportOptions;
using io::NanoVdbGridType;
using ::testing::HasSubstr;
using testing::IndexCoords;
using testing::TempDir;

Dag sampleScene(int levels) {
  io::SceneOptions o;
  o.levels = levels;
  Result<io::Scene> s = io::readScene(LSVDAG_SAMPLE_MESH, o);
  EXPECT_TRUE(s.isOk()) << s.status().toString();
  return s.isOk() ? std::move(s->dag) : Dag{};
}

// The index-to-world maps of the two grids agree at `c`.
template <typename NanoGridT>
void expectSamePlace(const NanoGridT& nano, const openvdb::GridBase& vdb,
                     const std::array<int32_t, 3>& c) {
  const nanovdb::Vec3d w = nano.indexToWorld(nanovdb::Vec3d(c[0], c[1], c[2]));
  const openvdb::Vec3d v = vdb.transform().indexToWorld(openvdb::Coord(c[0], c[1], c[2]));
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(w[a], v[a], 1e-9 * (1 + std::fabs(v[a]))) << "axis " << a;
  }
}

// Writes `dag` as .vdb and as .nvdb of both grid types and compares them.
void expectSameAsVdb(const Dag& dag, int lod, const Metadata& meta = {}) {
  TempDir dir;
  io::VdbExportOptions v;
  v.lod = lod;
  v.metadata = meta;
  const std::string vdbPath = dir.file("scene.vdb");
  ASSERT_TRUE(io::writeVdb(vdbPath, dag, v).isOk());
  const openvdb::GridBase::Ptr vdb = testing::readVdbGrid(vdbPath);
  ASSERT_TRUE(vdb);
  const IndexCoords expected = testing::vdbFileActiveVoxels(vdbPath);
  uint64_t voxels = voxelCount(dag);
  if (lod > 0) {
    Result<Dag> coarse = coarsen(dag, lod);
    ASSERT_TRUE(coarse.isOk());
    voxels = voxelCount(*coarse);
  }
  ASSERT_EQ(expected.size(), voxels);
  ASSERT_FALSE(expected.empty());

  for (NanoVdbGridType type : {NanoVdbGridType::kFloat, NanoVdbGridType::kMask}) {
    SCOPED_TRACE(io::nanoVdbGridTypeName(type));
    NanoVdbExportOptions n;
    n.type = type;
    n.lod = lod;
    n.metadata = meta;
    const std::string path =
        dir.file(std::string("scene-") + io::nanoVdbGridTypeName(type) + ".nvdb");
    Status s = io::writeNanoVdb(path, dag, n);
    ASSERT_TRUE(s.isOk()) << s.toString();
    auto handle = testing::readNanoVdb(path);
    // The file is the header, the grid's metadata and the grid's bytes.
    EXPECT_LT(testing::readBytes(path).size() - handle.size(), 1024u);
    // Exact but for the internal nodes of an index origin that is not a
    // multiple of 4096 (an imported grid's): one more upper and lower here.
    const double estimate = io::nanoVdbGridBytes(dag, type, lod);
    const double slack = meta.count(io::kVdbMetaIndexOrigin)
                             ? double(nanovdb::NanoUpper<float>::memUsage() +
                                      nanovdb::NanoLower<float>::memUsage() + 32)
                             : 0.0;
    EXPECT_NEAR(estimate, double(handle.size()), 0.02 * double(handle.size()) + slack);
    EXPECT_GE(io::nanoVdbExportBytes(dag, type, lod), double(handle.size()));
    if (type == NanoVdbGridType::kFloat) {
      const nanovdb::NanoGrid<float>* g = handle.grid<float>();
      ASSERT_NE(g, nullptr);
      EXPECT_TRUE(g->isFogVolume());
      EXPECT_EQ(g->tree().background(), 0.0f);
      EXPECT_TRUE(testing::nanoGridChecksOut(*g));
      EXPECT_STREQ(g->gridName(), "voxels");
      EXPECT_EQ(g->activeVoxelCount(), expected.size());
      uint64_t notOne = 0;
      const IndexCoords got = testing::nanoActiveVoxels(
          *g, [&](const nanovdb::Coord&, float value) { notOne += value != 1.0f; });
      EXPECT_EQ(notOne, 0u);
      EXPECT_TRUE(got == expected) << got.size() << " voxels, expected " << expected.size();
      EXPECT_DOUBLE_EQ(g->voxelSize()[0], vdb->voxelSize()[0]);
      expectSamePlace(*g, *vdb, expected.front());
      expectSamePlace(*g, *vdb, expected.back());
      // Sampled through an accessor, as a renderer reads it: 1 in, 0 out.
      auto acc = g->getAccessor();
      const auto& c = expected.front();
      EXPECT_EQ(acc.getValue(nanovdb::Coord(c[0], c[1], c[2])), 1.0f);
      EXPECT_EQ(acc.getValue(nanovdb::Coord(c[0] - 100000, c[1], c[2])), 0.0f);
    } else {
      const nanovdb::NanoGrid<nanovdb::ValueMask>* g = handle.grid<nanovdb::ValueMask>();
      ASSERT_NE(g, nullptr);
      EXPECT_EQ(g->gridClass(), nanovdb::GridClass::Topology);
      EXPECT_TRUE(testing::nanoGridChecksOut(*g));
      EXPECT_EQ(g->activeVoxelCount(), expected.size());
      const IndexCoords got = testing::nanoActiveVoxels(*g);
      EXPECT_TRUE(got == expected) << got.size() << " voxels, expected " << expected.size();
      expectSamePlace(*g, *vdb, expected.back());
    }
  }
}

TEST(NanoVdbExport, SampleMeshMatchesTheVdbExportAtSeveralLevels) {
  for (int levels : {5, 8, 9}) {
    SCOPED_TRACE("levels " + std::to_string(levels));
    expectSameAsVdb(sampleScene(levels), 0);
  }
}

TEST(NanoVdbExport, LevelOfDetailMatchesTheVdbExport) {
  const Dag dag = sampleScene(9);
  for (int lod : {1, 2, 9}) {
    SCOPED_TRACE("lod " + std::to_string(lod));
    expectSameAsVdb(dag, lod);
  }
}

TEST(NanoVdbExport, LossySceneMatchesTheVdbExport) {
  Result<LossyResult> lossy = compressLossy(sampleScene(8), LossyOptions{});
  ASSERT_TRUE(lossy.isOk()) << lossy.status().toString();
  ASSERT_GT(lossy->stats.voxelsChanged, 0u);
  Metadata meta;
  meta[kMetaError] = "0.01";
  expectSameAsVdb(lossy->dag, 0, meta);
}

TEST(NanoVdbExport, ImportedGridKeepsItsIndexCoordinatesAndTransform) {
  openvdb::initialize();
  testing::Rng rng(11);
  const vdbtest::Coords voxels = vdbtest::randomVoxels(rng, openvdb::Coord(-30, 40, -200), 70, 300);
  auto grid = vdbtest::gridOf<openvdb::MaskGrid>(voxels);
  grid->setTransform(vdbtest::makeTransform(0.25, {3.0, -4.0, 5.5}));
  io::VdbImport imp = vdbtest::importOk(grid);
  const Dag dag = vdbtest::buildOk(*imp.source);
  TempDir dir;
  NanoVdbExportOptions n;
  n.metadata = imp.metadata;
  const std::string path = dir.file("imported.nvdb");
  ASSERT_TRUE(io::writeNanoVdb(path, dag, n).isOk());
  auto handle = testing::readNanoVdb(path);
  const nanovdb::NanoGrid<float>* g = handle.grid<float>();
  ASSERT_NE(g, nullptr);
  IndexCoords original;
  for (const auto& c : vdbtest::sorted(voxels)) {
    original.push_back({int32_t(c[0]), int32_t(c[1]), int32_t(c[2])});
  }
  EXPECT_TRUE(testing::nanoActiveVoxels(*g) == original);
  expectSamePlace(*g, *grid, original.front());
  expectSamePlace(*g, *grid, original.back());
  // And the same as the .vdb export.
  expectSameAsVdb(dag, 0, imp.metadata);
}

TEST(NanoVdbExport, EmptySceneGivesAnEmptyGrid) {
  TempDir dir;
  for (NanoVdbGridType type : {NanoVdbGridType::kFloat, NanoVdbGridType::kMask}) {
    NanoVdbExportOptions n;
    n.type = type;
    const std::string path = dir.file(std::string(io::nanoVdbGridTypeName(type)) + ".nvdb");
    Status s = io::writeNanoVdb(path, testing::emptyDag(5), n);
    ASSERT_TRUE(s.isOk()) << s.toString();
    auto handle = testing::readNanoVdb(path);
    ASSERT_NE(handle.gridMetaData(), nullptr);
    EXPECT_EQ(handle.gridMetaData()->activeVoxelCount(), 0u);
  }
}

TEST(NanoVdbExport, OutputIsAFunctionOfTheScene) {
  const Dag dag = sampleScene(7);
  TempDir dir;
  ASSERT_TRUE(io::writeNanoVdb(dir.file("a.nvdb"), dag).isOk());
  ASSERT_TRUE(io::writeNanoVdb(dir.file("b.nvdb"), dag).isOk());
  EXPECT_TRUE(testing::readBytes(dir.file("a.nvdb")) == testing::readBytes(dir.file("b.nvdb")));
}

TEST(NanoVdbExport, ProgressPhasesAndCancel) {
  const Dag dag = sampleScene(9);  // leaves are reported 4096 at a time
  TempDir dir;
  std::vector<std::string> phases;
  NanoVdbExportOptions n;
  n.progress = [&](const Progress& p) {
    if (phases.empty() || phases.back() != p.phase) phases.push_back(p.phase);
    return true;
  };
  ASSERT_TRUE(io::writeNanoVdb(dir.file("p.nvdb"), dag, n).isOk());
  EXPECT_THAT(phases, ::testing::Contains(std::string("convert")));
  EXPECT_EQ(phases.back(), "write");
  for (const char* stopAt : {"export", "convert", "write"}) {
    SCOPED_TRACE(stopAt);
    TempDir d;
    n.progress = [&](const Progress& p) { return std::string(p.phase) != stopAt; };
    Status s = io::writeNanoVdb(d.file("c.nvdb"), dag, n);
    EXPECT_EQ(s.code(), StatusCode::kCancelled) << s.toString();
    EXPECT_TRUE(testing::listDir(d.path()).empty());
  }
}

TEST(NanoVdbExport, RefusalsNameTheFileAndLeaveNothing) {
  const Dag dag = sampleScene(9);
  TempDir dir;
  const std::string path = dir.file("out.nvdb");

  NanoVdbExportOptions n;
  n.memoryLimit = 8u << 20;  // the float grid needs about 50 MiB, the mask grid 5
  Status s = io::writeNanoVdb(path, dag, n);
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange) << s.toString();
  EXPECT_THAT(s.message(), HasSubstr(path));
  EXPECT_THAT(s.message(), HasSubstr("memory limit"));
  EXPECT_THAT(s.message(), HasSubstr("a coarser level of detail fits (--lod 2)"));
  EXPECT_TRUE(testing::listDir(dir.path()).empty());
  n.type = NanoVdbGridType::kMask;  // about 3 MiB: fits
  EXPECT_TRUE(io::writeNanoVdb(path, dag, n).isOk());
  ASSERT_EQ(std::remove(path.c_str()), 0);

  n = {};
  n.lod = 10;
  s = io::writeNanoVdb(path, dag, n);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s.toString();
  EXPECT_THAT(s.message(), HasSubstr(path));

  s = io::writeNanoVdb(dir.file("missing/out.nvdb"), dag);
  EXPECT_EQ(s.code(), StatusCode::kIoError) << s.toString();
  EXPECT_THAT(s.message(), HasSubstr("missing/out.nvdb"));
  EXPECT_TRUE(testing::listDir(dir.path()).empty());
}

TEST(NanoVdbExport, GridTypeNamesAndPaths) {
  EXPECT_STREQ(io::nanoVdbGridTypeName(NanoVdbGridType::kFloat), "float");
  EXPECT_STREQ(io::nanoVdbGridTypeName(NanoVdbGridType::kMask), "mask");
  EXPECT_EQ(*io::parseNanoVdbGridType("mask"), NanoVdbGridType::kMask);
  EXPECT_FALSE(io::parseNanoVdbGridType("bool").isOk());
  EXPECT_TRUE(io::isNanoVdbPath("a/B.NVDB"));
  EXPECT_FALSE(io::isNanoVdbPath("a.vdb"));
  EXPECT_EQ(io::sceneFormatOf("x.nvdb"), io::SceneFormat::kNvdb);
  EXPECT_STREQ(io::sceneFormatName(io::SceneFormat::kNvdb), ".nvdb");
  // Output only: reading one is refused, saying so.
  TempDir dir;
  const std::string path = dir.write("in.nvdb", "NanoVDB");
  Result<io::Scene> s = io::readScene(path);
  ASSERT_FALSE(s.isOk());
  EXPECT_EQ(s.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.status().message(), HasSubstr("NanoVDB input is not read"));
  EXPECT_THAT(s.status().message(), HasSubstr(path));
}

}  // namespace
}  // namespace lsvdag
