// Draco glue: OBJ and PLY files, once scanned, and Draco's own .drc files
// decoded by Draco's decoders into a TriangleMesh (mesh_formats.h).
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "draco/compression/decode.h"
#include "draco/core/decoder_buffer.h"
#include "draco/io/obj_decoder.h"
#include "draco/io/ply_decoder.h"
#include "draco/mesh/mesh.h"
#include "io/mesh/mesh_formats.h"

namespace lsvdag::detail {

Result<TriangleMesh> meshFromDraco(const std::string& name, const draco::Mesh& mesh) {
  const draco::PointAttribute* pos = mesh.GetNamedAttribute(draco::GeometryAttribute::POSITION);
  if (pos == nullptr || pos->num_components() < 3) {
    return invalidInput(name + ": the mesh has no 3D vertex positions");
  }
  // Draco converts its stored values with a plain load of the stored type: a
  // file that says its positions are booleans (or of no type) would have any
  // byte read as a bool, which is undefined. Only numbers are positions.
  const draco::DataType type = pos->data_type();
  if (type < draco::DT_INT8 || type > draco::DT_FLOAT64) {
    return invalidInput(name + ": the vertex positions are stored as " +
                        (type == draco::DT_BOOL ? std::string("booleans")
                                                : "Draco data type " + std::to_string(int(type))) +
                        ", not numbers");
  }
  TriangleMesh out;
  const size_t values = pos->size();
  out.positions.resize(3 * values);
  for (draco::AttributeValueIndex i(0); i < static_cast<uint32_t>(values); ++i) {
    float p[3];
    if (!pos->ConvertValue<float, 3>(i, p)) {
      return invalidInput(name + ": vertex " + std::to_string(i.value()) +
                          " cannot be read as 3 floats");
    }
    std::copy(p, p + 3, &out.positions[3 * static_cast<size_t>(i.value())]);
  }
  out.indices.reserve(3 * static_cast<size_t>(mesh.num_faces()));
  for (draco::FaceIndex f(0); f < mesh.num_faces(); ++f) {
    const draco::Mesh::Face& face = mesh.face(f);
    for (int c = 0; c < 3; ++c) {
      if (face[c].value() >= mesh.num_points()) {
        return invalidInput(name + ": face " + std::to_string(f.value()) + " references point " +
                            std::to_string(face[c].value()) + " but the mesh has " +
                            std::to_string(mesh.num_points()) + " points");
      }
      out.indices.push_back(pos->mapped_index(face[c]).value());
    }
  }
  return out;
}

namespace {

// The decoded mesh, checked against what the scan counted (0: not counted).
Result<TriangleMesh> checked(const std::string& name, const draco::Mesh& mesh,
                             const MeshCounts& expect) {
  if (expect.triangles != 0 && mesh.num_faces() != expect.triangles) {
    return invalidInput(name + ": the reader decoded " + std::to_string(mesh.num_faces()) +
                        " triangles where the file holds " + std::to_string(expect.triangles));
  }
  LSVDAG_ASSIGN_OR_RETURN(TriangleMesh out, meshFromDraco(name, mesh));
  if (expect.vertices != 0 && out.vertexCount() != expect.vertices) {
    return invalidInput(name + ": the reader decoded " + std::to_string(out.vertexCount()) +
                        " vertices where the file holds " + std::to_string(expect.vertices));
  }
  return out;
}

}  // namespace

Result<TriangleMesh> decodeObj(const char* data, size_t size, const std::string& name) {
  // Draco decodes a rewritten copy of the text (scanObj), the one copy of
  // the file this reader makes.
  std::vector<char> text;
  LSVDAG_ASSIGN_OR_RETURN(const MeshCounts counts, scanObj(data, size, name, &text));
  draco::ObjDecoder decoder;
  decoder.set_deduplicate_input_values(false);  // keep vertex i = the i-th 'v' line
  draco::DecoderBuffer buffer;
  buffer.Init(text.data(), text.size());
  draco::Mesh mesh;
  const draco::Status s = decoder.DecodeFromBuffer(&buffer, &mesh);
  if (!s.ok()) return invalidInput(name + ": cannot parse OBJ: " + s.error_msg_string());
  return checked(name, mesh, counts);
}

Result<TriangleMesh> decodePly(const char* data, size_t size, const std::string& name) {
  LSVDAG_ASSIGN_OR_RETURN(const MeshCounts counts, scanPly(data, size, name));
  draco::PlyDecoder decoder;
  draco::DecoderBuffer buffer;
  buffer.Init(data, size);
  draco::Mesh mesh;
  const draco::Status s = decoder.DecodeFromBuffer(&buffer, &mesh);
  if (!s.ok()) return invalidInput(name + ": cannot parse PLY: " + s.error_msg_string());
  // Only the triangle count is compared for PLY.
  return checked(name, mesh, MeshCounts{0, counts.triangles});
}

namespace {

// A reader of the start of a .drc file: Draco's header and the counts at the
// start of its connectivity.
struct DrcReader {
  const uint8_t* p;
  size_t n, at = 0;
  bool byte(uint32_t& v) {
    if (at >= n) return false;
    v = p[at++];
    return true;
  }
  bool varint(uint64_t& v) {  // LEB128, as Draco's DecodeVarint
    v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      uint32_t b;
      if (!byte(b)) return false;
      v |= uint64_t(b & 0x7f) << shift;
      if ((b & 0x80) == 0) return true;
    }
    return false;
  }
  bool u32(uint64_t& v) {  // little-endian, as Draco's Decode(uint32_t*)
    if (n - at < 4) return false;
    v = uint64_t(p[at]) | uint64_t(p[at + 1]) << 8 | uint64_t(p[at + 2]) << 16 |
        uint64_t(p[at + 3]) << 24;
    at += 4;
    return true;
  }
  // Skips Draco's metadata: a varint count of attribute metadata (each an id
  // and a metadata), then the geometry's metadata. A metadata is a varint
  // count of entries (a byte-long key, a byte-long value), then a varint count
  // of sub-metadata (a byte-long key, then a metadata). Every step reads bytes,
  // so the walk ends within the file; nesting stops at 64 levels.
  bool skipMetadata() {
    uint64_t attributes = 0;
    if (!varint(attributes)) return false;
    for (uint64_t a = 0; a < attributes; ++a) {
      uint64_t id;
      if (!varint(id) || !metadata(0)) return false;
    }
    return metadata(0);
  }
  bool metadata(int depth) {
    if (depth > 64) return false;
    uint64_t entries = 0, subs = 0;
    if (!varint(entries)) return false;
    for (uint64_t e = 0; e < entries; ++e) {
      if (!skipBytes() || !skipBytes()) return false;
    }
    if (!varint(subs)) return false;
    for (uint64_t s = 0; s < subs; ++s) {
      if (!skipBytes() || !metadata(depth + 1)) return false;
    }
    return true;
  }
  bool skipBytes() {  // a byte-long length, then that many bytes
    uint32_t len;
    if (!byte(len) || n - at < len) return false;
    at += len;
    return true;
  }
  // A count: a varint from `varintFrom` (major * 10 + minor) on, else 32 bits.
  bool count(uint32_t version, uint32_t varintFrom, uint64_t& v) {
    return version >= varintFrom ? varint(v) : u32(v);
  }
};

}  // namespace

Status checkDrcCounts(const char* data, size_t size, const std::string& name) {
  DrcReader r{reinterpret_cast<const uint8_t*>(data), size};
  if (size < 11 || std::memcmp(data, "DRACO", 5) != 0) return Status::ok();  // Draco says why
  r.at = 5;
  uint32_t major = 0, minor = 0, type = 0, method = 0, flagsLo = 0, flagsHi = 0;
  r.byte(major), r.byte(minor), r.byte(type), r.byte(method), r.byte(flagsLo), r.byte(flagsHi);
  const uint32_t version = major * 10 + std::min<uint32_t>(minor, 9);
  // Counts are read for meshes of every bitstream Draco decodes (1.x to 2.2),
  // after the metadata when the flag says there is some (read from 1.3 on).
  // Below 2.2 the edgebreaker writes a count of new vertices first; below 2.0
  // (2.2 for sequential connectivity) the counts are 32-bit words.
  if (type != 1 || major < 1 || version > 22) return Status::ok();
  if ((flagsHi & 0x80) != 0 && version >= 13 && !r.skipMetadata()) return Status::ok();
  uint64_t faces = 0, vertices = 0;
  bool read = false;
  if (method == 0) {  // sequential: faces, points
    read = r.count(version, 22, faces) && r.count(version, 22, vertices);
  } else if (method == 1) {  // edgebreaker: traversal type, [new vertices], vertices, faces
    uint32_t traversal = 0;
    uint64_t newVertices = 0;
    read = r.byte(traversal) && (version >= 22 || r.count(version, 20, newVertices)) &&
           r.count(version, 20, vertices) && r.count(version, 20, faces);
  }
  if (!read) return Status::ok();
  const uint64_t maxFaces = std::max<uint64_t>(kMaxDrcFacesFloor, kMaxDrcFacesPerByte * size);
  if (faces > maxFaces || vertices > 3 * maxFaces) {
    return invalidInput(name + ": the file is damaged: its header claims " + std::to_string(faces) +
                        " triangles and " + std::to_string(vertices) + " vertices in " +
                        std::to_string(size) + " bytes (at most " + std::to_string(maxFaces) +
                        " triangles are read from a file this size)");
  }
  return Status::ok();
}

Result<TriangleMesh> decodeDrc(const char* data, size_t size, const std::string& name) {
  // Draco allocates for the counts in the header before it reads the data:
  // 48 bytes can ask for gigabytes.
  LSVDAG_RETURN_IF_ERROR(checkDrcCounts(data, size, name));
  draco::DecoderBuffer buffer;
  buffer.Init(data, size);
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) {
    return invalidInput(name +
                        ": cannot decode Draco mesh: " + decoded.status().error_msg_string());
  }
  std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  if (!mesh) return invalidInput(name + ": cannot decode Draco mesh");
  return checked(name, *mesh, MeshCounts{});
}

}  // namespace lsvdag::detail
