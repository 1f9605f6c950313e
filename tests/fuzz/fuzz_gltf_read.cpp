// libFuzzer target for the glTF reader (lib/src/io/mesh/gltf.h) on bytes in
// memory: a .glb when they begin with its magic, else .gltf JSON; external
// buffers are not read. planGltf() checks and sanitizes them, then Draco's
// scene io decodes the sanitized copy (through a temporary file): what it
// reads must be a well-formed mesh with the counts the plan announced.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "io/mesh/gltf.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lsvdag;
  const char* bytes = reinterpret_cast<const char*>(data);
  const bool glb = size >= 4 && std::memcmp(bytes, "glTF", 4) == 0;
  Result<detail::GltfMesh> r = invalidInput("not read");
  try {
    r = detail::decodeGltf(bytes, size, glb, "fuzz", detail::GltfUriLoader());
  } catch (...) {
    return 0;  // readMesh() turns what Draco throws into an error
  }
  if (!r) return 0;
  const TriangleMesh& mesh = r->mesh;
  if (mesh.triangleCount() == 0 || mesh.triangleCount() != r->triangles) std::abort();
  if (r->instances == 0 || r->meshes == 0 || mesh.indices.size() % 3 != 0) std::abort();
  for (uint32_t i : mesh.indices) {
    if (i >= mesh.vertexCount()) std::abort();
  }
  return 0;
}
