// glTF 2.0 (.gltf and .glb) scenes as meshes (mesh_formats.h, io::readMesh).
//
// Two halves. gltf_scan.cpp (lsvdag_io_parsers, no Draco) parses the
// container and the JSON (json.h), checks everything the scene's geometry depends on
// and writes a sanitized .glb: only the default scene, the nodes it reaches,
// its triangle primitives (POSITION and indices, Draco-compressed or not),
// their accessors and buffer views copied into one binary chunk. gltf.cpp
// (lsvdag_io_module) decodes that copy with Draco's scene io
// (draco::ReadSceneFromFile) and places every mesh instance with its node's
// global transform into one TriangleMesh.
//
// Why a sanitized copy: Draco 1.5.5's glTF decoder (over its bundled
// tinygltf) indexes accessors, buffer views, buffers, nodes, meshes,
// materials and textures by the file's numbers without range checks, reads
// accessor data without checking it lies inside its buffer, and uses index
// values unchecked: a hostile file reads out of bounds. A node that is its
// own descendant recurses without end; a node hierarchy in which nodes have
// several parents is expanded into a tree, exponential in its depth. A
// primitive of lines or strips fails the whole file ("Unsupported primitive
// indices mode"). Materials and textures make it read image files (a missing
// one fails the file). Seen with draco::ReadSceneFromFile() on small .gltf
// files (the seeds in tests/fuzz/corpus/gltf_read/): a node among its own
// children, a POSITION count of 50,000,000 over 60 bytes, a node's mesh 5 of
// 1, an index value of 40,000,000 and a material's texture 7 of none each
// crash the process with SIGSEGV; only an indices accessor out of range is
// caught by tinygltf. So no byte of the user's file reaches Draco:
// Draco reads the copy, in which every number has been checked, every index
// value is below its vertex count and nothing but geometry is left.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "lsvdag/mesh.h"
#include "lsvdag/status.h"

namespace lsvdag::detail {

/// A buffer's bytes: where they are and how many.
struct ByteSpan {
  const char* data = nullptr;
  size_t size = 0;
};

/// Gives the bytes of the external file a buffer's `uri` names (relative to
/// the .gltf file's folder); the bytes must stay valid until planGltf()
/// returns. Errors name the file.
using GltfUriLoader = std::function<Result<ByteSpan>(const std::string& uri)>;

/// A Draco-compressed primitive (KHR_draco_mesh_compression): its Draco
/// bitstream and what decoding it must give.
struct GltfDracoPrimitive {
  std::string where;        // "meshes[0].primitives[1]"
  size_t offset = 0;        // the Draco bitstream's bytes: where in GltfPlan::glb
  size_t size = 0;          // and how many
  uint32_t positionId = 0;  // the POSITION attribute's unique id
  uint64_t vertices = 0;    // the POSITION accessor's count
  uint64_t indexCount = 0;  // the indices accessor's count (0: none)
};

/// What planGltf() found and the sanitized copy for Draco.
struct GltfPlan {
  std::vector<char> glb;          // the sanitized .glb
  uint64_t meshes = 0;            // glTF meshes with triangles that the scene places
  uint64_t instances = 0;         // placed copies of those meshes (nodes expanded as a tree)
  uint64_t primitives = 0;        // triangle primitives of those meshes
  uint64_t placedPrimitives = 0;  // the same counted per instance
  uint64_t triangles = 0;         // triangles after instancing
  uint64_t vertices = 0;          // vertices after instancing
  uint64_t skippedPoints = 0;     // primitives of points, lines, line loops or strips
  uint64_t skippedStrips = 0;     // primitives of triangle strips or fans
  std::vector<GltfDracoPrimitive> draco;
  std::vector<std::string> notes;  // for the user: what was skipped
};

/// Parses `data` (a .glb container when `glb`, else glTF JSON text), checks
/// it and writes the sanitized copy. External buffers are read through
/// `load` (may be empty: external buffers then fail). Errors are
/// kInvalidInput naming `name` and the element ("accessors[3].count ..."),
/// kUnsupportedFormat for a required extension or feature the reader does
/// not support, kOutOfRange for more than it supports, or what `load` gives.
Result<GltfPlan> planGltf(const char* data, size_t size, bool glb, const std::string& name,
                          const GltfUriLoader& load);

/// Decodes base64 text (a data URI's payload) into `out`; false on a
/// character outside the alphabet or bad padding.
bool decodeBase64(const char* data, size_t size, std::vector<char>* out);

/// A glTF scene as one mesh, and what it was made of.
struct GltfMesh {
  TriangleMesh mesh;
  uint64_t meshes = 0, instances = 0, triangles = 0;  // as in GltfPlan
  std::vector<std::string> notes;
};

/// planGltf(), then every Draco-compressed primitive decoded alone by Draco's
/// decoder and checked against its accessors, then the sanitized copy
/// written to a temporary file in the system's temporary folder (TMPDIR),
/// decoded with draco::ReadSceneFromFile() and removed; each mesh instance
/// placed with its global transform (gltf.cpp). May throw what Draco throws.
Result<GltfMesh> decodeGltf(const char* data, size_t size, bool glb, const std::string& name,
                            const GltfUriLoader& load);

}  // namespace lsvdag::detail
