// io::readMesh() itself: the extensions it knows, and the errors that come
// before any format's reader (docs/architecture.md §Bad input): a missing file,
// a directory, an unknown extension, an empty file, garbage bytes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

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

TEST(IsMeshPath, KnowsTheExtensions) {
  for (const char* p : {"a.obj", "a.ply", "a.stl", "a.drc", "a.gltf", "a.glb", "A.OBJ", "B.GLB",
                        "dir.x/b.Ply", "/tmp/x.y.stl"}) {
    EXPECT_TRUE(io::isMeshPath(p)) << p;
  }
  for (const char* p : {"a", "a.vdb", "a.objx", "a.gltfx", "obj", "dir.obj/file", "a.", ""}) {
    EXPECT_FALSE(io::isMeshPath(p)) << p;
  }
}

TEST(ReadMeshErrors, MissingFileIsAnIoError) {
  TempDir dir;
  expectError(dir.file("nothere.obj"), StatusCode::kIoError, {"no such file"});
  expectError(dir.file("nodir/nothere.ply"), StatusCode::kIoError, {});
}

TEST(ReadMeshErrors, DirectoryIsAnIoError) {
  TempDir dir;
  std::filesystem::create_directory(dir.file("d.obj"));
  expectError(dir.file("d.obj"), StatusCode::kIoError, {"directory"});
}

TEST(ReadMeshErrors, UnknownExtension) {
  TempDir dir;
  for (const char* name : {"m.xyz", "m", "m.obj.bak"}) {
    expectError(dir.write(name, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
                StatusCode::kInvalidArgument, {"unknown mesh extension"});
  }
}

TEST(ReadMeshErrors, EmptyFiles) {
  // Draco prints to stderr on an empty file; the library must not.
  TempDir dir;
  for (const char* name : {"e.obj", "e.ply", "e.stl", "e.drc"}) {
    expectError(dir.write(name, ""), StatusCode::kInvalidInput, {"empty"});
  }
}

TEST(ReadMeshErrors, GarbageBytes) {
  TempDir dir;
  std::string garbage;
  testing::Rng rng(1);
  for (int i = 0; i < 300; ++i) garbage += static_cast<char>(rng.next());
  for (const char* name : {"g.obj", "g.ply", "g.stl", "g.drc"}) {
    expectError(dir.write(name, garbage), StatusCode::kInvalidInput, {});
  }
  expectError(dir.write("short.stl", "\x01\x02\xff"), StatusCode::kInvalidInput, {"84"});
  expectError(dir.write("text.ply", "hello\nworld\n"), StatusCode::kInvalidInput,
              {"not a PLY file"});
  expectError(dir.write("text.drc", "v 0 0 0\n"), StatusCode::kInvalidInput, {});
}

}  // namespace
}  // namespace lsvdag
