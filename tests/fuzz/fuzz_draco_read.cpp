// libFuzzer target for the readers that hand bytes to Draco's decoders
// (lib/src/io/mesh/draco.cpp), on bytes in memory: a .drc file when they
// begin with Draco's magic, a PLY file when with "ply", else OBJ text. OBJ
// and PLY pass our scanners first (obj_scan, ply_scan); a .drc file goes to
// Draco's decoder as it is. Whatever decodes must be a mesh whose indices
// lie below its vertex count. Draco itself is not instrumented (Debian's
// library): only its crashes are seen, not its out-of-bounds reads.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "io/mesh/mesh_formats.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lsvdag;
  // A copy of exactly `size` bytes, so that a read past them is an ASan error.
  const std::vector<char> bytes(data, data + size);
  const char* p = bytes.data();
  Result<TriangleMesh> r = invalidInput("not read");
  try {
    if (size >= 5 && std::memcmp(p, "DRACO", 5) == 0) {
      r = detail::decodeDrc(p, size, "fuzz");
    } else if (size >= 3 && std::memcmp(p, "ply", 3) == 0) {
      r = detail::decodePly(p, size, "fuzz");
    } else {
      r = detail::decodeObj(p, size, "fuzz");
    }
  } catch (const std::exception&) {
    return 0;  // readMesh() turns what Draco throws into an error
  }
  if (!r) return 0;
  const TriangleMesh& mesh = *r;
  if (mesh.indices.size() % 3 != 0) std::abort();
  for (uint32_t i : mesh.indices) {
    if (i >= mesh.vertexCount()) std::abort();
  }
  return 0;
}
