// Mesh files into TriangleMesh, through Draco's io (lsvdag::io target).
#pragma once

#include <string>
#include <vector>

#include "lsvdag/api.h"
#include "lsvdag/format.h"
#include "lsvdag/mesh.h"
#include "lsvdag/status.h"

namespace lsvdag::io {

/// Reads an OBJ, PLY, STL, Draco (.drc) or glTF 2.0 (.gltf, .glb) mesh.
/// Polygons are triangulated by the reader. A glTF file gives the triangles
/// of its default scene: every mesh instance placed by its node's global
/// transform, triangle primitives only (Draco-compressed ones too), points,
/// lines and strips skipped. Fails with kInvalidArgument (unknown
/// extension), kIoError (missing/unreadable file or glTF buffer file),
/// kInvalidInput (malformed or truncated file, no positions, non-finite
/// vertex, index out of range, no triangles), kUnsupportedFormat (a glTF
/// feature or required extension the reader does not support), each message
/// naming the file and the offending line or element.
LSVDAG_API Result<TriangleMesh> readMesh(const std::string& path);

/// A mesh file's triangles and what the file says about its make-up.
struct MeshFile {
  TriangleMesh mesh;
  /// glTF: kMetaSourceMeshes, kMetaSourceInstances and kMetaSourceTriangles
  /// (lsvdag/format.h); empty for the other formats.
  Metadata metadata;
  /// Things to tell the user, such as primitives that were skipped.
  std::vector<std::string> notes;
};

/// readMesh(), with the file's metadata and notes.
LSVDAG_API Result<MeshFile> readMeshFile(const std::string& path);

/// Whether `path` has an extension readMesh() handles (case-insensitive):
/// .obj .ply .stl .drc .gltf .glb.
LSVDAG_API bool isMeshPath(const std::string& path);

}  // namespace lsvdag::io
