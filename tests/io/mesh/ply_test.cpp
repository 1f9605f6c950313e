// PLY files (ASCII and binary little-endian) through io::readMesh(), and
// detail::scanPly() on bytes in memory.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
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

using testing::asciiPly;
using testing::binaryPly;
using testing::canonicalTriangles;
using testing::kPly;
using testing::plyHeader;
using testing::PlyMesh;
using testing::trianglesOf;

TEST(ReadPly, AsciiAndBinary) {
  TempDir dir;
  for (const std::string& bytes : {asciiPly(kPly), binaryPly(kPly)}) {
    const TriangleMesh m = readOk(dir.write("m.ply", bytes));
    EXPECT_EQ(m.triangleCount(), 3u);
    EXPECT_EQ(m.vertexCount(), 5u);
    EXPECT_EQ(trianglesOf(m), trianglesOf(kPly));
  }
}

TEST(ReadPly, WithOtherPropertiesAndElements) {
  TempDir dir;
  const std::string ply =
      "ply\nformat ascii 1.0\nobj_info made by hand\n"
      "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nproperty float nz\nproperty uchar red\n"
      "element face 1\nproperty uchar flags\nproperty list uchar uint vertex_index\n"
      "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n"
      "0 0 0 0 0 1 255\n2 0 0 0 0 1 0\n0 2 0 0 0 1 9\n"
      "7 3 0 1 2\n"
      "0 1\n";
  const TriangleMesh m = readOk(dir.write("props.ply", ply));
  EXPECT_EQ(trianglesOf(m), canonicalTriangles({{0, 0, 0, 2, 0, 0, 0, 2, 0}}));
}

TEST(ReadPlyErrors, BadFiles) {
  TempDir dir;
  PlyMesh nan = kPly;
  nan.vertices[1][0] = std::nanf("");
  expectError(dir.write("nan-a.ply", asciiPly(nan)), StatusCode::kInvalidInput,
              {"vertex 1", "non-finite"});
  expectError(dir.write("nan-b.ply", binaryPly(nan)), StatusCode::kInvalidInput,
              {"vertex 1", "non-finite"});
  PlyMesh inf = kPly;
  inf.vertices[4][2] = -INFINITY;
  expectError(dir.write("inf-b.ply", binaryPly(inf)), StatusCode::kInvalidInput,
              {"vertex 4", "non-finite"});

  for (int32_t bad : {5, 7, -1, INT32_MAX}) {
    PlyMesh m = kPly;
    m.faces[1][2] = bad;
    const std::string expect =
        "face 1 corner 2 references vertex " + std::to_string(bad) + " but the file has 5";
    expectError(dir.write("index-a.ply", asciiPly(m)), StatusCode::kInvalidInput, {expect});
    expectError(dir.write("index-b.ply", binaryPly(m)), StatusCode::kInvalidInput, {expect});
  }
  PlyMesh twoCorners = kPly;
  twoCorners.faces[0] = {0, 1};
  expectError(dir.write("two.ply", asciiPly(twoCorners)), StatusCode::kInvalidInput,
              {"face 0", "at least 3 corners, found 2"});
  PlyMesh noFaces = kPly;
  noFaces.faces.clear();
  expectError(dir.write("nofaces.ply", asciiPly(noFaces)), StatusCode::kInvalidInput, {"no faces"});

  // Element counts that the file cannot hold: Draco throws std::length_error.
  const std::string body = binaryPly(kPly).substr(plyHeader("binary_little_endian", 5, 2).size());
  expectError(dir.write("huge-v.ply", plyHeader("binary_little_endian", 4000000000, 2) + body),
              StatusCode::kInvalidInput, {"4000000000 vertex entries"});
  expectError(dir.write("huge-f.ply", plyHeader("ascii", 5, 2000000000) +
                                          "0 0 0\n1 0 0\n0 1 0\n1 1 0\n2 2 2\n3 0 1 2\n"),
              StatusCode::kInvalidInput, {"2000000000 face entries"});

  std::string bigEndian = binaryPly(kPly);
  bigEndian.replace(bigEndian.find("binary_little_endian"), 20, "binary_big_endian");
  expectError(dir.write("be.ply", bigEndian), StatusCode::kInvalidInput, {":2:", "big-endian"});
  std::string noZ = asciiPly(kPly);
  noZ.replace(noZ.find("property float z"), 16, "property float w");
  expectError(dir.write("noz.ply", noZ), StatusCode::kInvalidInput, {"lacks x, y or z"});
  std::string badNumber = asciiPly(kPly);
  badNumber.replace(badNumber.find("end_header\n0") + 11, 1, "zero");
  expectError(dir.write("badnum.ply", badNumber), StatusCode::kInvalidInput,
              {"vertex 0", "\"zero\""});
  std::string wideCount = asciiPly(kPly);
  wideCount.replace(wideCount.rfind("\n4 "), 3, "\n260 ");  // a uchar list length
  expectError(dir.write("wide.ply", wideCount), StatusCode::kInvalidInput,
              {"face 1", "\"260\" is out of range"});
  std::string noEnd = asciiPly(kPly);
  noEnd.replace(noEnd.find("end_header"), 10, "end_headr");
  expectError(dir.write("noend.ply", noEnd), StatusCode::kInvalidInput, {"end_headr"});

  // A header says its format and each element once: Draco would take another
  // of two format lines than the scan and read ASCII data as binary
  // (tests/data/hostile/ply-two-formats.ply, found by fuzzing: SIGBUS).
  std::string twoFormats = asciiPly(kPly);
  twoFormats.insert(twoFormats.find("element"), "format binary_little_endian 1.0\n");
  expectError(dir.write("twoformats.ply", twoFormats), StatusCode::kInvalidInput,
              {"twoformats.ply:4: a second format line"});
  std::string twoVertexElements = asciiPly(kPly);
  twoVertexElements.insert(twoVertexElements.find("element face"),
                           "element vertex 0\nproperty float x\n");
  expectError(dir.write("twovertex.ply", twoVertexElements), StatusCode::kInvalidInput,
              {"a second element \"vertex\""});
  expectError(std::string(LSVDAG_TEST_DATA_DIR) + "/hostile/ply-two-formats.ply",
              StatusCode::kInvalidInput, {"ply-two-formats.ply:5: a second format line"});
}

TEST(ReadPlyErrors, EveryTruncatedBinaryFileFails) {
  // Draco reads a binary PLY cut anywhere after its header as a valid mesh.
  TempDir dir;
  const std::string full = binaryPly(kPly);
  ASSERT_EQ(readOk(dir.write("full.ply", full)).triangleCount(), 3u);
  for (size_t n = 1; n < full.size(); ++n) {
    SCOPED_TRACE(n);
    std::string printed;
    Result<TriangleMesh> r = readQuietly(dir.write("cut.ply", full.substr(0, n)), &printed);
    ASSERT_FALSE(r.isOk());
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidInput);
    EXPECT_EQ(printed, "");
  }
}

// ---------------------------------------------------------------------------
// The scanner on bytes in memory.

TEST(ScanPly, CountsOnBytesInMemory) {
  for (const std::string& bytes : {asciiPly(kPly), binaryPly(kPly)}) {
    Result<detail::MeshCounts> r = detail::scanPly(bytes.data(), bytes.size(), "bytes");
    ASSERT_TRUE(r.isOk()) << r.status().toString();
    EXPECT_EQ(r->vertices, 5u);
    EXPECT_EQ(r->triangles, 3u);
  }
}

TEST(ScanPly, EveryPrefixFailsWithTheGivenName) {
  const std::string full = binaryPly(kPly);
  for (size_t n = 0; n < full.size(); ++n) {
    SCOPED_TRACE(n);
    const std::vector<char> cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
    Result<detail::MeshCounts> r = detail::scanPly(cut.data(), cut.size(), "<cut>");
    ASSERT_FALSE(r.isOk());
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidInput);
    EXPECT_THAT(r.status().message(), HasSubstr("<cut>"));
  }
}

}  // namespace
}  // namespace lsvdag
