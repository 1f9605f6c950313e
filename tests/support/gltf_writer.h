// Small glTF 2.0 files written by hand for the tests: positions and indices
// in one binary buffer, meshes, nodes with their transforms, one scene; out
// as .gltf JSON with the buffer in a base64 data URI or an external .bin
// file, or as a .glb. Also the transforms of glTF nodes, computed here
// independently of Draco, to place triangles by hand.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "lsvdag/mesh.h"

namespace lsvdag::testing {

using Vec3 = std::array<float, 3>;
/// A 4x4 matrix, column-major as glTF stores it.
using Mat4 = std::array<double, 16>;

/// A node's local transform: a matrix, or translation, rotation (x, y, z, w
/// quaternion) and scale, each optional.
struct NodeTransform {
  bool hasMatrix = false;
  Mat4 matrix{};
  bool hasT = false, hasR = false, hasS = false;
  std::array<double, 3> t{0, 0, 0};
  std::array<double, 4> r{0, 0, 0, 1};
  std::array<double, 3> s{1, 1, 1};

  /// The transform as a matrix: M, or T * R * S.
  Mat4 toMatrix() const;
  /// The JSON members (without braces), empty for the identity.
  std::string json() const;
};

Mat4 identity();
Mat4 multiply(const Mat4& a, const Mat4& b);
/// `m` applied to every vertex of `mesh` (computed in double, stored as float).
TriangleMesh transformed(const TriangleMesh& mesh, const Mat4& m);
/// The triangles of `b` appended to `a`.
void append(TriangleMesh& a, const TriangleMesh& b);

class GltfWriter {
 public:
  /// Accessors of positions (VEC3 float) and of indices (SCALAR of 5121,
  /// 5123 or 5125), each in a buffer view of its own; returns the accessor.
  int positions(const std::vector<float>& xyz);
  int indices(const std::vector<uint32_t>& values, int componentType = 5125);
  /// A mesh of primitives given as JSON objects; returns its index.
  int mesh(const std::vector<std::string>& primitives);
  /// A triangle primitive over a TriangleMesh (its own accessors).
  std::string triangles(const TriangleMesh& m, int componentType = 5125);
  /// A node; `members` is JSON without braces ("\"mesh\":0,\"children\":[1]").
  int node(const std::string& members);
  int node(const NodeTransform& t, int mesh = -1, const std::vector<int>& children = {});
  /// The scene's root nodes (scenes[0]).
  void roots(const std::vector<int>& nodes) { roots_ = nodes; }
  /// Members added to the top-level object ("\"extensionsRequired\":[...]").
  void extra(const std::string& members) { extra_ = members; }

  /// The binary buffer.
  const std::string& bin() const { return bin_; }
  /// The JSON text; `uri` is the buffer's uri (empty: none, as in a .glb).
  std::string json(const std::string& uri) const;
  /// .gltf with the buffer as a base64 data URI.
  std::string gltfEmbedded() const;
  /// .glb with the buffer as its BIN chunk.
  std::string glb() const;

 private:
  std::string bin_;
  std::vector<std::string> views_, accessors_, meshes_, nodes_;
  std::vector<int> roots_;
  std::string extra_;
};

/// A .glb container of `json` and `bin` chunks (bin empty: none).
std::string glbContainer(const std::string& json, const std::string& bin);
std::string base64(const std::string& bytes);

}  // namespace lsvdag::testing
