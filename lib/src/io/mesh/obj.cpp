// OBJ files: every line checked and named before Draco decodes them
// (mesh_formats.h).
#include <charconv>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "core/text.h"
#include "io/mesh/mesh_formats.h"
#include "io/mesh/mesh_text.h"

namespace lsvdag::detail {

Result<MeshCounts> scanObj(const char* data, size_t size, const std::string& name,
                           std::vector<char>* dracoText) {
  if (dracoText != nullptr) {
    dracoText->assign(data, data + size);
    // Lines end at '\n' alone here; Draco's parser also ends a line at '\r',
    // which would make it read lines this scan never checked ("f 1 1 1\r f 9
    // 9 9" as a second face, past the vertices: a write out of bounds inside
    // Draco). In its copy every other blank becomes a space.
    for (char& c : *dracoText) {
      if (c != '\n' && isMeshSpace(c)) c = ' ';
    }
  }
  // Rewrites for Draco go to the copy; the scan reads the original bytes.
  auto rewrite = [&](size_t at, char c) {
    if (dracoText != nullptr) (*dracoText)[at] = c;
  };
  MeshCounts counts;
  uint64_t texcoords = 0, normals = 0;
  // Positive indices may point forward (Draco allows it); they are checked
  // against the totals at the end. The largest such index of each kind:
  uint64_t forward[3] = {0, 0, 0};
  uint64_t forwardLine[3] = {0, 0, 0};
  const char* kinds[3] = {"vertex", "texture coordinate", "normal"};

  std::vector<std::string_view> tokens;
  size_t pos = 0;
  uint64_t lineNo = 0;
  while (pos < size) {
    ++lineNo;
    const size_t lineStart = pos;
    size_t lineEnd = pos;
    while (lineEnd < size && data[lineEnd] != '\n') ++lineEnd;
    pos = lineEnd + 1;
    auto where = [&] { return name + ":" + std::to_string(lineNo) + ": "; };

    size_t i = lineStart;
    while (i < lineEnd && isMeshSpace(data[i])) ++i;
    if (i == lineEnd || data[i] == '#') continue;
    size_t kwEnd = i;
    while (kwEnd < lineEnd && !isMeshSpace(data[kwEnd]) && data[kwEnd] != '#') ++kwEnd;
    const std::string_view keyword(&data[i], kwEnd - i);
    const bool isVertex = keyword == "v", isFace = keyword == "f";
    const bool isTex = keyword == "vt", isNormal = keyword == "vn";
    if (!isVertex && !isFace) {
      // Draco sees a comment. Texture coordinates and normals are not used,
      // only counted, so that face indices to them can be checked.
      rewrite(i, '#');
      if (isTex) ++texcoords;
      if (isNormal) ++normals;
      continue;
    }
    // Blank a trailing comment so that Draco does not read it as corners.
    size_t dataEnd = kwEnd;
    while (dataEnd < lineEnd && data[dataEnd] != '#') ++dataEnd;
    for (size_t k = dataEnd; k < lineEnd; ++k) rewrite(k, ' ');
    // Draco recognises a vertex only as "v " (a space, not a tab).
    if (isVertex && kwEnd < lineEnd) rewrite(kwEnd, ' ');

    tokens.clear();
    for (size_t k = kwEnd; k < dataEnd;) {
      while (k < dataEnd && isMeshSpace(data[k])) ++k;
      const size_t start = k;
      while (k < dataEnd && !isMeshSpace(data[k])) ++k;
      if (k > start) tokens.emplace_back(&data[start], k - start);
    }

    if (isVertex) {
      ++counts.vertices;
      if (tokens.size() < 3) {
        return invalidInput(where() + "vertex " + std::to_string(counts.vertices) + " has " +
                            std::to_string(tokens.size()) + " coordinates, expected 3");
      }
      for (size_t c = 0; c < 3; ++c) {
        float value;
        const NumberParse p = parseCoordinate(tokens[c], value);
        if (p == NumberParse::kSyntax) {
          return invalidInput(where() + "vertex " + std::to_string(counts.vertices) +
                              ": cannot parse coordinate " + detail::quoted(tokens[c]));
        }
        if (p == NumberParse::kNonFinite) {
          return invalidInput(where() + "vertex " + std::to_string(counts.vertices) +
                              " has a non-finite coordinate " + detail::quoted(tokens[c]) +
                              " (NaN, infinite or beyond the float range)");
        }
      }
      continue;
    }

    // A face: 3 to 8 corners "v", "v/vt", "v/vt/vn" or "v//vn".
    if (tokens.size() < 3) {
      return invalidInput(where() + "a face needs at least 3 corners, found " +
                          std::to_string(tokens.size()));
    }
    if (tokens.size() > 8) {
      return invalidInput(where() + "a face with " + std::to_string(tokens.size()) +
                          " corners; faces of more than 8 corners are not supported");
    }
    const uint64_t have[3] = {counts.vertices, texcoords, normals};
    for (size_t c = 0; c < tokens.size(); ++c) {
      const std::string_view tok = tokens[c];
      auto cornerWhere = [&] {
        return where() + "face corner " + std::to_string(c + 1) + " " + detail::quoted(tok);
      };
      size_t field = 0, k = 0;
      while (true) {
        const size_t start = k;
        while (k < tok.size() && tok[k] != '/') ++k;
        const std::string_view f = tok.substr(start, k - start);
        if (field > 2)
          return invalidInput(cornerWhere() + ": more than three '/'-separated indices");
        if (f.empty()) {
          // Only the texture index may be left out ("v//vn").
          if (field != 1 || k == tok.size()) {
            return invalidInput(cornerWhere() + ": missing " + kinds[field] + " index");
          }
        } else {
          int64_t idx = 0;
          const char* b = f.data();
          const char* e = f.data() + f.size();
          if (*b == '+') ++b;
          const auto r = std::from_chars(b, e, idx);
          if (r.ptr != e || r.ec != std::errc() || b == e) {
            return invalidInput(cornerWhere() + ": cannot parse the " + kinds[field] + " index");
          }
          if (idx == 0) {
            return invalidInput(cornerWhere() + ": " + kinds[field] +
                                " index 0 (OBJ indices start at 1)");
          }
          if (idx > std::numeric_limits<int32_t>::max() ||
              idx < -int64_t{std::numeric_limits<int32_t>::max()}) {
            return invalidInput(cornerWhere() + ": " + kinds[field] + " index " +
                                std::to_string(idx) + " is out of range");
          }
          if (idx < 0) {
            if (static_cast<uint64_t>(-idx) > have[field]) {
              return invalidInput(cornerWhere() + ": relative " + kinds[field] + " index " +
                                  std::to_string(idx) + " reaches before the first one (" +
                                  std::to_string(have[field]) + " defined so far)");
            }
          } else if (static_cast<uint64_t>(idx) > have[field] &&
                     static_cast<uint64_t>(idx) > forward[field]) {
            forward[field] = static_cast<uint64_t>(idx);
            forwardLine[field] = lineNo;
          }
        }
        ++field;
        if (k == tok.size()) break;
        ++k;  // past '/'
      }
    }
    counts.triangles += tokens.size() - 2;
  }

  const uint64_t total[3] = {counts.vertices, texcoords, normals};
  for (int f = 0; f < 3; ++f) {
    if (forward[f] > total[f]) {
      return invalidInput(name + ":" + std::to_string(forwardLine[f]) + ": a face references " +
                          kinds[f] + " " + std::to_string(forward[f]) + " but the file has " +
                          std::to_string(total[f]));
    }
  }
  if (counts.vertices == 0) return invalidInput(name + ": no vertex positions ('v' lines)");
  if (counts.triangles == 0) return invalidInput(name + ": no faces ('f' lines)");
  if (counts.vertices > std::numeric_limits<int32_t>::max() ||
      counts.triangles > std::numeric_limits<int32_t>::max() / 3) {
    return outOfRange(name + ": more vertices or faces than the mesh reader supports");
  }
  return counts;
}

}  // namespace lsvdag::detail
