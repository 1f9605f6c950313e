#include "view/file_nodes.h"

#include <sys/mman.h>

#include <algorithm>

#include "format/compact/decoder.h"
#include "format/compact/encoder.h"
#include "format/compact/layout.h"
#include "format/layout.h"
#include "format/zstd_codec.h"
#include "lsvdag/format.h"

namespace lsvdag::detail {

namespace {

// The first `need` (at most the raw length) bytes of section `s` of the
// file `data`: in place when it is raw, else decoded from zstd into `owned`.
// `label` names the section in messages.
Status sectionPrefix(const uint8_t* data, size_t size, const SectionInfo& s, uint64_t need,
                     const char* label, const std::string& name, std::vector<uint8_t>& owned,
                     const uint8_t** out) {
  const std::string what = name + ": " + label + " section";
  if (s.compression != kCompressionRaw && s.compression != kCompressionZstd) {
    return unsupportedFormat(what + " in unknown compression method " +
                             std::to_string(s.compression));
  }
  if (s.offset > size || s.storedLength > size - s.offset ||
      (s.compression == kCompressionRaw && need > s.storedLength)) {
    return corruptFile(what + " outside the file");
  }
  if (s.compression == kCompressionRaw) {
    *out = data + s.offset;
    return Status::ok();
  }
  std::string why;
  if (!zstdDecompressPrefix(data + s.offset, static_cast<size_t>(s.storedLength), s.rawLength, need,
                            owned, why)) {
    return corruptFile(what + " (zstd): " + why);
  }
  *out = owned.data();
  return Status::ok();
}

}  // namespace

FileNodes::~FileNodes() {
  if (map != nullptr) ::munmap(map, mapSize);
}

Status FileNodes::init(const uint8_t* data, size_t size, const std::string& name, int lod) {
  if (lod < 0 || lod > kMaxLevels) {
    return invalidArgument(name + ": level of detail " + std::to_string(lod) + " outside [0, " +
                           std::to_string(kMaxLevels) + "]");
  }
  LSVDAG_ASSIGN_OR_RETURN(FileInfo info, decodeFileInfo(data, size, name));
  if (lod > info.levels) {
    return invalidArgument(name + ": level of detail " + std::to_string(lod) +
                           " is more than the scene's " + std::to_string(info.levels) + " levels");
  }
  encoding = info.encoding;
  const bool isCompact = encoding != NodeEncoding::kSvdag;
  const SectionInfo* node = info.section(isCompact ? compact::kTagNodes : kTagNodes);
  if (node == nullptr || info.levels < kMinLevels || info.levels > kMaxLevels) {
    return corruptFile(name + ": no node section or levels out of range");
  }
  levels = info.levels;
  finestLod = lod;
  voxels = info.voxelCount;
  transform = info.transform;
  // decodeFileInfo() checked the rows (top-down, no gaps, inside NODE's raw
  // length); the checks here only keep this code safe on their own.
  const int lowest = std::max(lod + 1, kLeafHeight);
  uint64_t served = 0;
  for (const LevelInfo& lv : info.heights) {
    if (lv.height < kLeafHeight || lv.height > levels ||
        lv.wordCount > node->rawLength / 4 - std::min(node->rawLength / 4, lv.wordOffset) ||
        lv.wordOffset > node->rawLength / 4) {
      return corruptFile(name + ": LVLS row of height " + std::to_string(lv.height) +
                         " outside the NODE section");
    }
    if (lv.height < lowest) continue;
    rows.push_back(lv);
    nodes.begin[static_cast<size_t>(lv.height)] = lv.wordOffset;
    nodes.end[static_cast<size_t>(lv.height)] = lv.wordOffset + lv.wordCount;
    served = std::max(served, lv.wordOffset + lv.wordCount);
  }
  // Decoding stops after the heights served; the rest of the frame is not checked.
  LSVDAG_RETURN_IF_ERROR(
      sectionPrefix(data, size, *node, served * 4, "NODE", name, decoded, &nodes.words));
  rawNodes = node->compression == kCompressionRaw;
  wordCount = served;
  if (isCompact) {
    // Each served interior height starts with its head and pointer table.
    compactNodes.bytes = nodes.words;
    for (int h = lowest; h <= levels; ++h) {
      const size_t hs = static_cast<size_t>(h);
      const uint64_t b = nodes.begin[hs] * 4;
      const uint64_t e = nodes.end[hs] * 4;
      compactNodes.end[hs] = e;
      if (h == kLeafHeight) {
        compactNodes.base[hs] = b;
        continue;
      }
      const std::string where = name + ": XNOD section: height " + std::to_string(h);
      if (e - b < compact::kHeadSize) return corruptFile(where + " is shorter than its head");
      const compact::Head head = compact::Head::read(nodes.words + b);
      const uint8_t wantRadix =
          compact::hasTransforms(encoding) ? compact::kRadixTransforms : compact::kRadixPlain;
      if (head.radix != wantRadix || !head.widthsValid() || !head.tableFits(e - b)) {
        return corruptFile(where + ": bad head (radix, pointer widths or table count)");
      }
      compactNodes.radix[hs] = head.radix;
      compactNodes.widths[hs] = head.widths;
      compactNodes.tableCount[hs] = head.tableCount;
      compactNodes.table[hs] = b + compact::kHeadSize;
      compactNodes.base[hs] = b + head.nodesAt();
    }
    if (const SectionInfo* x = info.section(compact::kTagCross)) {
      // Cross-level entries: small, read whole (decodeFileInfo() checked
      // the section's checksum and layout).
      const uint8_t* bytes = nullptr;
      LSVDAG_RETURN_IF_ERROR(
          sectionPrefix(data, size, *x, x->rawLength, "XCRL", name, crossDecoded, &bytes));
      LSVDAG_RETURN_IF_ERROR(compact::checkCross(
          bytes, x->rawLength, levels, [](uint64_t b) { return "at byte " + std::to_string(b); },
          &compactNodes.cross));
      crossBytes = bytes;
      crossSize = x->rawLength;
    }
  }
  return Status::ok();
}

}  // namespace lsvdag::detail
