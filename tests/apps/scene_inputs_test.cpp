// lsvdag-info, lsvdag-diff and lsvdag-render on a mesh, a .vdb and a .svdag
// input, built in memory: the same answers as on the .lsvdag that
// lsvdag-convert makes of it, and clear errors (exit 1 or 2, nothing written)
// for bad inputs and options.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "support/run_app.h"
#include "support/test_support.h"

namespace lsvdag::testing {
namespace {

const std::string kConvert = LSVDAG_CONVERT_EXE;
const std::string kInfo = LSVDAG_INFO_EXE;
const std::string kDiff = LSVDAG_DIFF_EXE;
const std::string kRender = LSVDAG_RENDER_EXE;
const std::string kSample = LSVDAG_SAMPLE_MESH;

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// The text of `key`'s value in a flat-enough JSON object: a number, a string,
// or a whole array or object.
std::string field(const std::string& json, const std::string& key) {
  const std::string tag = "\"" + key + "\": ";
  size_t at = json.find(tag);
  if (at == std::string::npos) return "<missing " + key + ">";
  at += tag.size();
  size_t end = at;
  int depth = 0;
  for (; end < json.size(); ++end) {
    const char c = json[end];
    if (c == '[' || c == '{') ++depth;
    if (c == ']' || c == '}') {
      if (depth == 0) break;
      if (--depth == 0) {
        ++end;
        break;
      }
    }
    if (c == ',' && depth == 0) break;
  }
  return json.substr(at, end - at);
}

// What lsvdag-info --json says about the scene itself.
void expectSameScene(const std::string& built, const std::string& file, bool sameGrid = true) {
  for (const char* key :
       {"levels", "voxels", "nodes", "nodes_per_height", "bytes_svdag", "bytes_paper"}) {
    EXPECT_EQ(field(built, key), field(file, key)) << key;
  }
  if (sameGrid) {
    EXPECT_EQ(field(built, "grid"), field(file, "grid"));
  }
}

class SceneInputs : public ::testing::Test {
 protected:
  void SetUp() override {
    mesh_ = kSample;
    // The same scene as a .vdb and a .svdag, and each converted to .lsvdag.
    ASSERT_EQ(runApp(kConvert, {mesh_, dir_.file("mesh.lsvdag"), "-l", "6", "-q"}).exitCode, 0);
    ASSERT_EQ(runApp(kConvert, {mesh_, dir_.file("knot.vdb"), "-l", "6", "-q"}).exitCode, 0);
    ASSERT_EQ(runApp(kConvert, {mesh_, dir_.file("knot.svdag"), "-l", "6", "-q"}).exitCode, 0);
    ASSERT_EQ(runApp(kConvert, {dir_.file("knot.vdb"), dir_.file("vdb.lsvdag"), "-q"}).exitCode, 0);
    ASSERT_EQ(runApp(kConvert, {dir_.file("knot.svdag"), dir_.file("svdag.lsvdag"), "-q"}).exitCode,
              0);
  }

  TempDir dir_;
  std::string mesh_;
};

TEST_F(SceneInputs, InfoGivesTheConvertedFilesAnswers) {
  struct Case {
    std::vector<std::string> built;
    std::string file;
    bool sameGrid;
  };
  for (const Case& c :
       std::vector<Case>{{{mesh_, "--levels", "6"}, dir_.file("mesh.lsvdag"), true},
                         {{dir_.file("knot.vdb")}, dir_.file("vdb.lsvdag"), true},
                         // .svdag keeps positions in float32
                         {{dir_.file("knot.svdag")}, dir_.file("svdag.lsvdag"), false}}) {
    SCOPED_TRACE(c.built[0]);
    std::vector<std::string> args = c.built;
    args.push_back("--json");
    const AppRun built = runApp(kInfo, args);
    ASSERT_EQ(built.exitCode, 0) << built.err;
    EXPECT_EQ(field(built.out, "built_in_memory"), "true");
    const AppRun file = runApp(kInfo, {c.file, "--json"});
    ASSERT_EQ(file.exitCode, 0) << file.err;
    expectSameScene(built.out, file.out, c.sameGrid);
    EXPECT_EQ(field(built.out, "voxels"), "11756");

    const AppRun text = runApp(kInfo, c.built);
    ASSERT_EQ(text.exitCode, 0) << text.err;
    EXPECT_TRUE(has(text.out, "built in memory")) << text.out;
    EXPECT_TRUE(has(text.out, "voxels      11756")) << text.out;
    EXPECT_FALSE(has(text.out, "sections")) << text.out;
  }
  // The metadata says how the scene was made.
  const AppRun vdb = runApp(kInfo, {dir_.file("knot.vdb"), "--json"});
  EXPECT_TRUE(has(field(vdb.out, "metadata"), "\"vdb.grid\": \"voxels\"")) << vdb.out;
  EXPECT_EQ(field(vdb.out, "input"), "\".vdb\"");
}

TEST_F(SceneInputs, InfoContainsAnswersAsOnTheFile) {
  for (const std::vector<std::string>& point :
       std::vector<std::vector<std::string>>{{"0", "0", "0"},
                                             {"32", "32", "32"},
                                             {"10", "33", "50"},
                                             {"31", "12", "26"},
                                             {"5", "30", "40"}}) {
    for (const char* lod : {"0", "2", "5"}) {
      std::vector<std::string> query = {"--contains", point[0], point[1], point[2], "--lod", lod};
      std::vector<std::string> a = {mesh_, "-l", "6"}, b = {dir_.file("mesh.lsvdag")};
      a.insert(a.end(), query.begin(), query.end());
      b.insert(b.end(), query.begin(), query.end());
      const AppRun ra = runApp(kInfo, a), rb = runApp(kInfo, b);
      ASSERT_EQ(ra.exitCode, 0) << ra.err;
      ASSERT_EQ(rb.exitCode, 0) << rb.err;
      EXPECT_EQ(ra.out, rb.out);
    }
  }
  // A level of detail past the scene's levels is a usage error, as for a file.
  const AppRun r = runApp(kInfo, {mesh_, "-l", "6", "--contains", "1", "2", "3", "--lod", "7"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_TRUE(has(r.err, mesh_)) << r.err;
}

TEST_F(SceneInputs, DiffComparesBuiltScenesExactly) {
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {mesh_, dir_.file("mesh.lsvdag"), "--levels", "6", "--json"},
           {dir_.file("knot.vdb"), dir_.file("vdb.lsvdag"), "--json"},
           {dir_.file("knot.svdag"), mesh_, "--levels", "6", "--json"},
           {mesh_, mesh_, "--levels", "6", "--json"}}) {
    SCOPED_TRACE(args[0] + " " + args[1]);
    const AppRun r = runApp(kDiff, args);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(field(r.out, "differing"), "0") << r.out;
    EXPECT_EQ(field(r.out, "voxels_a"), "11756") << r.out;
  }
  // Against a coarser voxelization: the same counts as between two files.
  ASSERT_EQ(runApp(kConvert, {mesh_, dir_.file("box.lsvdag"), "-l", "6", "--bbox", "-4", "-4", "-4",
                              "4", "4", "4", "-q"})
                .exitCode,
            0);
  const AppRun files = runApp(kDiff, {dir_.file("mesh.lsvdag"), dir_.file("box.lsvdag"), "--json"});
  ASSERT_EQ(files.exitCode, 0) << files.err;
  EXPECT_NE(field(files.out, "differing"), "0");
  const AppRun built = runApp(kDiff, {mesh_, dir_.file("box.lsvdag"), "-l", "6", "--json"});
  ASSERT_EQ(built.exitCode, 0) << built.err;
  for (const char* key : {"voxels_a", "voxels_b", "differing", "error"})
    EXPECT_EQ(field(built.out, key), field(files.out, key)) << key;
}

TEST_F(SceneInputs, RenderDrawsTheSamePixels) {
  auto render = [&](std::vector<std::string> args, const std::string& png) {
    for (const std::string& a :
         {std::string("-o"), dir_.file(png), std::string("--width"), std::string("48"),
          std::string("--height"), std::string("32"), std::string("-q"), std::string("-f")})
      args.push_back(a);
    const AppRun r = runApp(kRender, args);
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return readBytes(dir_.file(png));
  };
  const std::string file = render({dir_.file("mesh.lsvdag")}, "file.png");
  ASSERT_FALSE(file.empty());
  EXPECT_EQ(render({mesh_, "--levels", "6"}, "mesh.png"), file);
  EXPECT_EQ(render({dir_.file("knot.vdb")}, "vdb.png"), render({dir_.file("vdb.lsvdag")}, "v.png"));
  EXPECT_EQ(render({mesh_, "--levels", "6", "--lod", "2"}, "lod-mesh.png"),
            render({dir_.file("mesh.lsvdag"), "--lod", "2"}, "lod-file.png"));
  // --compare with a built scene: nothing differs, so the picture is the file's.
  EXPECT_EQ(render({dir_.file("mesh.lsvdag"), "--compare", mesh_, "-l", "6"}, "cmp.png"), file);
}

TEST_F(SceneInputs, BadInputsFailClearlyAndWriteNothing) {
  const std::string badMesh = dir_.write("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  const std::string badVdb = dir_.write("bad.vdb", std::string(200, 'x'));
  const std::string lsvdag = dir_.file("mesh.lsvdag");
  const std::string png = dir_.file("out.png");
  struct Case {
    std::string exe;
    std::vector<std::string> args;
    int exit;
    std::string message;
  };
  const std::vector<Case> cases = {
      {kInfo, {mesh_}, 2, "--levels is required for mesh input"},
      {kInfo, {lsvdag, "--levels", "6"}, 2, "a .lsvdag file has its own levels"},
      {kInfo, {mesh_, "-l", "6", "--grid", "g"}, 2, "apply to .vdb input only"},
      {kInfo,
       {dir_.file("knot.vdb"), "--bbox", "0", "0", "0", "1", "1", "1"},
       2,
       "--bbox applies to mesh input only"},
      {kInfo, {badMesh, "-l", "6"}, 1, badMesh + ":4: "},
      {kInfo, {badVdb}, 1, badVdb + ": not an OpenVDB file"},
      {kInfo, {dir_.file("knot.vdb"), "--grid", "nope"}, 1, "no grid named \"nope\""},
      {kInfo, {dir_.file("missing.stl"), "-l", "6"}, 1, "missing.stl: no such file"},
      {kDiff, {mesh_, lsvdag}, 2, "--levels is required for mesh input"},
      {kDiff, {lsvdag, lsvdag, "-l", "6"}, 2, "has its own levels"},
      {kDiff, {lsvdag, badMesh, "-l", "6"}, 1, badMesh + ":4: "},
      {kDiff, {mesh_, lsvdag, "-l", "7"}, 1, "different levels (7 and 6)"},
      {kRender, {mesh_, "-o", png}, 2, "--levels is required for mesh input"},
      {kRender, {badMesh, "-l", "6", "-o", png}, 1, badMesh + ":4: "},
      {kRender, {badVdb, "-o", png}, 1, badVdb + ": not an OpenVDB file"},
      {kRender, {mesh_, "-l", "6", "--lod", "7", "-o", png}, 2, "--lod 7 exceeds the 6 levels"},
      {kRender,
       {lsvdag, "--compare", mesh_, "-l", "5", "-o", png},
       1,
       "--compare needs the same levels"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.message);
    const AppRun r = runApp(c.exe, c.args);
    EXPECT_EQ(r.exitCode, c.exit) << r.err;
    EXPECT_TRUE(has(r.err, c.message)) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(fileExists(png));
  }
}

TEST_F(SceneInputs, HelpExplainsTheInputs) {
  for (const std::string& exe : {kInfo, kDiff, kRender}) {
    const AppRun r = runApp(exe, {"--help"});
    ASSERT_EQ(r.exitCode, 0);
    for (const char* part : {"--levels", "--bbox", "--grid", "--vdb-voxels", "--memory-limit",
                             "mesh", ".vdb", ".svdag"}) {
      EXPECT_TRUE(has(r.out, part)) << exe << ": " << part;
    }
  }
}

}  // namespace
}  // namespace lsvdag::testing
