// glTF 2.0 scenes (.gltf, .glb) through io::readMesh() and io::readScene():
// mesh instances placed by their nodes' transforms exactly as placed by
// hand, the three ways to store the buffer, Draco-compressed primitives, and
// clear errors for what the reader refuses, hostile files included.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <array>
#include <cmath>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "draco/compression/draco_compression_options.h"
#include "draco/core/encoder_buffer.h"
#include "draco/io/gltf_encoder.h"
#include "draco/mesh/triangle_soup_mesh_builder.h"
#include "draco/scene/scene.h"
#include "draco/scene/scene_utils.h"
#include "io/mesh/gltf.h"
#include "io/mesh/mesh_test_support.h"
#include "lsvdag/format.h"
#include "lsvdag/io/mesh_io.h"
#include "lsvdag/io/scene_io.h"
#include "lsvdag/mesh.h"
#include "support/gltf_writer.h"
#include "support/test_support.h"

namespace lsvdag {
namespace {

using testing::append;
using testing::canonicalTriangles;
using testing::expectError;
using testing::GltfWriter;
using ::testing::HasSubstr;
using testing::Mat4;
using testing::multiply;
using testing::NodeTransform;
using testing::readOk;
using testing::TempDir;
using testing::transformed;
using testing::trianglesOf;
using testing::Voxel;

// Five triangles with corners off any grid.
TriangleMesh wedge() {
  TriangleMesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0.3f, 0.7f, 0.2f};
  m.indices = {0, 1, 2, 0, 1, 3, 0, 2, 3, 1, 2, 3, 1, 4, 3};
  return m;
}

TriangleMesh square() {
  TriangleMesh m;
  m.positions = {0, 0, 0, 1.5f, 0, 0, 1.5f, 1.25f, 0, 0, 1.25f, 0.1f};
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

NodeTransform translation(double x, double y, double z) {
  NodeTransform t;
  t.hasT = true;
  t.t = {x, y, z};
  return t;
}

// A scene of two meshes in five placed copies: translation alone; rotation,
// scale and translation over a child's translation; a matrix; a chain of
// three nodes. The second mesh also has a points and a lines primitive.
struct InstancedScene {
  GltfWriter writer;
  TriangleMesh placed;  // the same triangles placed by hand
};

InstancedScene instancedScene() {
  InstancedScene s;
  GltfWriter& w = s.writer;
  const TriangleMesh a = wedge(), b = square();
  const int meshA = w.mesh({w.triangles(a, 5123)});
  const int pts = w.positions({0, 0, 0, 9, 9, 9, 3, 3, 3});
  const std::string points =
      "{\"attributes\":{\"POSITION\":" + std::to_string(pts) + "},\"mode\":0}";
  const std::string lines = "{\"attributes\":{\"POSITION\":" + std::to_string(pts) +
                            "},\"mode\":1,\"indices\":" + std::to_string(w.indices({0, 1, 1, 2})) +
                            "}";
  const int meshB = w.mesh({points, w.triangles(b, 5121), lines});

  const NodeTransform t0 = translation(5, 0, 0);
  NodeTransform t1;  // rotation about z by 90 degrees, scale, translation
  t1.hasT = t1.hasR = t1.hasS = true;
  t1.t = {0, 4, 0};
  t1.r = {0, 0, std::sqrt(0.5), std::sqrt(0.5)};
  t1.s = {2, 1, 0.5};
  const NodeTransform t2 = translation(1, 1, 1);
  NodeTransform t3;  // axes permuted, scaled, moved
  t3.hasMatrix = true;
  t3.matrix = {0, 0, 1.5, 0, 1, 0, 0, 0, 0, 2, 0, 0, -3, 2, 1, 1};
  NodeTransform t4;
  t4.hasS = true;
  t4.s = {3, 3, 3};
  NodeTransform t5;  // 30 degrees about x
  t5.hasR = true;
  t5.r = {std::sin(M_PI / 12), 0, 0, std::cos(M_PI / 12)};
  const NodeTransform t6 = translation(0.5, 0, -0.25);

  const int n2 = w.node(t2, meshA);
  const int n1 = w.node(t1, -1, {n2});
  const int n0 = w.node(t0, meshA);
  const int n3 = w.node(t3, meshB);
  const int n6 = w.node(t6, meshA);
  const int n5 = w.node(t5, -1, {n6});
  const int n4 = w.node(t4, -1, {n5});
  w.roots({n0, n1, n3, n4});

  append(s.placed, transformed(a, t0.toMatrix()));
  append(s.placed, transformed(a, multiply(t1.toMatrix(), t2.toMatrix())));
  append(s.placed, transformed(b, t3.toMatrix()));
  append(s.placed, transformed(a, multiply(t4.toMatrix(), multiply(t5.toMatrix(), t6.toMatrix()))));
  return s;
}

std::set<Voxel> sceneVoxels(const std::string& path, int levels) {
  io::SceneOptions o;
  o.levels = levels;
  Result<io::Scene> scene = io::readScene(path, o);
  EXPECT_TRUE(scene.isOk()) << scene.status().toString();
  return scene.isOk() ? testing::voxelSet(scene->dag) : std::set<Voxel>{};
}

TEST(ReadGltf, InstancesPlacedByTheirNodesTransforms) {
  TempDir dir;
  const InstancedScene s = instancedScene();
  const std::string path = dir.write("scene.gltf", s.writer.gltfEmbedded());
  const TriangleMesh m = readOk(path);
  ASSERT_EQ(m.triangleCount(), 3 * 5 + 2u);
  EXPECT_EQ(trianglesOf(m), trianglesOf(s.placed));
  // The same voxels as the hand-placed triangles, at two levels.
  for (int levels : {6, 8}) {
    const std::set<Voxel> got = sceneVoxels(path, levels);
    const std::set<Voxel> want =
        testing::voxelSet(testing::buildFromMesh(s.placed, levels, MeshFit{}));
    EXPECT_FALSE(want.empty());
    EXPECT_EQ(got, want) << "L = " << levels;
  }
}

TEST(ReadGltf, MetadataCountsMeshesInstancesAndTriangles) {
  TempDir dir;
  const std::string path = dir.write("scene.glb", instancedScene().writer.glb());
  Result<io::MeshFile> file = io::readMeshFile(path);
  ASSERT_TRUE(file.isOk()) << file.status().toString();
  EXPECT_EQ(file->metadata[kMetaSourceMeshes], "2");
  EXPECT_EQ(file->metadata[kMetaSourceInstances], "4");
  EXPECT_EQ(file->metadata[kMetaSourceTriangles], "17");
  ASSERT_EQ(file->notes.size(), 1u);
  EXPECT_THAT(file->notes[0], HasSubstr("skipped 2 primitives of points or lines"));

  io::SceneOptions o;
  o.levels = 6;
  Result<io::Scene> scene = io::readScene(path, o);
  ASSERT_TRUE(scene.isOk()) << scene.status().toString();
  EXPECT_EQ(scene->metadata[kMetaSource], "scene.glb");
  EXPECT_EQ(scene->metadata[kMetaSourceInstances], "4");
  EXPECT_EQ(scene->metadata[kMetaOptions],
            "levels=6 voxelization=conservative-surface fit=bounding-box-cube");
  EXPECT_EQ(scene->notes, file->notes);
  EXPECT_EQ(scene->stats.triangles, 17u);
}

TEST(ReadGltf, GlbExternalBinAndDataUriGiveTheSameTriangles) {
  TempDir dir;
  const InstancedScene s = instancedScene();
  const auto want = trianglesOf(s.placed);
  EXPECT_EQ(trianglesOf(readOk(dir.write("a.glb", s.writer.glb()))), want);
  EXPECT_EQ(trianglesOf(readOk(dir.write("b.GLTF", s.writer.gltfEmbedded()))), want);
  // The .bin beside the .gltf, in a folder other than the working one, its
  // name percent-encoded.
  ASSERT_EQ(::mkdir(dir.file("sub").c_str(), 0755), 0);
  dir.write("sub/the data.bin", s.writer.bin());
  const std::string path = dir.write("sub/c.gltf", s.writer.json("the%20data.bin"));
  EXPECT_EQ(trianglesOf(readOk(path)), want);
}

TEST(ReadGltf, IndexTypesAndNoIndices) {
  TempDir dir;
  const TriangleMesh a = wedge();
  for (int type : {5121, 5123, 5125}) {
    GltfWriter w;
    w.roots({w.node(NodeTransform{}, w.mesh({w.triangles(a, type)}))});
    EXPECT_EQ(trianglesOf(readOk(dir.write("i.glb", w.glb()))), trianglesOf(a)) << type;
  }
  // Without indices: every three vertices a triangle.
  GltfWriter w;
  std::vector<float> soup;
  for (uint32_t i : a.indices)
    soup.insert(soup.end(), &a.positions[3 * i], &a.positions[3 * i + 3]);
  const int p = w.positions(soup);
  w.roots({w.node(NodeTransform{},
                  w.mesh({"{\"attributes\":{\"POSITION\":" + std::to_string(p) + "}}"}))});
  EXPECT_EQ(trianglesOf(readOk(dir.write("soup.gltf", w.gltfEmbedded()))), trianglesOf(a));
}

// A Draco mesh of `m`, compressed with 4 bits per coordinate: exact for
// integer corners whose largest extent is 15.
std::unique_ptr<draco::Mesh> dracoMesh(const TriangleMesh& m) {
  draco::TriangleSoupMeshBuilder b;
  b.Start(static_cast<int>(m.triangleCount()));
  const int att = b.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  for (uint32_t f = 0; f < m.triangleCount(); ++f) {
    b.SetAttributeValuesForFace(att, draco::FaceIndex(f), &m.positions[3 * m.indices[3 * f]],
                                &m.positions[3 * m.indices[3 * f + 1]],
                                &m.positions[3 * m.indices[3 * f + 2]]);
  }
  return b.Finalize();
}

TEST(ReadGltf, DracoCompressedEqualsUncompressed) {
  TriangleMesh grid;  // integer corners, extent 15
  testing::Rng rng(5);
  while (grid.triangleCount() < 40) {
    std::array<double, 9> v;
    for (double& c : v) c = rng.below(16);
    const double e1[3] = {v[3] - v[0], v[4] - v[1], v[5] - v[2]};
    const double e2[3] = {v[6] - v[0], v[7] - v[1], v[8] - v[2]};
    const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                         e1[0] * e2[1] - e1[1] * e2[0]};
    if (n[0] == 0 && n[1] == 0 && n[2] == 0) continue;  // Draco drops degenerate faces
    testing::addTriangle(grid, v);
  }
  testing::addTriangle(grid, {0, 0, 0, 15, 0, 0, 0, 0, 15});

  auto scene = draco::SceneUtils::MeshToScene(dracoMesh(grid));
  ASSERT_TRUE(scene.ok()) << scene.status().error_msg_string();
  std::unique_ptr<draco::Scene> s = std::move(scene).value();
  // A second placed copy of the same mesh, moved.
  const draco::SceneNodeIndex n = s->AddNode();
  draco::TrsMatrix trs;
  trs.SetTranslation(Eigen::Vector3d(20, -3, 7));
  s->GetNode(n)->SetTrsMatrix(trs);
  s->GetNode(n)->SetMeshGroupIndex(draco::MeshGroupIndex(0));
  s->AddRootNodeIndex(n);
  draco::DracoCompressionOptions options;
  options.quantization_position.SetQuantizationBits(4);
  draco::SceneUtils::SetDracoCompressionOptions(&options, s.get());
  draco::EncoderBuffer buffer;
  const draco::Status encoded = draco::GltfEncoder().EncodeToBuffer(*s, &buffer);
  ASSERT_TRUE(encoded.ok()) << encoded.error_msg_string();
  const std::string glb(buffer.data(), buffer.size());
  ASSERT_NE(glb.find("KHR_draco_mesh_compression"), std::string::npos);

  GltfWriter w;
  const int mesh = w.mesh({w.triangles(grid)});
  w.roots({w.node(NodeTransform{}, mesh), w.node(translation(20, -3, 7), mesh)});

  TempDir dir;
  const std::string compressed = dir.write("draco.glb", glb);
  const std::string plain = dir.write("plain.glb", w.glb());
  const TriangleMesh c = readOk(compressed);
  ASSERT_EQ(c.triangleCount(), 2 * grid.triangleCount());
  EXPECT_EQ(trianglesOf(c), trianglesOf(readOk(plain)));
  EXPECT_EQ(sceneVoxels(compressed, 7), sceneVoxels(plain, 7));
  Result<io::MeshFile> file = io::readMeshFile(compressed);
  ASSERT_TRUE(file.isOk());
  EXPECT_EQ(file->metadata[kMetaSourceMeshes], "1");
  EXPECT_EQ(file->metadata[kMetaSourceInstances], "2");
}

// ---- refused

TEST(ReadGltfErrors, PointsAndLinesOnly) {
  TempDir dir;
  GltfWriter w;
  const int p = w.positions({0, 0, 0, 1, 1, 1, 2, 0, 1});
  const std::string attr = "{\"attributes\":{\"POSITION\":" + std::to_string(p) + "},\"mode\":";
  w.roots({w.node(NodeTransform{}, w.mesh({attr + "0}", attr + "1}", attr + "3}"}))});
  expectError(dir.write("lines.gltf", w.gltfEmbedded()), StatusCode::kInvalidInput,
              {"no triangles: 3 primitives of points/lines"});
  expectError(dir.write("lines.glb", w.glb()), StatusCode::kInvalidInput,
              {"no triangles: 3 primitives of points/lines"});
}

TEST(ReadGltfErrors, NoMeshPlaced) {
  TempDir dir;
  GltfWriter w;
  w.mesh({w.triangles(wedge())});
  w.roots({w.node(translation(1, 2, 3))});  // the mesh is used by no node
  expectError(dir.write("empty.glb", w.glb()), StatusCode::kInvalidInput,
              {"no triangles: the default scene places no mesh"});
}

TEST(ReadGltfErrors, MissingBin) {
  TempDir dir;
  const InstancedScene s = instancedScene();
  expectError(dir.write("m.gltf", s.writer.json("missing.bin")), StatusCode::kIoError,
              {"buffer file \"missing.bin\"", dir.file("missing.bin")});
  // Shorter than its byteLength.
  dir.write("short.bin", s.writer.bin().substr(0, 10));
  expectError(dir.write("s.gltf", s.writer.json("short.bin")), StatusCode::kInvalidInput,
              {"buffers[0]", "holds 10 bytes"});
  expectError(dir.write("u.gltf", s.writer.json("https://example.com/a.bin")),
              StatusCode::kUnsupportedFormat, {"not a relative file name"});
}

TEST(ReadGltfErrors, EveryTruncatedGlb) {
  TempDir dir;
  GltfWriter w;
  w.roots({w.node(NodeTransform{}, w.mesh({w.triangles(wedge())}))});
  const std::string full = w.glb();
  ASSERT_EQ(readOk(dir.write("full.glb", full)).triangleCount(), 5u);
  for (size_t n = 1; n < full.size(); ++n) {
    expectError(dir.write("cut.glb", full.substr(0, n)), StatusCode::kInvalidInput, {"truncated"});
  }
  // Chunk lengths that lie.
  std::string bad = full;
  bad[12] = static_cast<char>(0xFF);  // the JSON chunk's length
  bad[13] = static_cast<char>(0xFF);
  expectError(dir.write("chunk.glb", bad), StatusCode::kInvalidInput, {"chunk 0", "says"});
  expectError(dir.write("magic.glb", "glTX" + full.substr(4)), StatusCode::kInvalidInput,
              {"not a .glb"});
}

TEST(ReadGltfErrors, UnsupportedRequiredExtension) {
  TempDir dir;
  GltfWriter w;
  w.roots({w.node(NodeTransform{}, w.mesh({w.triangles(wedge())}))});
  w.extra(
      "\"extensionsUsed\":[\"EXT_meshopt_compression\"],"
      "\"extensionsRequired\":[\"EXT_meshopt_compression\"]");
  expectError(dir.write("ext.gltf", w.gltfEmbedded()), StatusCode::kUnsupportedFormat,
              {"requires the extension \"EXT_meshopt_compression\""});
}

TEST(ReadGltfErrors, MalformedJson) {
  TempDir dir;
  GltfWriter w;
  w.roots({w.node(NodeTransform{}, w.mesh({w.triangles(wedge())}))});
  const std::string good = w.gltfEmbedded();
  expectError(dir.write("a.gltf", good.substr(0, good.size() / 2)), StatusCode::kInvalidInput,
              {"malformed JSON at byte"});
  expectError(dir.write("b.gltf", "{\"asset\":{\"version\":\"2.0\"},}"), StatusCode::kInvalidInput,
              {"malformed JSON at byte 27"});
  expectError(dir.write("c.gltf", std::string(100, '[') + std::string(100, ']')),
              StatusCode::kInvalidInput, {"nested deeper than 64"});
  expectError(dir.write("d.gltf", "[1, 2]"), StatusCode::kInvalidInput, {"not an object"});
  expectError(dir.write("e.gltf", "{\"asset\":{\"version\":\"1.0\"}}"),
              StatusCode::kUnsupportedFormat, {"glTF version \"1.0\""});
  expectError(dir.write("f.gltf", w.glb()), StatusCode::kInvalidInput, {"binary .glb"});
}

// Files that would make Draco's decoder read out of bounds or recurse
// forever, refused before it sees them.
TEST(ReadGltfErrors, HostileReferences) {
  TempDir dir;
  const TriangleMesh a = wedge();
  struct Case {
    std::string name, from, to, part;
  };
  GltfWriter w;
  w.roots({w.node(NodeTransform{}, w.mesh({w.triangles(a)}))});
  const std::string good = w.gltfEmbedded();
  const Case cases[] = {
      {"mesh", "\"mesh\":0", "\"mesh\":7", "nodes[0].mesh is 7"},
      {"root", "\"nodes\":[0]", "\"nodes\":[3]", "scenes[0].nodes[0] is 3"},
      {"cycle", "\"mesh\":0", "\"mesh\":0,\"children\":[0]", "a cycle"},
      {"count", "\"count\":5,", "\"count\":500,", "accessors[0] (meshes[0].primitives[0]'s"},
      {"view", "\"bufferView\":1,", "\"bufferView\":9,", "accessors[1].bufferView is 9"},
      {"length", "\"byteLength\":60}", "\"byteLength\":6000}", "bufferViews[0] covers"},
      {"stride", "\"byteLength\":60}", "\"byteLength\":60,\"byteStride\":16}", "reads bytes"},
      {"sparse", "\"type\":\"SCALAR\"", "\"type\":\"SCALAR\",\"sparse\":{}", "sparse"},
      {"matrix", "\"mesh\":0", "\"mesh\":0,\"matrix\":[1,2]", "nodes[0].matrix"},
      {"mode", "\"indices\":1", "\"indices\":1,\"mode\":9", "mode is 9"},
      {"float", "\"componentType\":5125", "\"componentType\":5126", "indices are SCALAR"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const size_t at = good.find(c.from);
    ASSERT_NE(at, std::string::npos);
    std::string text = good;
    text.replace(at, c.from.size(), c.to);
    const std::string path = dir.write(c.name + ".gltf", text);
    std::string printed;
    Result<TriangleMesh> r = testing::readQuietly(path, &printed);
    ASSERT_FALSE(r.isOk());
    EXPECT_THAT(r.status().message(), HasSubstr(c.part));
    EXPECT_EQ(printed, "");
  }
  // An index past the last vertex.
  GltfWriter bad;
  const int p = bad.positions(a.positions);
  const int i = bad.indices({0, 1, 5});
  bad.roots(
      {bad.node(NodeTransform{}, bad.mesh({"{\"attributes\":{\"POSITION\":" + std::to_string(p) +
                                           "},\"indices\":" + std::to_string(i) + "}"}))});
  expectError(dir.write("index.glb", bad.glb()), StatusCode::kInvalidInput,
              {"index 2 is 5 but the primitive has 5 vertices"});
}

TEST(ReadGltfErrors, ExponentialHierarchy) {
  // Each node has the next as two children: 2^40 placed copies.
  TempDir dir;
  GltfWriter w;
  const int mesh = w.mesh({w.triangles(wedge())});
  for (int n = 0; n < 40; ++n)
    w.node("\"children\":[" + std::to_string(n + 1) + "," + std::to_string(n + 1) + "]");
  w.node(NodeTransform{}, mesh);
  w.roots({0});
  expectError(dir.write("exp.glb", w.glb()), StatusCode::kOutOfRange, {"more than 1048576 nodes"});
}

TEST(GltfBase64, Decodes) {
  std::vector<char> out;
  for (const std::string& s : {std::string(""), std::string("a"), std::string("ab"),
                               std::string("abc"), std::string("\xff\x00\x10\x80", 4)}) {
    const std::string enc = testing::base64(s);
    ASSERT_TRUE(detail::decodeBase64(enc.data(), enc.size(), &out)) << enc;
    EXPECT_EQ(std::string(out.begin(), out.end()), s);
  }
  EXPECT_FALSE(detail::decodeBase64("ab!d", 4, &out));
  EXPECT_FALSE(detail::decodeBase64("abcde", 5, &out));
}

}  // namespace
}  // namespace lsvdag
