// PLY files, ASCII and binary little-endian: the header parsed and the whole
// body walked before Draco decodes them (mesh_formats.h).
#include <charconv>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "core/text.h"
#include "io/mesh/mesh_formats.h"
#include "io/mesh/mesh_text.h"

namespace lsvdag::detail {
namespace {

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

bool plyTypeFromName(std::string_view n, PlyType& t) {
  static const std::pair<const char*, PlyType> kNames[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},    {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16},  {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},    {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const auto& [name, type] : kNames) {
    if (n == name) {
      t = type;
      return true;
    }
  }
  return false;
}

size_t plyTypeSize(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 1;
}

bool plyIsInteger(PlyType t) { return t != PlyType::kFloat32 && t != PlyType::kFloat64; }

bool plyIntegerFits(PlyType t, int64_t v) {
  switch (t) {
    case PlyType::kInt8:
      return v >= INT8_MIN && v <= INT8_MAX;
    case PlyType::kUint8:
      return v >= 0 && v <= UINT8_MAX;
    case PlyType::kInt16:
      return v >= INT16_MIN && v <= INT16_MAX;
    case PlyType::kUint16:
      return v >= 0 && v <= UINT16_MAX;
    case PlyType::kInt32:
      return v >= INT32_MIN && v <= INT32_MAX;
    case PlyType::kUint32:
      return v >= 0 && v <= int64_t{UINT32_MAX};
    default:
      return true;
  }
}

struct PlyProperty {
  std::string name;
  bool list = false;
  PlyType countType = PlyType::kUint8;
  PlyType type = PlyType::kFloat32;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

// Reads the body one value at a time, ASCII or binary little-endian.
class PlyBodyReader {
 public:
  PlyBodyReader(const char* data, size_t size, size_t start, bool ascii)
      : data_(data), size_(size), pos_(start), ascii_(ascii) {}

  size_t remaining() const { return size_ - pos_; }

  /// false at the end of the data or on a token that is not a number of `type`.
  bool read(PlyType type, double& out, std::string& error) {
    if (ascii_) {
      while (pos_ < size_ && (isMeshSpace(data_[pos_]) || data_[pos_] == '\n')) ++pos_;
      const size_t start = pos_;
      while (pos_ < size_ && !isMeshSpace(data_[pos_]) && data_[pos_] != '\n') ++pos_;
      if (pos_ == start) {
        error = "the file ends early";
        return false;
      }
      std::string_view tok(&data_[start], pos_ - start);
      if (plyIsInteger(type)) {
        int64_t v = 0;
        const char* b = tok.data();
        if (*b == '+') ++b;
        const auto r = std::from_chars(b, tok.data() + tok.size(), v);
        if (r.ptr != tok.data() + tok.size() || r.ec != std::errc()) {
          error = "cannot parse " + detail::quoted(tok) + " as an integer";
          return false;
        }
        if (!plyIntegerFits(type, v)) {
          error = detail::quoted(tok) + " is out of range for its type";
          return false;
        }
        out = static_cast<double>(v);
      } else {
        if (!parseMeshNumber(tok, out)) {
          error = "cannot parse " + detail::quoted(tok) + " as a number";
          return false;
        }
      }
      return true;
    }
    const size_t n = plyTypeSize(type);
    if (remaining() < n) {
      error = "the file ends early";
      return false;
    }
    unsigned char b[8];
    std::memcpy(b, &data_[pos_], n);
    pos_ += n;
    uint64_t u = 0;
    for (size_t i = 0; i < n; ++i) u |= uint64_t{b[i]} << (8 * i);
    switch (type) {
      case PlyType::kInt8:
        out = static_cast<int8_t>(u);
        break;
      case PlyType::kUint8:
        out = static_cast<double>(u);
        break;
      case PlyType::kInt16:
        out = static_cast<int16_t>(u);
        break;
      case PlyType::kUint16:
        out = static_cast<double>(u);
        break;
      case PlyType::kInt32:
        out = static_cast<int32_t>(u);
        break;
      case PlyType::kUint32:
        out = static_cast<double>(u);
        break;
      case PlyType::kFloat32: {
        float f;
        const uint32_t u32 = static_cast<uint32_t>(u);
        std::memcpy(&f, &u32, 4);
        out = f;
        break;
      }
      case PlyType::kFloat64:
        std::memcpy(&out, &u, 8);
        break;
    }
    return true;
  }

 private:
  const char* data_;
  size_t size_;
  size_t pos_;
  bool ascii_;
};

}  // namespace

Result<MeshCounts> scanPly(const char* data, size_t size, const std::string& name) {
  // Header: lines up to "end_header".
  size_t pos = 0;
  uint64_t lineNo = 0;
  bool ascii = false, sawFormat = false, sawEnd = false;
  std::vector<PlyElement> elements;
  while (pos < size && !sawEnd) {
    ++lineNo;
    size_t end = pos;
    while (end < size && data[end] != '\n') ++end;
    if (end == size) break;  // no newline after the last header line
    std::string_view line(&data[pos], end - pos);
    pos = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::string where = name + ":" + std::to_string(lineNo) + ": ";
    std::vector<std::string_view> tok;
    for (size_t k = 0; k < line.size();) {
      while (k < line.size() && isMeshSpace(line[k])) ++k;
      const size_t s = k;
      while (k < line.size() && !isMeshSpace(line[k])) ++k;
      if (k > s) tok.push_back(line.substr(s, k - s));
    }
    if (lineNo == 1) {
      if (tok.size() != 1 || tok[0] != "ply")
        return invalidInput(name + ": not a PLY file (no 'ply' magic)");
      continue;
    }
    if (tok.empty() || tok[0] == "comment" || tok[0] == "obj_info") continue;
    if (tok[0] == "format") {
      if (tok.size() < 2) return invalidInput(where + "incomplete format line");
      // Draco takes another of two format lines than this scan would: it read
      // ASCII data as binary past its buffer (SIGBUS, found by fuzzing).
      if (sawFormat) return invalidInput(where + "a second format line");
      if (tok[1] == "ascii") {
        ascii = true;
      } else if (tok[1] == "binary_little_endian") {
        ascii = false;
      } else if (tok[1] == "binary_big_endian") {
        return invalidInput(where +
                            "big-endian PLY is not supported (ascii and binary_little_endian are)");
      } else {
        return invalidInput(where + "unknown format " + detail::quoted(tok[1]));
      }
      sawFormat = true;
    } else if (tok[0] == "element") {
      PlyElement e;
      if (tok.size() != 3) return invalidInput(where + "an element line needs a name and a count");
      e.name = std::string(tok[1]);
      const auto r = std::from_chars(tok[2].data(), tok[2].data() + tok[2].size(), e.count);
      if (r.ptr != tok[2].data() + tok[2].size() || r.ec != std::errc()) {
        return invalidInput(where + "cannot parse element count " + detail::quoted(tok[2]));
      }
      for (const PlyElement& seen : elements) {
        if (seen.name == e.name) {
          return invalidInput(where + "a second element " + detail::quoted(e.name));
        }
      }
      elements.push_back(std::move(e));
    } else if (tok[0] == "property") {
      if (elements.empty()) return invalidInput(where + "a property before any element");
      PlyProperty p;
      bool ok;
      if (tok.size() == 5 && tok[1] == "list") {
        p.list = true;
        ok = plyTypeFromName(tok[2], p.countType) && plyTypeFromName(tok[3], p.type) &&
             plyIsInteger(p.countType);
        p.name = std::string(tok[4]);
      } else {
        ok = tok.size() == 3 && plyTypeFromName(tok[1], p.type);
        if (tok.size() == 3) p.name = std::string(tok[2]);
      }
      if (!ok) return invalidInput(where + "malformed property line " + detail::quoted(line));
      elements.back().properties.push_back(std::move(p));
    } else if (tok[0] == "end_header") {
      sawEnd = true;
    } else {
      return invalidInput(where + "unknown header keyword " + detail::quoted(tok[0]));
    }
  }
  if (!sawEnd) return invalidInput(name + ": the PLY header has no end_header line");
  if (!sawFormat) return invalidInput(name + ": the PLY header has no format line");

  const PlyElement* vertexElement = nullptr;
  const PlyElement* faceElement = nullptr;
  for (const PlyElement& e : elements) {
    if (e.name == "vertex") vertexElement = &e;  // each name once (the header)
    if (e.name == "face") faceElement = &e;
  }
  if (!vertexElement) return invalidInput(name + ": no vertex element");
  if (!faceElement) return invalidInput(name + ": no face element");
  int xyz[3] = {-1, -1, -1};
  for (size_t i = 0; i < vertexElement->properties.size(); ++i) {
    const PlyProperty& p = vertexElement->properties[i];
    for (int k = 0; k < 3; ++k) {
      if (p.name == std::string(1, static_cast<char>('x' + k)) && !p.list && xyz[k] < 0) {
        xyz[k] = static_cast<int>(i);
      }
    }
  }
  if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0)
    return invalidInput(name + ": vertex element lacks x, y or z");
  int indexProperty = -1;
  for (size_t i = 0; i < faceElement->properties.size(); ++i) {
    const PlyProperty& p = faceElement->properties[i];
    if ((p.name == "vertex_indices" || p.name == "vertex_index") && p.list) {
      indexProperty = static_cast<int>(i);
      break;
    }
  }
  if (indexProperty < 0) return invalidInput(name + ": face element lacks a vertex_indices list");
  if (!plyIsInteger(faceElement->properties[static_cast<size_t>(indexProperty)].type)) {
    return invalidInput(name + ": face vertex_indices must be integers");
  }

  // Body: every element in order, every value read and checked.
  PlyBodyReader body(data, size, pos, ascii);
  MeshCounts counts;
  counts.vertices = vertexElement->count;
  std::string error;
  for (const PlyElement& e : elements) {
    if (e.properties.empty()) continue;
    // Every entry takes at least one byte: a bound before walking.
    if (e.count > body.remaining()) {
      return invalidInput(name + ": the header announces " + std::to_string(e.count) + " " +
                          e.name + " entries but the file is too short to hold them");
    }
    const bool isVertex = &e == vertexElement, isFace = &e == faceElement;
    for (uint64_t n = 0; n < e.count; ++n) {
      double xyzValue[3] = {0, 0, 0};
      for (size_t pi = 0; pi < e.properties.size(); ++pi) {
        const PlyProperty& p = e.properties[pi];
        auto where = [&] {
          return name + ": " + e.name + " " + std::to_string(n) + ", property " + p.name + ": ";
        };
        double v;
        uint64_t items = 1;
        if (p.list) {
          if (!body.read(p.countType, v, error)) return invalidInput(where() + error);
          if (v < 0) return invalidInput(where() + "negative list length " + formatNumber(v));
          items = static_cast<uint64_t>(v);
          if (items > body.remaining()) return invalidInput(where() + "the file ends early");
          if (isFace && static_cast<int>(pi) == indexProperty) {
            if (items < 3) {
              return invalidInput(where() + "a face needs at least 3 corners, found " +
                                  std::to_string(items));
            }
            counts.triangles += items - 2;
          }
        }
        for (uint64_t k = 0; k < items; ++k) {
          if (!body.read(p.type, v, error)) return invalidInput(where() + error);
          if (isFace && static_cast<int>(pi) == indexProperty &&
              (v < 0 || v >= static_cast<double>(counts.vertices))) {
            return invalidInput(name + ": face " + std::to_string(n) + " corner " +
                                std::to_string(k) + " references vertex " + formatNumber(v) +
                                " but the file has " + std::to_string(counts.vertices) +
                                " vertices");
          }
          if (isVertex) {
            for (int c = 0; c < 3; ++c) {
              if (static_cast<int>(pi) == xyz[c]) xyzValue[c] = v;
            }
          }
        }
      }
      if (isVertex) {
        for (int c = 0; c < 3; ++c) {
          if (!fitsFloat(xyzValue[c])) {
            return invalidInput(name + ": vertex " + std::to_string(n) +
                                " has a non-finite coordinate (" + formatNumber(xyzValue[0]) +
                                ", " + formatNumber(xyzValue[1]) + ", " +
                                formatNumber(xyzValue[2]) + ")");
          }
        }
      }
    }
  }
  if (counts.triangles == 0) return invalidInput(name + ": no faces");
  if (counts.vertices > std::numeric_limits<int32_t>::max() ||
      counts.triangles > std::numeric_limits<int32_t>::max() / 3) {
    return outOfRange(name + ": more vertices or faces than the mesh reader supports");
  }
  return counts;
}

}  // namespace lsvdag::detail
