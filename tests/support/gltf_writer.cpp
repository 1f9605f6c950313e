// Hand-written glTF files for the tests (gltf_writer.h).
#include "support/gltf_writer.h"

#include <algorithm>
#include <cstdio>
#include <cstring>

namespace lsvdag::testing {
namespace {

std::string number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

template <size_t N>
std::string numbers(const std::array<double, N>& v) {
  std::string s = "[";
  for (size_t i = 0; i < N; ++i) s += (i ? "," : "") + number(v[i]);
  return s + "]";
}

void le32(std::string& out, uint32_t v) {
  for (int k = 0; k < 4; ++k) out.push_back(static_cast<char>(v >> (8 * k) & 0xFF));
}

}  // namespace

Mat4 identity() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }

Mat4 multiply(const Mat4& a, const Mat4& b) {
  Mat4 c{};
  for (int col = 0; col < 4; ++col)
    for (int row = 0; row < 4; ++row) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a[4 * k + row] * b[4 * col + k];
      c[4 * col + row] = s;
    }
  return c;
}

Mat4 NodeTransform::toMatrix() const {
  if (hasMatrix) return matrix;
  const double x = r[0], y = r[1], z = r[2], w = r[3];
  Mat4 rot = identity();
  rot[0] = 1 - 2 * (y * y + z * z);
  rot[1] = 2 * (x * y + z * w);
  rot[2] = 2 * (x * z - y * w);
  rot[4] = 2 * (x * y - z * w);
  rot[5] = 1 - 2 * (x * x + z * z);
  rot[6] = 2 * (y * z + x * w);
  rot[8] = 2 * (x * z + y * w);
  rot[9] = 2 * (y * z - x * w);
  rot[10] = 1 - 2 * (x * x + y * y);
  Mat4 sc = identity();
  sc[0] = s[0];
  sc[5] = s[1];
  sc[10] = s[2];
  Mat4 tr = identity();
  tr[12] = t[0];
  tr[13] = t[1];
  tr[14] = t[2];
  return multiply(tr, multiply(rot, sc));
}

std::string NodeTransform::json() const {
  std::string out;
  auto add = [&out](const std::string& m) { out += (out.empty() ? "" : ",") + m; };
  if (hasMatrix) add("\"matrix\":" + numbers(matrix));
  if (hasT) add("\"translation\":" + numbers(t));
  if (hasR) add("\"rotation\":" + numbers(r));
  if (hasS) add("\"scale\":" + numbers(s));
  return out;
}

TriangleMesh transformed(const TriangleMesh& mesh, const Mat4& m) {
  TriangleMesh out = mesh;
  for (size_t v = 0; v < mesh.vertexCount(); ++v) {
    const double p[3] = {mesh.positions[3 * v], mesh.positions[3 * v + 1],
                         mesh.positions[3 * v + 2]};
    for (int r = 0; r < 3; ++r) {
      out.positions[3 * v + r] =
          static_cast<float>(m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r]);
    }
  }
  return out;
}

void append(TriangleMesh& a, const TriangleMesh& b) {
  const auto first = static_cast<uint32_t>(a.vertexCount());
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  for (uint32_t i : b.indices) a.indices.push_back(first + i);
}

int GltfWriter::positions(const std::vector<float>& xyz) {
  while (bin_.size() % 4 != 0) bin_.push_back('\0');
  const size_t at = bin_.size();
  bin_.append(reinterpret_cast<const char*>(xyz.data()), xyz.size() * 4);
  float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
  for (size_t i = 0; i < xyz.size(); ++i) {
    lo[i % 3] = std::min(lo[i % 3], xyz[i]);
    hi[i % 3] = std::max(hi[i % 3], xyz[i]);
  }
  views_.push_back("{\"buffer\":0,\"byteOffset\":" + std::to_string(at) +
                   ",\"byteLength\":" + std::to_string(xyz.size() * 4) + "}");
  accessors_.push_back("{\"bufferView\":" + std::to_string(views_.size() - 1) +
                       ",\"componentType\":5126,\"count\":" + std::to_string(xyz.size() / 3) +
                       ",\"type\":\"VEC3\",\"min\":[" + number(lo[0]) + "," + number(lo[1]) + "," +
                       number(lo[2]) + "],\"max\":[" + number(hi[0]) + "," + number(hi[1]) + "," +
                       number(hi[2]) + "]}");
  return static_cast<int>(accessors_.size() - 1);
}

int GltfWriter::indices(const std::vector<uint32_t>& values, int componentType) {
  while (bin_.size() % 4 != 0) bin_.push_back('\0');
  const size_t at = bin_.size();
  const int size = componentType == 5121 ? 1 : componentType == 5123 ? 2 : 4;
  for (uint32_t v : values) {
    for (int k = 0; k < size; ++k) bin_.push_back(static_cast<char>(v >> (8 * k) & 0xFF));
  }
  views_.push_back("{\"buffer\":0,\"byteOffset\":" + std::to_string(at) +
                   ",\"byteLength\":" + std::to_string(values.size() * size_t(size)) + "}");
  accessors_.push_back("{\"bufferView\":" + std::to_string(views_.size() - 1) +
                       ",\"componentType\":" + std::to_string(componentType) +
                       ",\"count\":" + std::to_string(values.size()) + ",\"type\":\"SCALAR\"}");
  return static_cast<int>(accessors_.size() - 1);
}

int GltfWriter::mesh(const std::vector<std::string>& primitives) {
  std::string s = "{\"primitives\":[";
  for (size_t i = 0; i < primitives.size(); ++i) s += (i ? "," : "") + primitives[i];
  meshes_.push_back(s + "]}");
  return static_cast<int>(meshes_.size() - 1);
}

std::string GltfWriter::triangles(const TriangleMesh& m, int componentType) {
  const int p = positions(m.positions);
  const int i = indices(m.indices, componentType);
  return "{\"attributes\":{\"POSITION\":" + std::to_string(p) +
         "},\"indices\":" + std::to_string(i) + "}";
}

int GltfWriter::node(const std::string& members) {
  nodes_.push_back("{" + members + "}");
  return static_cast<int>(nodes_.size() - 1);
}

int GltfWriter::node(const NodeTransform& t, int mesh, const std::vector<int>& children) {
  std::string s = t.json();
  auto add = [&s](const std::string& m) { s += (s.empty() ? "" : ",") + m; };
  if (mesh >= 0) add("\"mesh\":" + std::to_string(mesh));
  if (!children.empty()) {
    std::string c = "\"children\":[";
    for (size_t i = 0; i < children.size(); ++i) c += (i ? "," : "") + std::to_string(children[i]);
    add(c + "]");
  }
  return node(s);
}

std::string GltfWriter::json(const std::string& uri) const {
  auto list = [](const std::vector<std::string>& v) {
    std::string s = "[";
    for (size_t i = 0; i < v.size(); ++i) s += (i ? ",\n" : "\n") + v[i];
    return s + "]";
  };
  std::string roots;
  for (size_t i = 0; i < roots_.size(); ++i) roots += (i ? "," : "") + std::to_string(roots_[i]);
  std::string s = "{\"asset\":{\"version\":\"2.0\",\"generator\":\"lsvdag tests\"}";
  if (!extra_.empty()) s += "," + extra_;
  s += ",\"scene\":0,\"scenes\":[{\"nodes\":[" + roots + "]}]";
  s += ",\"nodes\":" + list(nodes_) + ",\"meshes\":" + list(meshes_);
  s += ",\"accessors\":" + list(accessors_) + ",\"bufferViews\":" + list(views_);
  s += ",\"buffers\":[{\"byteLength\":" + std::to_string(bin_.size());
  if (!uri.empty()) s += ",\"uri\":\"" + uri + "\"";
  return s + "}]}\n";
}

std::string GltfWriter::gltfEmbedded() const {
  return json("data:application/octet-stream;base64," + base64(bin_));
}

std::string GltfWriter::glb() const { return glbContainer(json(""), bin_); }

std::string glbContainer(const std::string& json, const std::string& bin) {
  std::string j = json, b = bin;
  while (j.size() % 4 != 0) j.push_back(' ');
  while (b.size() % 4 != 0) b.push_back('\0');
  std::string out = "glTF";
  le32(out, 2);
  le32(out, static_cast<uint32_t>(12 + 8 + j.size() + (b.empty() ? 0 : 8 + b.size())));
  le32(out, static_cast<uint32_t>(j.size()));
  out += "JSON";
  out += j;
  if (!b.empty()) {
    le32(out, static_cast<uint32_t>(b.size()));
    out.append("BIN\0", 4);
    out += b;
  }
  return out;
}

std::string base64(const std::string& bytes) {
  static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = uint32_t(uint8_t(bytes[i])) << 16 | uint32_t(uint8_t(bytes[i + 1])) << 8 |
                       uint8_t(bytes[i + 2]);
    for (int k = 3; k >= 0; --k) out.push_back(abc[v >> (6 * k) & 63]);
  }
  if (i < bytes.size()) {
    uint32_t v = uint32_t(uint8_t(bytes[i])) << 16;
    if (i + 1 < bytes.size()) v |= uint32_t(uint8_t(bytes[i + 1])) << 8;
    out.push_back(abc[v >> 18 & 63]);
    out.push_back(abc[v >> 12 & 63]);
    out.push_back(i + 1 < bytes.size() ? abc[v >> 6 & 63] : '=');
    out.push_back('=');
  }
  return out;
}

}  // namespace lsvdag::testing
