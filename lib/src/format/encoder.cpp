// Dag -> .lsvdag bytes (format-spec/lsvdag-format.md, "what an encoder MUST write").
#include <cmath>
#include <string>
#include <vector>

#include "core/bits.h"
#include "core/endian.h"
#include "format/container.h"
#include "format/layout.h"
#include "format/utf8.h"
#include "format/zstd_codec.h"
#include "lsvdag/format.h"

namespace lsvdag {

namespace {

using format::EncodedSection;

EncodedSection rawSection(const char* tag, bool required, std::vector<uint8_t> bytes) {
  EncodedSection s;
  s.tag = tag;
  s.flags = required ? format::kFlagRequired : 0u;
  s.rawLength = bytes.size();
  s.stored = std::move(bytes);
  return s;
}

Status checkOptions(const WriteOptions& options) {
  if (options.nodeCompression != SectionCompression::kRaw &&
      options.nodeCompression != SectionCompression::kZstd) {
    return invalidArgument("write options: unknown node compression " +
                           std::to_string(static_cast<int>(options.nodeCompression)));
  }
  if (options.nodeCompression == SectionCompression::kZstd &&
      (options.zstdLevel < 1 || options.zstdLevel > 22)) {
    return invalidArgument("write options: zstd level " + std::to_string(options.zstdLevel) +
                           " is outside [1, 22]");
  }
  return Status::ok();
}

Status checkTransform(const GridTransform& t) {
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(t.origin[a])) {
      return invalidArgument("cannot write a grid whose origin is not finite");
    }
  }
  if (!std::isfinite(t.voxelSize) || !(t.voxelSize > 0.0)) {
    return invalidArgument("cannot write a grid whose voxel size is not a positive finite number");
  }
  return Status::ok();
}

Status checkMetadata(const Metadata& metadata) {
  for (const auto& [key, value] : metadata) {
    if (key.empty()) return invalidArgument("metadata: empty key");
    if (key.size() > UINT32_MAX || value.size() > UINT32_MAX) {
      return invalidArgument("metadata: entry \"" + key.substr(0, 64) + "\" is longer than 4 GiB");
    }
    if (!format::isValidUtf8(reinterpret_cast<const uint8_t*>(key.data()), key.size())) {
      return invalidArgument("metadata: a key is not valid UTF-8");
    }
    if (!format::isValidUtf8(reinterpret_cast<const uint8_t*>(value.data()), value.size())) {
      return invalidArgument("metadata: the value of \"" + key + "\" is not valid UTF-8");
    }
  }
  return Status::ok();
}

std::vector<uint8_t> encodeGrid(const Dag& dag, uint64_t voxels) {
  std::vector<uint8_t> b(format::kGridSize, 0);
  storeLE32(b.data() + format::kGridLevelsAt, static_cast<uint32_t>(dag.levels));
  storeLE32(b.data() + format::kGridReservedAt, 0);
  for (size_t a = 0; a < 3; ++a) {
    storeLEF64(b.data() + format::kGridOriginAt + 8 * a, dag.transform.origin[a]);
  }
  storeLEF64(b.data() + format::kGridVoxelSizeAt, dag.transform.voxelSize);
  storeLE64(b.data() + format::kGridVoxelCountAt, voxels);
  return b;
}

std::vector<uint8_t> encodeMeta(const Metadata& metadata) {
  std::vector<uint8_t> b;
  appendLE32(b, static_cast<uint32_t>(metadata.size()));
  appendLE32(b, 0);
  for (const auto& [key, value] : metadata) {  // std::map: sorted, unique keys
    appendLE32(b, static_cast<uint32_t>(key.size()));
    b.insert(b.end(), key.begin(), key.end());
    appendLE32(b, static_cast<uint32_t>(value.size()));
    b.insert(b.end(), value.begin(), value.end());
  }
  return b;
}

// Word offsets of each height inside NODE, top-down (DESIGN.md §6).
struct NodeLayout {
  std::vector<uint64_t> offset;  // indexed by height
  std::vector<uint64_t> words;   // indexed by height
  uint64_t total = 0;
};

Result<NodeLayout> layoutNodes(const Dag& dag) {
  NodeLayout lay;
  const int L = dag.levels;
  lay.offset.assign(static_cast<size_t>(L) + 1, 0);
  lay.words.assign(static_cast<size_t>(L) + 1, 0);
  for (int h = L; h >= kLeafHeight; --h) {
    uint64_t w = 0;
    if (h == kLeafHeight) {
      w = uint64_t{format::kLeafWords} * dag.leaves.size();
    } else {
      const InteriorLevel& lvl = dag.level(h);
      w = uint64_t{lvl.nodeCount()} + lvl.children.size();
    }
    lay.offset[h] = lay.total;
    lay.words[h] = w;
    lay.total += w;
  }
  if (lay.total > format::kMaxNodeWords) {
    return outOfRange("the NODE section would have " + std::to_string(lay.total) +
                      " 32-bit words; the svdag layout addresses at most 2^32");
  }
  return lay;
}

// Defensive: encoding must never read outside the Dag's arrays, even if a
// caller hands in a Dag that checkStructure() would not accept.
Status checkEncodable(const Dag& dag) {
  if (dag.levels < kMinLevels || dag.levels > kMaxLevels ||
      dag.interior.size() != static_cast<size_t>(dag.levels - 2)) {
    return internalError("Dag to encode has inconsistent levels");
  }
  if (dag.level(dag.levels).nodeCount() != 1) return internalError("Dag to encode has no root");
  for (int h = dag.levels; h > kLeafHeight; --h) {
    const InteriorLevel& lvl = dag.level(h);
    const uint64_t below = dag.nodeCount(h - 1);
    if (lvl.firstChild.size() != size_t{lvl.nodeCount()} + 1 || lvl.firstChild[0] != 0 ||
        lvl.firstChild.back() != lvl.children.size()) {
      return internalError("Dag to encode has inconsistent child lists at height " +
                           std::to_string(h));
    }
    for (uint32_t i = 0; i < lvl.nodeCount(); ++i) {
      if (lvl.firstChild[i + 1] - lvl.firstChild[i] !=
          static_cast<uint32_t>(detail::popcount8(lvl.masks[i]))) {
        return internalError("Dag to encode: child count differs from mask at height " +
                             std::to_string(h));
      }
    }
    for (uint32_t c : lvl.children) {
      if (c >= below) return internalError("Dag to encode: child id out of range");
    }
  }
  return Status::ok();
}

std::vector<uint8_t> encodeLevels(const Dag& dag, const NodeLayout& lay) {
  std::vector<uint8_t> b;
  appendLE32(b, static_cast<uint32_t>(dag.levels - 1));
  appendLE32(b, 0);
  for (int h = dag.levels; h >= kLeafHeight; --h) {
    appendLE32(b, static_cast<uint32_t>(h));
    appendLE32(b, dag.nodeCount(h));
    appendLE64(b, lay.offset[h]);
    appendLE64(b, lay.words[h]);
  }
  return b;
}

std::vector<uint8_t> encodeNodes(const Dag& dag, const NodeLayout& lay) {
  std::vector<uint8_t> b(static_cast<size_t>(lay.total * 4));
  uint8_t* out = b.data();
  auto put = [&out](uint32_t w) {
    storeLE32(out, w);
    out += 4;
  };
  for (int h = dag.levels; h > kLeafHeight; --h) {
    const InteriorLevel& lvl = dag.level(h);
    const int below = h - 1;
    for (uint32_t i = 0; i < lvl.nodeCount(); ++i) {
      put(lvl.masks[i]);
      for (uint32_t k = lvl.firstChild[i]; k < lvl.firstChild[i + 1]; ++k) {
        const uint64_t c = lvl.children[k];
        uint64_t start;
        if (below == kLeafHeight) {
          start = lay.offset[below] + format::kLeafWords * c;
        } else {
          // Node c starts after c header words and firstChild[c] pointer words.
          start = lay.offset[below] + c + dag.level(below).firstChild[c];
        }
        put(static_cast<uint32_t>(start));
      }
    }
  }
  for (uint64_t leaf : dag.leaves) {
    put(static_cast<uint32_t>(leaf));
    put(static_cast<uint32_t>(leaf >> 32));
  }
  return b;
}

}  // namespace

Result<std::vector<uint8_t>> encodeFile(const Dag& input, const Metadata& metadata,
                                        const WriteOptions& options) {
  LSVDAG_RETURN_IF_ERROR(checkOptions(options));
  if (input.empty()) {
    return invalidArgument("cannot write an empty Dag: a .lsvdag file holds at least one voxel");
  }
  if (Status st = checkStructure(input); !st.isOk()) {
    return invalidArgument("cannot write a malformed Dag: " + st.message());
  }
  LSVDAG_RETURN_IF_ERROR(checkTransform(input.transform));
  LSVDAG_RETURN_IF_ERROR(checkMetadata(metadata));

  Dag reduced;
  const Dag* dag = &input;
  if (!isCanonical(input)) {
    reduced = reduce(input);
    dag = &reduced;
  }
  LSVDAG_RETURN_IF_ERROR(checkEncodable(*dag));
  LSVDAG_ASSIGN_OR_RETURN(NodeLayout lay, layoutNodes(*dag));

  std::vector<EncodedSection> sections;
  sections.push_back(rawSection(format::kTagGrid, true, encodeGrid(*dag, voxelCount(*dag))));
  sections.push_back(rawSection(format::kTagLevels, true, encodeLevels(*dag, lay)));
  if (!metadata.empty()) {
    sections.push_back(rawSection(format::kTagMeta, false, encodeMeta(metadata)));
  }
  EncodedSection nodes = rawSection(format::kTagNodes, true, encodeNodes(*dag, lay));
  if (options.nodeCompression == SectionCompression::kZstd) {
    LSVDAG_ASSIGN_OR_RETURN(
        nodes.stored,
        format::zstdCompress(nodes.stored.data(), nodes.stored.size(), options.zstdLevel));
    nodes.flags |= uint32_t{format::kCompressionZstd} << format::kCompressionShift;
  }
  sections.push_back(std::move(nodes));
  return format::assembleFile(kFormatVersion, sections);
}

}  // namespace lsvdag
