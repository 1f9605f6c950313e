// The mesh readers behind io::readMesh() (lsvdag/io/mesh_io.h), one file per
// format: obj.cpp, ply.cpp and stl.cpp parse bytes on their own; draco.cpp
// hands OBJ, PLY and .drc files to Draco's decoders; gltf_scan.cpp and
// gltf.cpp read glTF scenes (.gltf, .glb; see gltf.h for what Draco's glTF
// decoder does with bad files and how it is guarded); read_mesh.cpp maps the
// file and picks the reader by extension.
//
// Draco 1.5.5 trusts its input, so no byte reaches it unchecked. What it does
// with bad files (each case is a test in tests/io/mesh/):
//
// - Any empty file: prints "Unable to obtain file size or file empty." to
//   stderr, then fails. readMesh() refuses empty files before any reader.
// - OBJ: a face index past the last vertex (`f 1 2 99` with 3 vertices), a
//   relative index before the first one (`f -1 -2 -4`) and texture/normal
//   indices out of range all decode "successfully" into attribute indices that
//   point outside the data; indices above 2^31 wrap around. NaN, Inf and
//   values that overflow a float (1e39) become non-finite coordinates. A
//   comment after the face indices (`f 1 2 3 # x`) is counted as extra corners
//   and adds degenerate faces at the first vertex. `v<TAB>x y z` is not a
//   vertex, which silently shifts every later index. Faces of fewer than 3 or
//   more than 8 corners, index 0 and unparsable numbers are errors, but without
//   a line number. So scanObj() checks every line first and names it; Draco
//   then decodes a copy in which every line but `v` and `f` is a comment and
//   trailing comments are blanked.
// - PLY: a binary body cut short decodes "successfully": missing vertex data
//   is read from past the end, missing face data yields faces with garbage
//   indices. A huge element count (`element vertex 4000000000`) throws
//   std::length_error out of the reader and aborts the process. Face indices
//   out of range or negative, faces of fewer than 3 corners (skipped) and NaN
//   coordinates all pass. So scanPly() parses the header and walks the whole
//   body (ASCII or binary) before Draco sees it, checking counts, coordinates
//   and indices.
// - STL: a file shorter than its 84-byte header, or one announcing ~2^32
//   triangles, throws std::length_error (abort); a count larger than the
//   body invents triangles from whatever follows; a binary file whose header
//   starts with "solid" (common) is refused as ASCII; ASCII STL is not read at
//   all. So STL, binary and ASCII, is parsed by readStl() without Draco.
// - .drc: garbage and every truncated prefix of a valid file fail cleanly.
//
// Exceptions from Draco are caught as a last line of defence.
//
// Every function here takes the file's bytes as a span (`data`, `size`) and
// the name to use in messages, so it runs the same on a mapped file and on
// bytes in memory (tests/fuzz). Errors are kInvalidInput naming `name`, the
// line (text formats) or the element, or kOutOfRange for more vertices or
// faces than the mesh reader supports; nothing is printed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "lsvdag/mesh.h"
#include "lsvdag/status.h"

namespace draco {
class Mesh;
}  // namespace draco

namespace lsvdag::detail {

/// What a scanner found in a file that Draco then decodes: the decoded mesh
/// must have exactly these counts.
struct MeshCounts {
  uint64_t vertices = 0;
  uint64_t triangles = 0;  // after triangulating polygons as fans
};

/// Checks every line of an OBJ file (obj.cpp). With `dracoText`, also sets it
/// to the same bytes rewritten into what Draco decodes correctly (same
/// length): only `v` and `f` lines, no trailing comments, a space after `v`.
Result<MeshCounts> scanObj(const char* data, size_t size, const std::string& name,
                           std::vector<char>* dracoText = nullptr);

/// Parses a PLY header (ASCII or binary little-endian) and walks its whole
/// body, checking counts, coordinates and face indices (ply.cpp).
/// `vertices` is the vertex element's count.
Result<MeshCounts> scanPly(const char* data, size_t size, const std::string& name);

/// Reads a binary or ASCII STL file (stl.cpp); corners at bit-identical
/// positions become one vertex.
Result<TriangleMesh> readStl(const char* data, size_t size, const std::string& name);

/// Draco glue (draco.cpp): scanObj() or scanPly() first, then Draco's
/// decoder; for .drc, Draco's decoder alone. The result's counts are checked
/// against the scan. May throw what Draco throws.
Result<TriangleMesh> decodeObj(const char* data, size_t size, const std::string& name);
Result<TriangleMesh> decodePly(const char* data, size_t size, const std::string& name);
Result<TriangleMesh> decodeDrc(const char* data, size_t size, const std::string& name);

/// Draco allocates for the triangle and vertex counts of a .drc header before
/// it reads the data. A file claiming more than kMaxDrcFacesPerByte triangles
/// per byte of file (and more than kMaxDrcFacesFloor), or more than three
/// vertices per such triangle, is refused as damaged. Draco's densest
/// encodings of regular grids take about 7 triangles per byte. Every
/// bitstream Draco decodes (1.x to 2.2) is checked, metadata skipped.
constexpr uint64_t kMaxDrcFacesPerByte = 256;
constexpr uint64_t kMaxDrcFacesFloor = uint64_t(1) << 22;
Status checkDrcCounts(const char* data, size_t size, const std::string& name);

/// The positions and triangles of a decoded Draco mesh, every face's points
/// checked (draco.cpp; also used by the glTF reader, gltf.h).
Result<TriangleMesh> meshFromDraco(const std::string& name, const draco::Mesh& mesh);

}  // namespace lsvdag::detail
