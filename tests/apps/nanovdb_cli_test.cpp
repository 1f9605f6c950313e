// lsvdag-convert's .nvdb output: the grid NanoVDB reads back holds the
// voxels lsvdag-info counts and those of the .vdb output, voxel for voxel
// (with --lod too); NanoVDB's own tools (nanovdb_validate, nanovdb_print)
// accept it when they are installed; bad inputs are clear errors that leave
// no file; .nvdb input is refused as such.
#include <gtest/gtest.h>
#include <unistd.h>

#include <string>
#include <vector>

#include "support/nanovdb_reader.h"
#include "support/run_app.h"
#include "support/test_support.h"

namespace lsvdag::testing {
namespace {

const std::string kConvert = LSVDAG_CONVERT_EXE;
const std::string kInfo = LSVDAG_INFO_EXE;
const std::string kSample = LSVDAG_SAMPLE_MESH;
const std::string kValidate = "/usr/bin/nanovdb_validate";
const std::string kPrint = "/usr/bin/nanovdb_print";

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// The number after "key": in lsvdag-info's JSON.
uint64_t jsonNumber(const std::string& json, const std::string& key) {
  const size_t at = json.find("\"" + key + "\": ");
  if (at == std::string::npos) return 0;
  return std::stoull(json.substr(at + key.size() + 4));
}

void convertOk(const std::vector<std::string>& args) {
  const AppRun r = runApp(kConvert, args);
  ASSERT_EQ(r.exitCode, 0) << r.err;
}

IndexCoords nvdbVoxels(const std::string& path, uint64_t* count) {
  auto handle = readNanoVdb(path);
  const nanovdb::NanoGrid<float>* g = handle.grid<float>();
  if (g == nullptr) {
    ADD_FAILURE() << path << " holds no float grid";
    return {};
  }
  EXPECT_TRUE(g->isFogVolume());
  EXPECT_TRUE(nanoGridChecksOut(*g));
  *count = g->activeVoxelCount();
  return nanoActiveVoxels(*g);
}

TEST(NanoVdbCli, SameVoxelsAsLsvdagInfoAndTheVdbOutput) {
  TempDir dir;
  for (const char* levels : {"6", "9"}) {
    SCOPED_TRACE(std::string("levels ") + levels);
    const std::string nvdb = dir.file(std::string("k") + levels + ".nvdb");
    const std::string vdb = dir.file(std::string("k") + levels + ".vdb");
    const AppRun r = runApp(kConvert, {kSample, nvdb, "--levels", levels});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    // The summary gives the written size.
    const std::string size = std::to_string(readBytes(nvdb).size());
    EXPECT_TRUE(has(r.out, nvdb + ": " + size + " bytes written")) << r.out;
    convertOk({kSample, vdb, "--levels", levels, "-q"});
    const AppRun info = runApp(kInfo, {kSample, "--levels", levels, "--json"});
    ASSERT_EQ(info.exitCode, 0) << info.err;
    uint64_t count = 0;
    const IndexCoords got = nvdbVoxels(nvdb, &count);
    EXPECT_EQ(count, jsonNumber(info.out, "voxels"));
    EXPECT_EQ(got.size(), count);
    EXPECT_TRUE(got == vdbFileActiveVoxels(vdb));
  }
}

TEST(NanoVdbCli, LodLikeTheVdbOutputAndLossyInput) {
  TempDir dir;
  const std::string scene = dir.file("lossy.lsvdag");
  convertOk({kSample, scene, "--levels", "9", "--lossy", "-q"});
  for (const char* lod : {"0", "2"}) {
    SCOPED_TRACE(std::string("--lod ") + lod);
    const std::string nvdb = dir.file(std::string("l") + lod + ".nvdb");
    const std::string vdb = dir.file(std::string("l") + lod + ".vdb");
    const AppRun r = runApp(kConvert, {scene, nvdb, "--lod", lod});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    if (std::string(lod) != "0") {
      EXPECT_TRUE(has(r.out, "(before --lod 2)")) << r.out;
    }
    convertOk({scene, vdb, "--lod", lod, "-q"});
    uint64_t count = 0;
    const IndexCoords got = nvdbVoxels(nvdb, &count);
    EXPECT_TRUE(got == vdbFileActiveVoxels(vdb)) << got.size();
    if (std::string(lod) == "0") {
      const AppRun info = runApp(kInfo, {scene, "--json"});
      ASSERT_EQ(info.exitCode, 0) << info.err;
      EXPECT_EQ(count, jsonNumber(info.out, "voxels"));
    }
  }
}

TEST(NanoVdbCli, NanoVdbToolsAcceptTheOutput) {
  if (::access(kValidate.c_str(), X_OK) != 0 || ::access(kPrint.c_str(), X_OK) != 0) {
    GTEST_SKIP() << "nanovdb_validate or nanovdb_print is not installed (libnanovdb-tools)";
  }
  TempDir dir;
  for (const char* type : {"float", "mask"}) {
    SCOPED_TRACE(type);
    const std::string out = dir.file(std::string(type) + ".nvdb");
    convertOk({kSample, out, "--levels", "8", "--nvdb-type", type, "-q"});
    AppRun r = runApp(kValidate, {"-v", out});
    EXPECT_EQ(r.exitCode, 0) << r.out << r.err;
    EXPECT_TRUE(has(r.out, "\"voxels\": passed")) << r.out;
    r = runApp(kPrint, {out});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(has(r.out, "voxels")) << r.out;
    EXPECT_TRUE(has(r.out, std::string(type) == "float" ? "float  FOG" : "Mask  TOPO")) << r.out;
    EXPECT_TRUE(has(r.out, "188861")) << r.out;  // the active voxels at L = 8
  }
}

TEST(NanoVdbCli, BadInputsAreClearErrorsAndLeaveNoFile) {
  TempDir dir;
  const std::string out = dir.file("out.nvdb");
  // A folder that does not exist.
  AppRun r = runApp(kConvert, {kSample, dir.file("missing/out.nvdb"), "--levels", "6"});
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_TRUE(has(r.err, "does not exist")) << r.err;
  // --lod past the levels.
  r = runApp(kConvert, {kSample, out, "--levels", "6", "--lod", "7"});
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_TRUE(has(r.err, "--lod 7")) << r.err;
  // A memory limit too small for the grids.
  r = runApp(kConvert, {kSample, out, "--levels", "10", "--memory-limit", "80M"});
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_TRUE(has(r.err, "out.nvdb: cannot export: the NanoVDB export would take about")) << r.err;
  EXPECT_TRUE(has(r.err, "--lod ")) << r.err;
  // --nvdb-type with another output, and a type that does not exist.
  r = runApp(kConvert, {kSample, dir.file("out.vdb"), "--levels", "6", "--nvdb-type", "mask"});
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_TRUE(has(r.err, "--nvdb-type applies to .nvdb output only")) << r.err;
  r = runApp(kConvert, {kSample, out, "--levels", "6", "--nvdb-type", "bool"});
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_TRUE(listDir(dir.path()).empty());

  // An existing output is kept without --force, replaced with it.
  const std::string kept = dir.write("kept.nvdb", "keep me");
  r = runApp(kConvert, {kSample, kept, "--levels", "6"});
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_TRUE(has(r.err, "exists")) << r.err;
  EXPECT_EQ(readBytes(kept), "keep me");
  convertOk({kSample, kept, "--levels", "6", "-q", "--force"});
  EXPECT_NE(readBytes(kept), "keep me");
  EXPECT_EQ(listDir(dir.path()), std::vector<std::string>{"kept.nvdb"});

  // .nvdb input: not an unknown extension, but NanoVDB input not read.
  r = runApp(kConvert, {kept, dir.file("back.lsvdag")});
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_TRUE(has(r.err, "NanoVDB input is not read")) << r.err;
  r = runApp(kInfo, {kept});
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_TRUE(has(r.err, "NanoVDB input is not read")) << r.err;
  EXPECT_EQ(listDir(dir.path()), std::vector<std::string>{"kept.nvdb"});
}

}  // namespace
}  // namespace lsvdag::testing
