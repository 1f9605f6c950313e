// Draco .drc files through io::readMesh(): round trips with and without
// quantization, every truncated prefix of a valid file refused, and positions
// of a type that is not a number refused.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "draco/compression/encode.h"
#include "draco/mesh/mesh.h"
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

using testing::canonicalTriangles;
using testing::encodeDraco;
using testing::kSquare;
using testing::Triangle;
using testing::trianglesOf;

TEST(ReadDraco, RoundTripWithoutQuantization) {
  TempDir dir;
  std::vector<Triangle> tris = kSquare;
  tris.push_back({0.1f, 0.2f, 0.3f, 1.7f, -2.5f, 3.25f, 1e-3f, 4, 5});
  const TriangleMesh m = readOk(dir.write("m.drc", encodeDraco(tris, 0)));
  EXPECT_EQ(m.triangleCount(), 3u);
  EXPECT_EQ(trianglesOf(m), canonicalTriangles(tris));
}

TEST(ReadDraco, RoundTripWithQuantization) {
  TempDir dir;
  testing::Rng rng(8);
  std::vector<Triangle> tris;
  for (int t = 0; t < 50; ++t) {
    Triangle tri;
    for (float& c : tri) c = static_cast<float>(rng.uniform(-10, 10));
    tris.push_back(tri);
  }
  const TriangleMesh m = readOk(dir.write("q.drc", encodeDraco(tris, 20)));
  ASSERT_EQ(m.triangleCount(), tris.size());
  // 20 bits over a range of at most 20: steps below 2e-5. Triangles are
  // matched by their first corner, which quantization keeps in order.
  const std::vector<Triangle> got = trianglesOf(m), want = canonicalTriangles(tris);
  for (size_t t = 0; t < want.size(); ++t)
    for (size_t k = 0; k < 9; ++k) EXPECT_NEAR(got[t][k], want[t][k], 2e-5f) << t << " " << k;
}

TEST(ReadDracoErrors, EveryTruncatedFileFails) {
  TempDir dir;
  const std::string full = encodeDraco(kSquare, 14);
  ASSERT_EQ(readOk(dir.write("full.drc", full)).triangleCount(), 2u);
  for (size_t n = 1; n < full.size(); ++n) {
    SCOPED_TRACE(n);
    std::string printed;
    Result<TriangleMesh> r = readQuietly(dir.write("cut.drc", full.substr(0, n)), &printed);
    ASSERT_FALSE(r.isOk());
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidInput);
    EXPECT_EQ(printed, "");
  }
}

// A valid .drc file of one triangle whose positions Draco stores as
// booleans. Draco reads a stored bool with a plain load, so a byte other
// than 0 or 1 there (tests/data/hostile/drc-bool-positions.drc, found by
// fuzzing) is undefined behaviour; such positions are refused.
std::string boolPositionsDrc() {
  draco::Mesh mesh;
  mesh.set_num_points(3);
  draco::GeometryAttribute ga;
  ga.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_BOOL, false, 3, 0);
  const int id = mesh.AddAttribute(ga, true, 3);
  for (uint32_t i = 0; i < 3; ++i) {
    const bool v[3] = {i == 1, i == 2, false};
    mesh.attribute(id)->SetAttributeValue(draco::AttributeValueIndex(i), v);
  }
  mesh.AddFace({draco::PointIndex(0), draco::PointIndex(1), draco::PointIndex(2)});
  draco::Encoder encoder;
  encoder.SetEncodingMethod(draco::MESH_SEQUENTIAL_ENCODING);
  draco::EncoderBuffer buffer;
  if (!encoder.EncodeMeshToBuffer(mesh, &buffer).ok()) return "";
  return std::string(buffer.data(), buffer.size());
}

TEST(ReadDracoErrors, PositionsThatAreNotNumbers) {
  TempDir dir;
  const std::string bytes = boolPositionsDrc();
  ASSERT_FALSE(bytes.empty());
  std::string printed;
  Result<TriangleMesh> r = readQuietly(dir.write("bool.drc", bytes), &printed);
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidInput);
  EXPECT_THAT(r.status().message(),
              HasSubstr("bool.drc: the vertex positions are stored as booleans, not numbers"));
  EXPECT_EQ(printed, "");
  // The fuzzer's input: a byte 0x38 where a bool is read.
  r = readQuietly(std::string(LSVDAG_TEST_DATA_DIR) + "/hostile/drc-bool-positions.drc", &printed);
  ASSERT_FALSE(r.isOk());
  EXPECT_THAT(r.status().message(), HasSubstr("stored as booleans, not numbers"));
}

// Draco allocates for the counts in a .drc header before it reads the data.
// A header claiming more triangles than the file could hold is refused
// before Draco sees it: the fuzzer's 48 bytes (tests/data/hostile/
// drc-huge-counts.drc, edgebreaker) asked for 2.27 GB and a peak of 4.4 GB;
// a sequential header is read the same way.
TEST(ReadDracoErrors, CountsTheFileCannotHoldAreRefused) {
  std::string printed;
  Result<TriangleMesh> r =
      readQuietly(std::string(LSVDAG_TEST_DATA_DIR) + "/hostile/drc-huge-counts.drc", &printed);
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidInput);
  EXPECT_THAT(r.status().message(),
              HasSubstr("the file is damaged: its header claims 189437226 triangles and 125 "
                        "vertices in 48 bytes (at most 4194304 triangles"));
  TempDir dir;
  // Sequential, bitstream 2.2: varint faces (100,000,000), varint points (3).
  const std::string sequential = std::string("DRACO\x02\x02\x01\x00\x00\x00", 11) +
                                 "\x80\xc2\xd7\x2f" + "\x03" + std::string(16, '\0');
  r = readQuietly(dir.write("seq.drc", sequential), &printed);
  ASSERT_FALSE(r.isOk());
  EXPECT_THAT(r.status().message(), HasSubstr("claims 100000000 triangles and 3 vertices"));
  // Bitstream 1.255, counts in 32-bit words (the fuzzer's 109 bytes,
  // tests/data/hostile/drc-old-bitstream-counts.drc: Draco reserved 5.05 GB).
  r = readQuietly(std::string(LSVDAG_TEST_DATA_DIR) + "/hostile/drc-old-bitstream-counts.drc",
                  &printed);
  ASSERT_FALSE(r.isOk());
  EXPECT_THAT(r.status().message(), HasSubstr("claims 1263225675 triangles"));
  // The metadata flag set (bitstream 1.1, which has none to read: the
  // fuzzer's bytes, Draco reserved 5.5 GB), and in 2.2 with empty metadata
  // before the counts.
  r = readQuietly(std::string(LSVDAG_TEST_DATA_DIR) + "/hostile/drc-metadata-flag-counts.drc",
                  &printed);
  ASSERT_FALSE(r.isOk());
  EXPECT_THAT(r.status().message(), HasSubstr("claims 1381126738 triangles"));
  const std::string withMetadata = std::string("DRACO\x02\x02\x01\x00\x00\x80", 11) +
                                   std::string("\x01\x05\x01\x01k\x01v\x00", 8) +
                                   std::string("\x00\x00", 2) + "\x80\xc2\xd7\x2f" + "\x03" +
                                   std::string(16, '\0');
  r = readQuietly(dir.write("meta.drc", withMetadata), &printed);
  ASSERT_FALSE(r.isOk());
  EXPECT_THAT(r.status().message(), HasSubstr("claims 100000000 triangles and 3 vertices"));
  // At the bound's floor a small file may claim 2^22 triangles: Draco then
  // finds the data missing.
  const std::string floor = std::string("DRACO\x02\x02\x01\x00\x00\x00", 11) + "\x80\x80\x80\x02" +
                            "\x03" + std::string(16, '\0');
  r = readQuietly(dir.write("floor.drc", floor), &printed);
  ASSERT_FALSE(r.isOk());
  EXPECT_THAT(r.status().message(), ::testing::Not(HasSubstr("claims")));
  EXPECT_EQ(printed, "");
}

}  // namespace
}  // namespace lsvdag
