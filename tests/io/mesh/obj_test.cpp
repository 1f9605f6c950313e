// OBJ files through io::readMesh(), and detail::scanObj() on bytes in memory:
// good files, and bad ones that must fail naming the line, printing nothing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "io/mesh/mesh_formats.h"
#include "io/mesh/mesh_test_support.h"
#include "lsvdag/io/mesh_io.h"
#include "lsvdag/mesh.h"
#include "support/test_support.h"

namespace lsvdag {
namespace {

using testing::expectError;
using ::testing::HasSubstr;
using testing::readOk;
using testing::readQuietly;
using testing::TempDir;

TEST(ReadObj, Triangle) {
  TempDir dir;
  const TriangleMesh m = readOk(dir.write("t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0.5\nf 1 2 3\n"));
  EXPECT_EQ(m.positions, (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0.5f}));
  EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2}));
}

TEST(ReadObj, QuadBecomesTwoTriangles) {
  TempDir dir;
  const TriangleMesh m =
      readOk(dir.write("q.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n"));
  EXPECT_EQ(m.vertexCount(), 4u);
  EXPECT_EQ(m.triangleCount(), 2u);
  EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
}

TEST(ReadObj, PolygonOfEightCornersIsAFan) {
  TempDir dir;
  std::string obj;
  for (int i = 0; i < 8; ++i)
    obj += "v " + std::to_string(i) + " " + std::to_string(i * i) + " 0\n";
  obj += "f 1 2 3 4 5 6 7 8\n";
  const TriangleMesh m = readOk(dir.write("p.obj", obj));
  EXPECT_EQ(m.indices,
            (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 5, 0, 5, 6, 0, 6, 7}));
}

TEST(ReadObj, WithTheUsualExtras) {
  TempDir dir;
  const std::string obj =
      "# a comment\r\n"
      "mtllib missing.mtl\r\n"
      "o thing\r\n"
      "g group\r\n"
      "\r\n"
      "  v 1.5 +2 -3e-1 # leading blanks, a sign, an exponent, a trailing comment\r\n"
      "v\t4 5 6\r\n"      // a tab after 'v'
      "v 7 8 9 1.0\r\n"   // a w coordinate
      "v 1.5 2 -0.3\r\n"  // same position as vertex 1: kept, not merged
      "vt 0 0\r\nvt 1 0\r\nvn 0 0 1\r\n"
      "usemtl red\r\ns off\r\n"
      "f 1/1/1 2/2/1 3/1/1 # trailing comment\r\n"
      "f 4//1 -3//-1 -2//1\r\n"  // relative indices count back from here
      "f -1/-1 -2/-2 -3/-1\r\n"
      "l 1 2\r\np 3\r\n";
  const TriangleMesh m = readOk(dir.write("x.obj", obj));
  EXPECT_EQ(m.positions, (std::vector<float>{1.5f, 2, -0.3f, 4, 5, 6, 7, 8, 9, 1.5f, 2, -0.3f}));
  EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2, 3, 1, 2, 3, 2, 1}));
}

TEST(ReadObj, FacesMayComeBeforeTheirVertices) {
  TempDir dir;
  const TriangleMesh m = readOk(dir.write("fwd.obj", "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"));
  EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2}));
}

// A lone '\r' is a blank inside a line, as the scanner reads it: what follows
// it on the line is not a line of its own. Draco's parser would end the line
// there and read a face the scan never checked (tests/data/hostile/
// obj-cr-hidden-face.obj: a face past the vertices, a heap corruption inside
// Draco). A comment and a vertex with a '\r' inside them stay one line each.
TEST(ReadObj, ALoneCarriageReturnDoesNotEndALine) {
  TempDir dir;
  const TriangleMesh m = readOk(dir.write(
      "cr.obj", "v 0 0 0\nv 1 0 0\rf 1 1 1\nv 0 1 0\nf 1 2 3\n# c\rf 1 2 3\ng x\rf 3 2 1\n"));
  EXPECT_EQ(m.triangleCount(), 1u);
  EXPECT_EQ(m.vertexCount(), 3u);
}

TEST(ReadObj, UppercaseExtension) {
  TempDir dir;
  EXPECT_EQ(readOk(dir.write("T.OBJ", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")).triangleCount(), 1u);
}

struct ObjCase {
  const char* name;
  std::string text;
  std::vector<std::string> parts;
};

TEST(ReadObjErrors, BadFilesNameTheLine) {
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  const std::vector<ObjCase> cases = {
      {"no faces", tri, {"no faces"}},
      {"no vertices", "f 1 2 3\n", {":1:", "references vertex 3 but the file has 0"}},
      {"NaN",
       "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n",
       {":2:", "vertex 2", "non-finite", "\"nan\""}},
      {"NaN mixed case", "v 0 0 0\nv 0 NaN 0\nv 0 1 0\nf 1 2 3\n", {":2:", "\"NaN\""}},
      {"Inf", "v 0 0 0\nv 1 0 0\nv 0 1 -inf\nf 1 2 3\n", {":3:", "vertex 3", "\"-inf\""}},
      {"beyond float", "v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n", {":2:", "\"1e39\""}},
      {"beyond double", "v 0 0 0\nv 1 0 0\nv 0 1e999 0\nf 1 2 3\n", {":3:", "\"1e999\""}},
      {"bad number",
       "v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n",
       {":2:", "cannot parse coordinate \"x\""}},
      {"two coordinates", "v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n", {":2:", "2 coordinates"}},
      {"index past the end",
       tri + "f 1 2 99\n",
       {":4:", "references vertex 99 but the file has 3"}},
      {"relative index before the start",
       tri + "f -1 -2 -4\n",
       {":4:", "relative vertex index -4"}},
      {"relative index far before the start", tri + "f -1 -2 -99\n", {":4:", "-99"}},
      {"index beyond int32",
       tri + "f 1 2 99999999999\n",
       {":4:", "vertex index 99999999999 is out of range"}},
      {"index beyond int64",
       tri + "f 1 2 99999999999999999999\n",
       {":4:", "cannot parse the vertex index"}},
      {"index 2^31", tri + "f 1 2 2147483648\n", {":4:", "out of range"}},
      {"index zero", tri + "f 0 1 2\n", {":4:", "vertex index 0"}},
      {"two corners", tri + "f 1 2\n", {":4:", "at least 3 corners, found 2"}},
      {"nine corners", tri + "f 1 2 3 1 2 3 1 2 3\n", {":4:", "9 corners"}},
      {"texture index past the end",
       tri + "vt 0 0\nf 1/1 2/5 3/1\n",
       {":5:", "texture coordinate 5 but the file has 1"}},
      {"normal index before the start",
       tri + "vn 0 0 1\nf 1//1 2//-3 3//1\n",
       {":5:", "relative normal index -3"}},
      {"normal index without normals",
       tri + "f 1//1 2//1 3//1\n",
       {":4:", "normal 1 but the file has 0"}},
      {"missing texture index", tri + "f 1/ 2/ 3/\n", {":4:", "missing texture coordinate index"}},
      {"four indices", tri + "f 1/1/1/1 2 3\n", {":4:", "more than three"}},
      {"letters", tri + "f a b c\n", {":4:", "face corner 1 \"a\""}},
      {"trailing garbage in an index", tri + "f 1 2 3x\n", {":4:", "\"3x\""}},
  };
  TempDir dir;
  for (const ObjCase& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = dir.write("bad.obj", c.text);
    std::string printed;
    Result<TriangleMesh> r = readQuietly(path, &printed);
    ASSERT_FALSE(r.isOk());
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidInput) << r.status().toString();
    EXPECT_THAT(r.status().message(), HasSubstr(path + ":"));
    for (const std::string& p : c.parts) EXPECT_THAT(r.status().message(), HasSubstr(p));
    EXPECT_EQ(printed, "");
  }
}

TEST(ReadObjErrors, AllVerticesEqualFailsToFit) {
  TempDir dir;
  const TriangleMesh m = readOk(dir.write("point.obj", "v 1 2 3\nv 1 2 3\nv 1 2 3\nf 1 2 3\n"));
  ASSERT_EQ(m.triangleCount(), 1u);
  auto fit = fitMesh(m, 5);
  ASSERT_FALSE(fit.isOk());
  EXPECT_EQ(fit.status().code(), StatusCode::kInvalidInput);
  EXPECT_THAT(fit.status().message(), HasSubstr("zero extent"));
  auto source = makeMeshSource(m, 5);
  ASSERT_FALSE(source.isOk());
  EXPECT_EQ(source.status().code(), StatusCode::kInvalidInput);
}

// ---------------------------------------------------------------------------
// The scanner on bytes in memory.

TEST(ScanObj, CountsAndTheCopyForDraco) {
  const std::string text =
      "# c\nv\t0 0 0 # x\nv 1 0 0\nvt 0 0\nv 0 1 0\nf 1/1 2/1 3/1 # t\nf 1 2 3 1\n";
  std::vector<char> draco;
  Result<detail::MeshCounts> r = detail::scanObj(text.data(), text.size(), "bytes", &draco);
  ASSERT_TRUE(r.isOk()) << r.status().toString();
  EXPECT_EQ(r->vertices, 3u);
  EXPECT_EQ(r->triangles, 3u);
  // Same length; only `v` and `f` lines left, trailing comments blanked, a
  // space after `v`.
  EXPECT_EQ(std::string(draco.begin(), draco.end()),
            "# c\nv 0 0 0    \nv 1 0 0\n#t 0 0\nv 0 1 0\nf 1/1 2/1 3/1    \nf 1 2 3 1\n");
  // Without the copy, the same counts.
  r = detail::scanObj(text.data(), text.size(), "bytes");
  ASSERT_TRUE(r.isOk());
  EXPECT_EQ(r->triangles, 3u);
}

TEST(ScanObj, ErrorsUseTheGivenName) {
  const std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n";
  Result<detail::MeshCounts> r = detail::scanObj(text.data(), text.size(), "<memory>");
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidInput);
  EXPECT_THAT(r.status().message(), HasSubstr("<memory>:4: "));
  // An empty span (no pointer at all) is a file without vertices.
  r = detail::scanObj(nullptr, 0, "empty");
  ASSERT_FALSE(r.isOk());
  EXPECT_THAT(r.status().message(), HasSubstr("empty: no vertex positions"));
  // Every prefix of a file is scanned within its bytes.
  for (size_t n = 0; n <= text.size(); ++n) {
    const std::vector<char> cut(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_FALSE(detail::scanObj(cut.data(), cut.size(), "cut").isOk()) << n;
  }
}

}  // namespace
}  // namespace lsvdag
