// glTF 2.0 files checked and sanitized without Draco (gltf.h): the .glb
// container, the JSON, the scene's node hierarchy, its triangle primitives,
// their accessors and every index value.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/text.h"
#include "io/mesh/gltf.h"
#include "io/mesh/json.h"

namespace lsvdag::detail {
namespace {

constexpr uint32_t kGlbMagic = 0x46546C67;   // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr uint32_t kChunkBin = 0x004E4942;   // "BIN\0"

constexpr int kModePoints = 0, kModeTriangles = 4, kModeTriangleFan = 6;
constexpr int64_t kUnsignedByte = 5121, kUnsignedShort = 5123, kUnsignedInt = 5125, kFloat = 5126;
constexpr int64_t kMaxCount = INT32_MAX;  // Draco counts in int
constexpr uint64_t kMaxNodeVisits = uint64_t(1) << 20;
constexpr int kMaxNodeDepth = 512;
constexpr const char* kDracoExtension = "KHR_draco_mesh_compression";

// Extensions Draco's decoder accepts as required; only the first touches geometry.
constexpr const char* kAllowedRequired[] = {kDracoExtension, "KHR_materials_unlit",
                                            "KHR_texture_transform"};

std::string index(const char* array, uint64_t i) {
  return std::string(array) + "[" + std::to_string(i) + "]";
}

std::string numberText(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// A checked buffer view.
struct View {
  uint64_t buffer = 0;
  uint64_t offset = 0;  // in its buffer
  uint64_t length = 0;
  uint64_t stride = 0;  // 0: tightly packed
  ByteSpan bytes;       // its bytes
};

// What one glTF mesh becomes in the copy.
struct PlannedMesh {
  int64_t out = -1;  // index in the copy; -1: no triangles
  uint64_t primitives = 0, triangles = 0, vertices = 0;
};

class Planner {
 public:
  Planner(const Json& root, ByteSpan bin, bool glb, const std::string& name,
          const GltfUriLoader& load)
      : root_(root), bin_(bin), glb_(glb), name_(name), load_(load) {}

  Result<GltfPlan> run() {
    LSVDAG_RETURN_IF_ERROR(checkAsset());
    LSVDAG_ASSIGN_OR_RETURN(buffers_, array(root_, "buffers"));
    LSVDAG_ASSIGN_OR_RETURN(views_, array(root_, "bufferViews"));
    LSVDAG_ASSIGN_OR_RETURN(accessors_, array(root_, "accessors"));
    LSVDAG_ASSIGN_OR_RETURN(meshes_, array(root_, "meshes"));
    LSVDAG_ASSIGN_OR_RETURN(nodes_, array(root_, "nodes"));
    LSVDAG_ASSIGN_OR_RETURN(const Json* scenes, array(root_, "scenes"));
    resolved_.resize(size(buffers_));
    checkedViews_.resize(size(views_));
    meshPlans_.resize(size(meshes_));
    meshPlanned_.assign(size(meshes_), false);
    onPath_.assign(size(nodes_), false);

    if (size(scenes) == 0) {
      return invalidInput(name_ + ": no triangles: the file has no scene (\"scenes\" is " +
                          (scenes ? "empty" : "absent") + ")");
    }
    LSVDAG_ASSIGN_OR_RETURN(const int64_t sceneIndex,
                            optInt(root_, "scene", "scene", 0, int64_t(size(scenes)) - 1, 0));
    if (size(scenes) > 1) {
      plan_.notes.push_back("read the default scene, scenes[" + std::to_string(sceneIndex) +
                            "], of " + std::to_string(size(scenes)));
    }
    const Json& scene = scenes->items[size_t(sceneIndex)];
    const std::string where = index("scenes", uint64_t(sceneIndex));
    if (scene.kind != Json::Kind::kObject) return bad(where, "is not an object");
    LSVDAG_ASSIGN_OR_RETURN(const Json* roots, array(scene, "nodes", where));
    std::vector<uint64_t> rootsOut;
    for (size_t r = 0; r < size(roots); ++r) {
      LSVDAG_ASSIGN_OR_RETURN(
          const int64_t n, integer(&roots->items[r], where + ".nodes[" + std::to_string(r) + "]", 0,
                                   int64_t(size(nodes_)) - 1));
      LSVDAG_ASSIGN_OR_RETURN(const uint64_t out, visit(uint64_t(n), 1));
      rootsOut.push_back(out);
    }

    if (plan_.triangles == 0) return noTriangles();
    if (plan_.skippedPoints != 0) {
      plan_.notes.push_back("skipped " + std::to_string(plan_.skippedPoints) +
                            " primitives of points or lines");
    }
    if (plan_.skippedStrips != 0) {
      plan_.notes.push_back("skipped " + std::to_string(plan_.skippedStrips) +
                            " primitives of triangle strips or fans (the reader reads triangles)");
    }
    writeGlb(rootsOut);
    return std::move(plan_);
  }

 private:
  // ---- messages
  Status bad(const std::string& where, const std::string& what) const {
    return invalidInput(name_ + ": " + where + " " + what);
  }
  Status noTriangles() const {
    std::string text = name_ + ": no triangles: ";
    if (plan_.skippedPoints == 0 && plan_.skippedStrips == 0) {
      return invalidInput(text + "the default scene places no mesh with triangles");
    }
    text += std::to_string(plan_.skippedPoints) + " primitives of points/lines";
    if (plan_.skippedStrips != 0) {
      text += ", " + std::to_string(plan_.skippedStrips) +
              " of triangle strips/fans (not read: the reader reads triangles)";
    }
    return invalidInput(text);
  }

  // ---- typed access
  static size_t size(const Json* a) { return a ? a->items.size() : 0; }

  Result<const Json*> array(const Json& obj, const char* key, const std::string& where = "") const {
    const Json* v = obj.get(key);
    if (v == nullptr) return static_cast<const Json*>(nullptr);
    if (v->kind != Json::Kind::kArray) {
      return bad(where.empty() ? std::string(key) : where + "." + key, "is not an array");
    }
    return v;
  }

  Result<int64_t> integer(const Json* v, const std::string& where, int64_t lo, int64_t hi) const {
    if (v->kind != Json::Kind::kNumber || !(v->number >= double(lo) && v->number <= double(hi)) ||
        v->number != std::floor(v->number)) {
      const std::string range = hi < lo ? "(there are none)"
                                : lo == hi
                                    ? std::to_string(lo)
                                    : "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
      const std::string got =
          v->kind == Json::Kind::kNumber ? formatNumber(v->number) : std::string("not a number");
      return bad(where, "is " + got + "; expected an integer " + range);
    }
    return int64_t(v->number);
  }

  Result<int64_t> optInt(const Json& obj, const char* key, const std::string& where, int64_t lo,
                         int64_t hi, int64_t dflt) const {
    const Json* v = obj.get(key);
    if (v == nullptr) return dflt;
    return integer(v, where, lo, hi);
  }

  Result<int64_t> reqInt(const Json& obj, const char* key, const std::string& where, int64_t lo,
                         int64_t hi) const {
    const Json* v = obj.get(key);
    if (v == nullptr) return bad(where, "is missing");
    return integer(v, where, lo, hi);
  }

  Result<const Json*> element(const Json* arr, const char* name, int64_t i) const {
    const Json& e = arr->items[size_t(i)];
    if (e.kind != Json::Kind::kObject) return bad(index(name, uint64_t(i)), "is not an object");
    return &e;
  }

  // ---- checks
  Status checkAsset() {
    if (root_.kind != Json::Kind::kObject) {
      return invalidInput(name_ + ": the JSON is not an object, so not glTF");
    }
    const Json* asset = root_.get("asset");
    const Json* version = asset ? asset->get("version") : nullptr;
    if (version == nullptr || version->kind != Json::Kind::kString) {
      return invalidInput(name_ + ": not glTF: no asset.version");
    }
    if (version->text.rfind("2.", 0) != 0) {
      return unsupportedFormat(name_ + ": glTF version " + quoted(version->text) +
                               "; the reader reads glTF 2.x");
    }
    LSVDAG_ASSIGN_OR_RETURN(const Json* required, array(root_, "extensionsRequired"));
    for (size_t i = 0; i < size(required); ++i) {
      const Json& e = required->items[i];
      if (e.kind != Json::Kind::kString) {
        return bad("extensionsRequired[" + std::to_string(i) + "]", "is not a string");
      }
      bool known = false;
      for (const char* a : kAllowedRequired) known = known || e.text == a;
      if (!known) {
        return unsupportedFormat(name_ + ": requires the extension " + quoted(e.text) +
                                 ", which the glTF reader does not support (it supports " +
                                 kDracoExtension + ")");
      }
    }
    return Status::ok();
  }

  // The bytes of buffer `i`, at least its byteLength.
  Result<ByteSpan> buffer(uint64_t i) {
    if (resolved_[i].first) return resolved_[i].second;
    const std::string where = index("buffers", i);
    LSVDAG_ASSIGN_OR_RETURN(const Json* b, element(buffers_, "buffers", int64_t(i)));
    LSVDAG_ASSIGN_OR_RETURN(const int64_t length,
                            reqInt(*b, "byteLength", where + ".byteLength", 1, INT64_MAX / 2));
    const Json* uri = b->get("uri");
    ByteSpan span;
    std::string what;
    if (uri == nullptr) {
      if (!glb_ || i != 0) return bad(where, "has no uri (only a .glb's first buffer may)");
      if (bin_.data == nullptr) return bad(where, "is the .glb's BIN chunk, but it has none");
      span = bin_;
      what = "the BIN chunk";
    } else {
      if (uri->kind != Json::Kind::kString) return bad(where + ".uri", "is not a string");
      const std::string& u = uri->text;
      if (u.rfind("data:", 0) == 0) {
        const size_t comma = u.find(',');
        if (comma == std::string::npos || comma < 7 || u.compare(comma - 7, 7, ";base64") != 0) {
          return bad(where + ".uri", "is a data URI that is not base64");
        }
        owned_.emplace_back();
        if (!decodeBase64(u.data() + comma + 1, u.size() - comma - 1, &owned_.back())) {
          return bad(where + ".uri", "is a data URI whose base64 does not decode");
        }
        span = ByteSpan{owned_.back().data(), owned_.back().size()};
        what = "its data URI";
      } else {
        if (!load_) return bad(where, "names the external file " + quoted(u) + ", not read here");
        LSVDAG_ASSIGN_OR_RETURN(span, load_(u));
        what = "the file " + quoted(u);
      }
    }
    if (span.size < uint64_t(length)) {
      return bad(where, "has a byteLength of " + std::to_string(length) + " but " + what +
                            " holds " + std::to_string(span.size) + " bytes");
    }
    resolved_[i] = {true, span};
    return span;
  }

  Result<View> view(int64_t i) {
    if (checkedViews_[size_t(i)].first) return checkedViews_[size_t(i)].second;
    const std::string where = index("bufferViews", uint64_t(i));
    LSVDAG_ASSIGN_OR_RETURN(const Json* v, element(views_, "bufferViews", i));
    View out;
    LSVDAG_ASSIGN_OR_RETURN(
        const int64_t b, reqInt(*v, "buffer", where + ".buffer", 0, int64_t(size(buffers_)) - 1));
    LSVDAG_ASSIGN_OR_RETURN(const ByteSpan bytes, buffer(uint64_t(b)));
    LSVDAG_ASSIGN_OR_RETURN(const int64_t off,
                            optInt(*v, "byteOffset", where + ".byteOffset", 0, INT64_MAX / 4, 0));
    LSVDAG_ASSIGN_OR_RETURN(const int64_t len,
                            reqInt(*v, "byteLength", where + ".byteLength", 1, INT64_MAX / 4));
    LSVDAG_ASSIGN_OR_RETURN(const int64_t stride,
                            optInt(*v, "byteStride", where + ".byteStride", 4, 252, 0));
    const auto declared =
        static_cast<int64_t>(buffers_->items[size_t(b)].get("byteLength")->number);
    if (off + len > declared) {
      return bad(where, "covers bytes [" + std::to_string(off) + ", " + std::to_string(off + len) +
                            ") of buffers[" + std::to_string(b) + "], which has " +
                            std::to_string(declared));
    }
    out.buffer = uint64_t(b);
    out.offset = uint64_t(off);
    out.length = uint64_t(len);
    out.stride = uint64_t(stride);
    out.bytes = ByteSpan{bytes.data + off, size_t(len)};
    checkedViews_[size_t(i)] = {true, out};
    return out;
  }

  // The copy's buffer view for `i`, its bytes appended to the binary chunk.
  Result<uint64_t> copyView(int64_t i) {
    const auto it = viewsOut_.find(i);
    if (it != viewsOut_.end()) return it->second;
    LSVDAG_ASSIGN_OR_RETURN(const View v, view(i));
    while (bin_out_.size() % 8 != 0) bin_out_.push_back(0);
    const size_t at = bin_out_.size();
    bin_out_.insert(bin_out_.end(), v.bytes.data, v.bytes.data + v.bytes.size);
    std::string json = "{\"buffer\":0,\"byteOffset\":" + std::to_string(at) +
                       ",\"byteLength\":" + std::to_string(v.length);
    if (v.stride != 0) json += ",\"byteStride\":" + std::to_string(v.stride);
    viewJson_.push_back(json + "}");
    viewOffsets_.push_back(at);
    const uint64_t out = viewJson_.size() - 1;
    viewsOut_[i] = out;
    return out;
  }

  // Accessor `i` as the POSITION (positions) or the indices of a triangle
  // primitive; `draco`: of a compressed one (no data of its own). Returns its
  // index in the copy; `count` its count. Index values are checked against
  // `vertices` (positions: unused).
  Result<uint64_t> accessor(int64_t i, bool positions, bool draco, uint64_t vertices,
                            uint64_t* count, const std::string& use) {
    const std::string where = index("accessors", uint64_t(i));
    LSVDAG_ASSIGN_OR_RETURN(const Json* a, element(accessors_, "accessors", i));
    if (a->get("sparse") != nullptr) {
      return unsupportedFormat(name_ + ": " + where + " (" + use +
                               ") is sparse; the glTF reader does not read sparse accessors");
    }
    LSVDAG_ASSIGN_OR_RETURN(const int64_t type,
                            reqInt(*a, "componentType", where + ".componentType", 0, INT32_MAX));
    const Json* shape = a->get("type");
    if (shape == nullptr || shape->kind != Json::Kind::kString) {
      return bad(where + ".type", "is missing or not a string");
    }
    LSVDAG_ASSIGN_OR_RETURN(const int64_t n, reqInt(*a, "count", where + ".count", 1, kMaxCount));
    const Json* norm = a->get("normalized");
    if (positions) {
      if (type != kFloat || shape->text != "VEC3" || (norm && norm->boolean)) {
        return unsupportedFormat(name_ + ": " + where + " (" + use + ") holds " +
                                 quoted(shape->text) + " of component type " +
                                 std::to_string(type) +
                                 "; the glTF reader reads positions as VEC3 of floats (5126)");
      }
    } else {
      if (shape->text != "SCALAR" ||
          (type != kUnsignedByte && type != kUnsignedShort && type != kUnsignedInt)) {
        return bad(where, "(" + use + ") holds " + quoted(shape->text) + " of component type " +
                              std::to_string(type) + "; indices are SCALAR of 5121, 5123 or 5125");
      }
      if (n % 3 != 0) {
        return bad(where, "(" + use + ") holds " + std::to_string(n) +
                              " indices, not a whole number of triangles");
      }
    }
    *count = uint64_t(n);
    const uint64_t component = type == kUnsignedByte ? 1 : type == kUnsignedShort ? 2 : 4;
    const uint64_t elem = positions ? 12 : component;
    std::string json = "{";
    if (!draco) {
      LSVDAG_ASSIGN_OR_RETURN(const int64_t vi, reqInt(*a, "bufferView", where + ".bufferView", 0,
                                                       int64_t(size(views_)) - 1));
      LSVDAG_ASSIGN_OR_RETURN(const View v, view(vi));
      LSVDAG_ASSIGN_OR_RETURN(const int64_t off,
                              optInt(*a, "byteOffset", where + ".byteOffset", 0, INT64_MAX / 4, 0));
      const uint64_t stride = v.stride != 0 ? v.stride : elem;
      if (v.stride != 0 && v.stride < elem) {
        return bad(where, "has elements of " + std::to_string(elem) + " bytes in bufferViews[" +
                              std::to_string(vi) + "] of stride " + std::to_string(v.stride));
      }
      const uint64_t end = uint64_t(off) + stride * (uint64_t(n) - 1) + elem;
      if (end > v.length) {
        return bad(where, "(" + use + ") reads bytes up to " + std::to_string(end) +
                              " of bufferViews[" + std::to_string(vi) + "], which has " +
                              std::to_string(v.length));
      }
      if (!positions) {
        for (uint64_t k = 0; k < uint64_t(n); ++k) {
          const unsigned char* p =
              reinterpret_cast<const unsigned char*>(v.bytes.data) + off + k * stride;
          const uint64_t value = component == 1   ? p[0]
                                 : component == 2 ? uint64_t(p[0]) | uint64_t(p[1]) << 8
                                                  : uint64_t(loadLe32(p));
          if (value >= vertices) {
            return bad(where, "(" + use + ") index " + std::to_string(k) + " is " +
                                  std::to_string(value) + " but the primitive has " +
                                  std::to_string(vertices) + " vertices");
          }
        }
      }
      LSVDAG_ASSIGN_OR_RETURN(const uint64_t vo, copyView(vi));
      json +=
          "\"bufferView\":" + std::to_string(vo) + ",\"byteOffset\":" + std::to_string(off) + ",";
    }
    json += "\"componentType\":" + std::to_string(type) + ",\"count\":" + std::to_string(n) +
            ",\"type\":\"" + (positions ? "VEC3" : "SCALAR") + "\"}";
    accessorJson_.push_back(json);
    return uint64_t(accessorJson_.size() - 1);
  }

  static uint32_t loadLe32(const unsigned char* p) {
    return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
  }

  // One triangle primitive into the copy.
  Status primitive(const Json& prim, const std::string& where, PlannedMesh* mesh,
                   std::string* json) {
    const Json* attributes = prim.get("attributes");
    if (attributes == nullptr || attributes->kind != Json::Kind::kObject) {
      return bad(where + ".attributes", "is missing or not an object");
    }
    const Json* pos = attributes->get("POSITION");
    if (pos == nullptr) return bad(where, "has no POSITION attribute");
    LSVDAG_ASSIGN_OR_RETURN(const int64_t posIndex, integer(pos, where + ".attributes.POSITION", 0,
                                                            int64_t(size(accessors_)) - 1));
    const Json* exts = prim.get("extensions");
    const Json* draco =
        exts && exts->kind == Json::Kind::kObject ? exts->get(kDracoExtension) : nullptr;
    if (draco != nullptr && draco->kind != Json::Kind::kObject) {
      return bad(where + ".extensions." + kDracoExtension, "is not an object");
    }
    const bool compressed = draco != nullptr;
    uint64_t vertices = 0;
    LSVDAG_ASSIGN_OR_RETURN(const uint64_t posOut, accessor(posIndex, true, compressed, 0,
                                                            &vertices, where + "'s POSITION"));
    const Json* indices = prim.get("indices");
    uint64_t indexCount = 0;
    int64_t indicesOut = -1;
    if (indices != nullptr) {
      LSVDAG_ASSIGN_OR_RETURN(
          const int64_t ii, integer(indices, where + ".indices", 0, int64_t(size(accessors_)) - 1));
      LSVDAG_ASSIGN_OR_RETURN(const uint64_t io, accessor(ii, false, compressed, vertices,
                                                          &indexCount, where + "'s indices"));
      indicesOut = int64_t(io);
    } else if (compressed) {
      return bad(where, "is Draco-compressed without indices");
    } else if (vertices % 3 != 0) {
      return bad(where, "has no indices and " + std::to_string(vertices) +
                            " vertices, not a whole number of triangles");
    }
    *json = "{\"attributes\":{\"POSITION\":" + std::to_string(posOut) + "}";
    if (indicesOut >= 0) *json += ",\"indices\":" + std::to_string(indicesOut);
    *json += ",\"mode\":4";
    if (compressed) {
      const std::string dw = where + ".extensions." + kDracoExtension;
      LSVDAG_ASSIGN_OR_RETURN(const int64_t vi, reqInt(*draco, "bufferView", dw + ".bufferView", 0,
                                                       int64_t(size(views_)) - 1));
      const Json* da = draco->get("attributes");
      const Json* dp = da && da->kind == Json::Kind::kObject ? da->get("POSITION") : nullptr;
      if (dp == nullptr) return bad(dw + ".attributes", "has no POSITION");
      LSVDAG_ASSIGN_OR_RETURN(const int64_t id,
                              integer(dp, dw + ".attributes.POSITION", 0, INT32_MAX));
      LSVDAG_ASSIGN_OR_RETURN(const uint64_t vo, copyView(vi));
      *json += ",\"extensions\":{\"" + std::string(kDracoExtension) +
               "\":{\"bufferView\":" + std::to_string(vo) +
               ",\"attributes\":{\"POSITION\":" + std::to_string(id) + "}}}";
      GltfDracoPrimitive d;
      d.where = where;
      d.offset = size_t(vo);  // the view's index until writeGlb() sets the offset
      d.size = size_t(checkedViews_[size_t(vi)].second.length);
      d.positionId = uint32_t(id);
      d.vertices = vertices;
      d.indexCount = indexCount;
      plan_.draco.push_back(d);
      usesDraco_ = true;
    }
    *json += "}";
    mesh->primitives += 1;
    mesh->vertices += vertices;
    mesh->triangles += (indicesOut >= 0 ? indexCount : vertices) / 3;
    return Status::ok();
  }

  // glTF mesh `m` into the copy, once.
  Result<PlannedMesh> mesh(int64_t m) {
    if (meshPlanned_[size_t(m)]) return meshPlans_[size_t(m)];
    const std::string where = index("meshes", uint64_t(m));
    LSVDAG_ASSIGN_OR_RETURN(const Json* mj, element(meshes_, "meshes", m));
    LSVDAG_ASSIGN_OR_RETURN(const Json* prims, array(*mj, "primitives", where));
    PlannedMesh out;
    std::string json;
    for (size_t p = 0; p < size(prims); ++p) {
      const std::string pw = where + ".primitives[" + std::to_string(p) + "]";
      const Json& prim = prims->items[p];
      if (prim.kind != Json::Kind::kObject) return bad(pw, "is not an object");
      LSVDAG_ASSIGN_OR_RETURN(const int64_t mode, optInt(prim, "mode", pw + ".mode", kModePoints,
                                                         kModeTriangleFan, kModeTriangles));
      if (mode != kModeTriangles) {
        (mode < kModeTriangles ? plan_.skippedPoints : plan_.skippedStrips) += 1;
        continue;
      }
      std::string pj;
      LSVDAG_RETURN_IF_ERROR(primitive(prim, pw, &out, &pj));
      json += (json.empty() ? "" : ",") + pj;
    }
    if (out.primitives != 0) {
      meshJson_.push_back("{\"primitives\":[" + json + "]}");
      out.out = int64_t(meshJson_.size() - 1);
      plan_.meshes += 1;
      plan_.primitives += out.primitives;
    }
    meshPlanned_[size_t(m)] = true;
    meshPlans_[size_t(m)] = out;
    return out;
  }

  // `count` finite numbers of node member `key`, as JSON text.
  Result<std::string> numbers(const Json& node, const char* key, size_t count,
                              const std::string& where) const {
    const Json* v = node.get(key);
    const std::string w = where + "." + key;
    if (v->kind != Json::Kind::kArray || v->items.size() != count) {
      return bad(w, "is not an array of " + std::to_string(count) + " numbers");
    }
    std::string text = "[";
    for (size_t k = 0; k < count; ++k) {
      const Json& x = v->items[k];
      if (x.kind != Json::Kind::kNumber || !std::isfinite(x.number)) {
        return bad(w + "[" + std::to_string(k) + "]", "is not a finite number");
      }
      text += (k ? "," : "") + numberText(x.number);
    }
    return text + "]";
  }

  // Node `n` and its subtree into the copy, as a tree: a node reached twice
  // is copied twice. Returns its index in the copy.
  Result<uint64_t> visit(uint64_t n, int depth) {
    const std::string where = index("nodes", n);
    if (onPath_[n]) return bad(where, "is its own descendant (a cycle in the node hierarchy)");
    if (depth > kMaxNodeDepth) {
      return outOfRange(name_ + ": the node hierarchy is deeper than " +
                        std::to_string(kMaxNodeDepth) + " levels at " + where);
    }
    if (++visits_ > kMaxNodeVisits) {
      return outOfRange(name_ +
                        ": the scene's node hierarchy, expanded into a tree, has more than " +
                        std::to_string(kMaxNodeVisits) + " nodes");
    }
    LSVDAG_ASSIGN_OR_RETURN(const Json* node, element(nodes_, "nodes", int64_t(n)));
    const uint64_t out = nodeJson_.size();
    nodeJson_.emplace_back();
    std::string json = "{";
    if (node->get("matrix") != nullptr) {
      LSVDAG_ASSIGN_OR_RETURN(const std::string m, numbers(*node, "matrix", 16, where));
      json += "\"matrix\":" + m;
    } else {
      const std::pair<const char*, size_t> trs[] = {
          {"translation", 3}, {"rotation", 4}, {"scale", 3}};
      for (const auto& [key, count] : trs) {
        if (node->get(key) == nullptr) continue;
        LSVDAG_ASSIGN_OR_RETURN(const std::string v, numbers(*node, key, count, where));
        json += (json.size() > 1 ? ",\"" : "\"") + std::string(key) + "\":" + v;
      }
    }
    if (node->get("mesh") != nullptr) {
      LSVDAG_ASSIGN_OR_RETURN(
          const int64_t m, reqInt(*node, "mesh", where + ".mesh", 0, int64_t(size(meshes_)) - 1));
      LSVDAG_ASSIGN_OR_RETURN(const PlannedMesh pm, mesh(m));
      if (pm.out >= 0) {
        json += (json.size() > 1 ? ",\"mesh\":" : "\"mesh\":") + std::to_string(pm.out);
        plan_.instances += 1;
        plan_.placedPrimitives += pm.primitives;
        plan_.triangles += pm.triangles;
        plan_.vertices += pm.vertices;
        if (plan_.vertices >= UINT32_MAX || plan_.triangles >= UINT32_MAX) {
          return outOfRange(name_ +
                            ": the scene places more vertices or triangles than the mesh "
                            "reader supports (2^32 - 1)");
        }
      }
    }
    LSVDAG_ASSIGN_OR_RETURN(const Json* children, array(*node, "children", where));
    if (size(children) != 0) {
      onPath_[n] = true;
      std::string kids;
      for (size_t c = 0; c < size(children); ++c) {
        LSVDAG_ASSIGN_OR_RETURN(
            const int64_t child,
            integer(&children->items[c], where + ".children[" + std::to_string(c) + "]", 0,
                    int64_t(size(nodes_)) - 1));
        LSVDAG_ASSIGN_OR_RETURN(const uint64_t co, visit(uint64_t(child), depth + 1));
        kids += (c ? "," : "") + std::to_string(co);
      }
      onPath_[n] = false;
      json += (json.size() > 1 ? ",\"children\":[" : "\"children\":[") + kids + "]";
    }
    nodeJson_[out] = json + "}";
    return out;
  }

  static void appendLe32(std::vector<char>* out, uint32_t v) {
    for (int k = 0; k < 4; ++k) out->push_back(char(v >> (8 * k) & 0xFF));
  }

  static std::string list(const std::vector<std::string>& items) {
    std::string s = "[";
    for (size_t i = 0; i < items.size(); ++i) s += (i ? "," : "") + items[i];
    return s + "]";
  }

  void writeGlb(const std::vector<uint64_t>& roots) {
    std::string json =
        "{\"asset\":{\"version\":\"2.0\",\"generator\":\"liblsvdag sanitized copy\"}";
    if (usesDraco_) {
      json += ",\"extensionsUsed\":[\"" + std::string(kDracoExtension) +
              "\"],\"extensionsRequired\":[\"" + kDracoExtension + "\"]";
    }
    std::string rootList;
    for (size_t i = 0; i < roots.size(); ++i) rootList += (i ? "," : "") + std::to_string(roots[i]);
    json += ",\"scene\":0,\"scenes\":[{\"nodes\":[" + rootList + "]}]";
    json += ",\"nodes\":" + list(nodeJson_) + ",\"meshes\":" + list(meshJson_);
    json += ",\"accessors\":" + list(accessorJson_) + ",\"bufferViews\":" + list(viewJson_);
    json += ",\"buffers\":[{\"byteLength\":" + std::to_string(bin_out_.size()) + "}]}";
    while (json.size() % 4 != 0) json += ' ';
    while (bin_out_.size() % 4 != 0) bin_out_.push_back(0);
    std::vector<char>& glb = plan_.glb;
    const size_t total = 12 + 8 + json.size() + 8 + bin_out_.size();
    glb.reserve(total);
    appendLe32(&glb, kGlbMagic);
    appendLe32(&glb, 2);
    appendLe32(&glb, uint32_t(total));
    appendLe32(&glb, uint32_t(json.size()));
    appendLe32(&glb, kChunkJson);
    glb.insert(glb.end(), json.begin(), json.end());
    appendLe32(&glb, uint32_t(bin_out_.size()));
    appendLe32(&glb, kChunkBin);
    const size_t binStart = glb.size();
    glb.insert(glb.end(), bin_out_.begin(), bin_out_.end());
    for (GltfDracoPrimitive& d : plan_.draco) d.offset = binStart + viewOffsets_[d.offset];
  }

  const Json& root_;
  ByteSpan bin_;
  bool glb_;
  const std::string& name_;
  const GltfUriLoader& load_;
  const Json* buffers_ = nullptr;
  const Json* views_ = nullptr;
  const Json* accessors_ = nullptr;
  const Json* meshes_ = nullptr;
  const Json* nodes_ = nullptr;

  std::vector<std::pair<bool, ByteSpan>> resolved_;
  std::vector<std::vector<char>> owned_;  // decoded data URIs
  std::vector<std::pair<bool, View>> checkedViews_;
  std::vector<PlannedMesh> meshPlans_;
  std::vector<bool> meshPlanned_;
  std::vector<bool> onPath_;
  uint64_t visits_ = 0;
  bool usesDraco_ = false;

  std::map<int64_t, uint64_t> viewsOut_;
  std::vector<size_t> viewOffsets_;
  std::vector<char> bin_out_;
  std::vector<std::string> viewJson_, accessorJson_, meshJson_, nodeJson_;
  GltfPlan plan_;
};

// The JSON text and BIN chunk of a .glb, checked against its header.
Status splitGlb(const char* data, size_t size, const std::string& name, ByteSpan* json,
                ByteSpan* bin) {
  const auto* p = reinterpret_cast<const unsigned char*>(data);
  auto u32 = [&](size_t at) {
    return uint32_t(p[at]) | uint32_t(p[at + 1]) << 8 | uint32_t(p[at + 2]) << 16 |
           uint32_t(p[at + 3]) << 24;
  };
  if (size < 12) {
    return invalidInput(name + ": truncated .glb: " + std::to_string(size) +
                        " bytes, shorter than its 12-byte header");
  }
  if (u32(0) != kGlbMagic) return invalidInput(name + ": not a .glb file (no \"glTF\" magic)");
  if (u32(4) != 2) {
    return unsupportedFormat(name + ": .glb container version " + std::to_string(u32(4)) +
                             "; the reader reads version 2");
  }
  const uint64_t length = u32(8);
  if (length > size) {
    return invalidInput(name + ": truncated .glb: its header says " + std::to_string(length) +
                        " bytes, the file has " + std::to_string(size));
  }
  if (length < size) {
    return invalidInput(name + ": its .glb header says " + std::to_string(length) +
                        " bytes, but the file has " + std::to_string(size));
  }
  size_t at = 12;
  for (int chunk = 0; at < length; ++chunk) {
    if (length - at < 8) {
      return invalidInput(name + ": truncated .glb: a chunk header cut short at byte " +
                          std::to_string(at));
    }
    const uint64_t chunkLength = u32(at);
    const uint32_t type = u32(at + 4);
    if (chunkLength > length - at - 8) {
      return invalidInput(name + ": truncated .glb: chunk " + std::to_string(chunk) + " at byte " +
                          std::to_string(at) + " says " + std::to_string(chunkLength) + " bytes, " +
                          std::to_string(length - at - 8) + " follow");
    }
    const ByteSpan span{data + at + 8, size_t(chunkLength)};
    if (chunk == 0) {
      if (type != kChunkJson) return invalidInput(name + ": the .glb's first chunk is not JSON");
      *json = span;
    } else if (chunk == 1 && type == kChunkBin) {
      *bin = span;
    }  // other chunks are ignored, as the spec says
    at += 8 + size_t(chunkLength);
  }
  if (json->data == nullptr) return invalidInput(name + ": the .glb has no JSON chunk");
  return Status::ok();
}

}  // namespace

bool decodeBase64(const char* data, size_t size, std::vector<char>* out) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  while (size > 0 && data[size - 1] == '=') --size;
  if (size % 4 == 1) return false;
  out->clear();
  out->reserve(size / 4 * 3 + 2);
  uint32_t acc = 0;
  int bits = 0;
  for (size_t i = 0; i < size; ++i) {
    const int v = value(data[i]);
    if (v < 0) return false;
    acc = acc << 6 | uint32_t(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out->push_back(char(acc >> bits & 0xFF));
    }
  }
  return true;
}

Result<GltfPlan> planGltf(const char* data, size_t size, bool glb, const std::string& name,
                          const GltfUriLoader& load) {
  ByteSpan json{data, size}, bin;
  size_t offset = 0;
  if (glb) {
    LSVDAG_RETURN_IF_ERROR(splitGlb(data, size, name, &json, &bin));
    offset = size_t(json.data - data);
  } else if (size >= 4 && std::memcmp(data, "glTF", 4) == 0) {
    return invalidInput(name + ": a binary .glb file with the extension of a JSON .gltf");
  }
  Json root;
  LSVDAG_RETURN_IF_ERROR(parseJson(json.data, json.size, offset, name, &root));
  return Planner(root, bin, glb, name, load).run();
}

}  // namespace lsvdag::detail
