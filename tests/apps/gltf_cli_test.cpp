// glTF scenes through the tools: lsvdag-convert voxelizes a .glb whose mesh
// is placed twice, lsvdag-info shows its make-up in the metadata, and a
// truncated .glb fails with exit 1 naming the file, nothing written.
#include <gtest/gtest.h>

#include <string>

#include "lsvdag/mesh.h"
#include "support/gltf_writer.h"
#include "support/run_app.h"
#include "support/test_support.h"

namespace lsvdag::testing {
namespace {

const std::string kConvert = LSVDAG_CONVERT_EXE;
const std::string kInfo = LSVDAG_INFO_EXE;

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// A tetrahedron placed twice (moved, then moved and scaled) and a line.
std::string twoTetrahedra() {
  TriangleMesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  m.indices = {0, 1, 2, 0, 1, 3, 0, 2, 3, 1, 2, 3};
  GltfWriter w;
  const int p = w.positions({0, 0, 0, 4, 4, 4});
  const int mesh = w.mesh(
      {w.triangles(m), "{\"attributes\":{\"POSITION\":" + std::to_string(p) + "},\"mode\":1}"});
  NodeTransform moved;
  moved.hasT = true;
  moved.t = {2, 0, 0};
  NodeTransform scaled = moved;
  scaled.hasS = true;
  scaled.s = {0.5, 2, 1};
  scaled.t = {0, 3, 0};
  w.roots({w.node(moved, mesh), w.node(scaled, mesh)});
  return w.glb();
}

TEST(GltfCli, ConvertsAGlbAndInfoShowsItsMakeUp) {
  TempDir dir;
  const std::string in = dir.write("two.glb", twoTetrahedra());
  const std::string out = dir.file("two.lsvdag");
  const AppRun convert = runApp(kConvert, {in, out, "-l", "7"});
  ASSERT_EQ(convert.exitCode, 0) << convert.err;
  EXPECT_TRUE(has(convert.err, "skipped 1 primitives of points or lines")) << convert.err;
  const AppRun info = runApp(kInfo, {out, "--json"});
  ASSERT_EQ(info.exitCode, 0) << info.err;
  EXPECT_TRUE(has(info.out, "\"source.meshes\": \"1\"")) << info.out;
  EXPECT_TRUE(has(info.out, "\"source.instances\": \"2\"")) << info.out;
  EXPECT_TRUE(has(info.out, "\"source.triangles\": \"8\"")) << info.out;
  EXPECT_TRUE(has(info.out, "\"source\": \"two.glb\"")) << info.out;
  // lsvdag-info on the .glb itself: the same scene.
  const AppRun direct = runApp(kInfo, {in, "-l", "7", "--json"});
  ASSERT_EQ(direct.exitCode, 0) << direct.err;
  EXPECT_TRUE(has(direct.out, "\"source.instances\": \"2\"")) << direct.out;
}

TEST(GltfCli, TruncatedGlbFailsNamingTheFile) {
  TempDir dir;
  const std::string full = twoTetrahedra();
  const std::string in = dir.write("cut.glb", full.substr(0, full.size() - 7));
  const std::string out = dir.file("cut.lsvdag");
  const AppRun convert = runApp(kConvert, {in, out, "-l", "7"});
  EXPECT_EQ(convert.exitCode, 1);
  EXPECT_TRUE(has(convert.err, in)) << convert.err;
  EXPECT_TRUE(has(convert.err, "truncated .glb")) << convert.err;
  EXPECT_FALSE(fileExists(out));
}

}  // namespace
}  // namespace lsvdag::testing
