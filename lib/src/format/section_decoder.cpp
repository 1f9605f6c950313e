// The small sections of format-spec/lsvdag-format.md: GRID (§6), LVLS (§7)
// and META (§9).
#include <cmath>
#include <utility>

#include "core/endian.h"
#include "core/text.h"
#include "format/compact/decoder.h"
#include "format/compact/encoder.h"
#include "format/compact/layout.h"
#include "format/decoder.h"
#include "format/layout.h"
#include "format/svdag/layout.h"
#include "format/utf8.h"

namespace lsvdag::detail {

namespace {

std::string num(uint64_t v) { return std::to_string(v); }

// The fewest and the most 32-bit words a height of n nodes can take. Leaves
// take 2 words each in both encodings; an svdag interior node 2 to 9; a
// compact height a head, up to 256 table entries and 3 to 42 bytes per
// node, padded to words.
std::pair<uint64_t, uint64_t> heightWords(bool compactNodes, bool leaf, uint64_t n) {
  if (leaf) return {2 * n, 2 * n};
  if (!compactNodes) return {2 * n, 9 * n};
  const uint64_t least = compact::kHeadSize + (compact::kHeaderBytes + 1) * n;
  const uint64_t most = compact::kHeadSize +
                        uint64_t{compact::kEntrySize} * compact::kMaxTableEntries +
                        uint64_t{compact::kMaxNodeBytes} * n;
  return {(least + 3) / 4, (most + 3) / 4};
}

}  // namespace

Status FileDecoder::decodeInfo() {
  const bool exactMinor = info_.version.minor <= kFormatVersion.minor;
  {
    Payload p;
    LSVDAG_RETURN_IF_ERROR(loadSection(static_cast<size_t>(grid_), p));
    if (p.size < kGridSize || (exactMinor && p.size != kGridSize)) {
      return corrupt("GRID section: length " + num(p.size) + ", expected " + num(kGridSize));
    }
    LSVDAG_RETURN_IF_ERROR(decodeGrid(p));
  }
  {
    Payload p;
    LSVDAG_RETURN_IF_ERROR(loadSection(static_cast<size_t>(levels_), p));
    LSVDAG_RETURN_IF_ERROR(decodeLevels(p));
  }
  if (cross_ >= 0) {
    // Small: read and its layout checked with the level table.
    const size_t ci = static_cast<size_t>(cross_);
    LSVDAG_RETURN_IF_ERROR(loadSection(ci, crossBytes_));
    const Status st = compact::checkCross(
        crossBytes_.data, crossBytes_.size, info_.levels, [&](uint64_t b) { return at(ci, b); },
        &crossEntries_);
    if (!st.isOk()) return corrupt(st.message());
  }
  if (meta_ >= 0) {
    const SectionInfo& m = info_.sections[static_cast<size_t>(meta_)];
    // An optional section in an unknown compression is skipped like an unknown section.
    if (m.compression == kCompressionRaw || m.compression == kCompressionZstd) {
      Payload p;
      LSVDAG_RETURN_IF_ERROR(loadSection(static_cast<size_t>(meta_), p));
      LSVDAG_RETURN_IF_ERROR(decodeMeta(p));
    }
  }
  return Status::ok();
}

Status FileDecoder::decodeGrid(const Payload& p) {
  const size_t g = static_cast<size_t>(grid_);
  const uint32_t levels = loadLE32(p.data + kGridLevelsAt);
  if (levels < static_cast<uint32_t>(kMinLevels) || levels > static_cast<uint32_t>(kMaxLevels)) {
    return corrupt("GRID section: levels " + num(levels) + " " + at(g, kGridLevelsAt) +
                   " is outside [" + num(kMinLevels) + ", " + num(kMaxLevels) + "]");
  }
  const uint32_t reserved = loadLE32(p.data + kGridReservedAt);
  if (reserved != 0) {
    return corrupt("GRID section: reserved field " + hexShortText(reserved) + " " +
                   at(g, kGridReservedAt) + " is not zero");
  }
  GridTransform t;
  for (size_t a = 0; a < 3; ++a) {
    t.origin[a] = loadLEF64(p.data + kGridOriginAt + 8 * a);
    if (!std::isfinite(t.origin[a])) {
      return corrupt("GRID section: origin " + std::string(1, "xyz"[a]) + " = " +
                     detail::formatNumber(t.origin[a]) + " " + at(g, kGridOriginAt + 8 * a) +
                     " is not finite");
    }
  }
  t.voxelSize = loadLEF64(p.data + kGridVoxelSizeAt);
  if (!std::isfinite(t.voxelSize) || !(t.voxelSize > 0.0)) {
    return corrupt("GRID section: voxel size " + detail::formatNumber(t.voxelSize) + " " +
                   at(g, kGridVoxelSizeAt) + " is not a positive finite number");
  }
  const uint64_t voxels = loadLE64(p.data + kGridVoxelCountAt);
  const uint64_t maxVoxels = uint64_t{1} << (3 * levels);
  if (voxels == 0 || voxels > maxVoxels) {
    return corrupt("GRID section: voxel count " + num(voxels) + " " + at(g, kGridVoxelCountAt) +
                   " is outside [1, 8^" + num(levels) + "]");
  }
  info_.levels = static_cast<int>(levels);
  info_.transform = t;
  info_.voxelCount = voxels;
  return Status::ok();
}

Status FileDecoder::decodeLevels(const Payload& p) {
  const size_t li = static_cast<size_t>(levels_);
  const bool exactMinor = info_.version.minor <= kFormatVersion.minor;
  const int L = info_.levels;
  const bool compactNodes = info_.encoding != NodeEncoding::kSvdag;
  const std::string lt = compactNodes ? compact::kTagLevels : kTagLevels;
  const std::string nt = compactNodes ? compact::kTagNodes : kTagNodes;
  const uint64_t rows = static_cast<uint64_t>(L - 1);
  const uint64_t need = kLevelsHeadSize + rows * kLevelRowSize;
  if (p.size < need || (exactMinor && p.size != need)) {
    return corrupt(lt + " section: length " + num(p.size) + ", expected " + num(need) + " for " +
                   num(static_cast<uint64_t>(L)) + " levels");
  }
  const uint32_t count = loadLE32(p.data + kLevelsCountAt);
  if (count != rows) {
    return corrupt(lt + " section: height count " + num(count) + " " + at(li, kLevelsCountAt) +
                   ", expected " + num(rows) + " for " + num(static_cast<uint64_t>(L)) + " levels");
  }
  // XLVL's second field holds the encoding's flags (bit 0: transforms).
  const uint32_t reserved = loadLE32(p.data + kLevelsReservedAt);
  const uint32_t allowed = compactNodes ? compact::kLevelsFlagTransforms : 0u;
  if ((reserved & ~allowed) != 0) {
    return corrupt(lt + " section: " + (compactNodes ? "flags " : "reserved field ") +
                   hexShortText(reserved) + " " + at(li, kLevelsReservedAt) +
                   (compactNodes ? " has reserved bits set" : " is not zero"));
  }
  if (compactNodes) {
    info_.encoding =
        compact::compactEncoding((reserved & compact::kLevelsFlagTransforms) != 0, cross_ >= 0);
  }
  info_.heights.clear();
  uint64_t words = 0;
  for (uint64_t r = 0; r < rows; ++r) {
    const uint64_t rowAt = kLevelsHeadSize + r * kLevelRowSize;
    const uint8_t* row = p.data + rowAt;
    LevelInfo lv;
    const uint32_t height = loadLE32(row + kRowHeightAt);
    const uint64_t expected = static_cast<uint64_t>(L) - r;
    if (height != expected) {
      return corrupt(lt + " section: row " + num(r) + " " + at(li, rowAt + kRowHeightAt) +
                     " has height " + num(height) + ", expected " + num(expected));
    }
    lv.height = static_cast<int>(height);
    lv.nodeCount = loadLE32(row + kRowNodeCountAt);
    lv.wordOffset = loadLE64(row + kRowWordOffsetAt);
    lv.wordCount = loadLE64(row + kRowWordCountAt);
    const std::string hn = "height " + num(height);
    // Merged across levels, a height below the root may be empty: every
    // pointer that reached it goes to a greater height.
    if (lv.nodeCount == 0 && (cross_ < 0 || r == 0)) {
      return corrupt(lt + " section: node count 0 for " + hn + " " +
                     at(li, rowAt + kRowNodeCountAt) +
                     " (every height of a non-empty scene has nodes)");
    }
    if (r == 0 && lv.nodeCount != 1) {
      return corrupt(lt + " section: node count " + num(lv.nodeCount) + " for the root height " +
                     at(li, rowAt + kRowNodeCountAt) + ", expected 1");
    }
    if (lv.wordOffset != words) {
      return corrupt(lt + " section: word offset " + num(lv.wordOffset) + " for " + hn + " " +
                     at(li, rowAt + kRowWordOffsetAt) + ", expected " + num(words) +
                     " (heights are stored top-down without gaps)");
    }
    const uint64_t n = lv.nodeCount;
    const bool leaf = height == static_cast<uint32_t>(kLeafHeight);
    const auto [minWords, maxWords] = heightWords(compactNodes, leaf, n);
    if (lv.wordCount < minWords || lv.wordCount > maxWords) {
      return corrupt(lt + " section: word count " + num(lv.wordCount) + " for " + hn + " " +
                     at(li, rowAt + kRowWordCountAt) + " cannot hold " + num(n) + " nodes (" +
                     (leaf ? "expected " + num(minWords)
                           : "expected " + num(minWords) + " to " + num(maxWords)) +
                     ")");
    }
    words += lv.wordCount;
    info_.heights.push_back(lv);
  }
  const SectionInfo& nodes = info_.sections[static_cast<size_t>(nodes_)];
  if (nodes.rawLength % 4 != 0 || nodes.rawLength / 4 > svdag::kMaxWords) {
    return corrupt(nt + " section: raw length " + num(nodes.rawLength) +
                   " is not a multiple of 4 of at most 2^32 words");
  }
  if (words != nodes.rawLength / 4) {
    return corrupt(lt + " section: the heights hold " + num(words) + " words but the " + nt +
                   " section has " + num(nodes.rawLength / 4));
  }
  return Status::ok();
}

Status FileDecoder::decodeMeta(const Payload& p) {
  const size_t mi = static_cast<size_t>(meta_);
  const bool exactMinor = info_.version.minor <= kFormatVersion.minor;
  if (p.size < kMetaHeadSize) {
    return corrupt("META section: length " + num(p.size) + " is shorter than its " +
                   num(kMetaHeadSize) + "-byte head");
  }
  const uint32_t count = loadLE32(p.data + kMetaCountAt);
  const uint32_t reserved = loadLE32(p.data + kMetaReservedAt);
  if (reserved != 0) {
    return corrupt("META section: reserved field " + hexShortText(reserved) + " " +
                   at(mi, kMetaReservedAt) + " is not zero");
  }
  // Each entry takes at least 8 bytes (two lengths): bound the count first.
  if (count > (p.size - kMetaHeadSize) / 8) {
    return corrupt("META section: entry count " + num(count) + " " + at(mi, kMetaCountAt) +
                   " does not fit in " + num(p.size) + " bytes");
  }
  Metadata meta;
  uint64_t pos = kMetaHeadSize;
  std::string prevKey;
  for (uint32_t i = 0; i < count; ++i) {
    std::string text[2];
    for (int part = 0; part < 2; ++part) {
      const char* what = part == 0 ? "key" : "value";
      if (p.size - pos < 4) {
        return corrupt("META section: entry " + num(i) + " " + at(mi, pos) +
                       " runs past the end of the section");
      }
      const uint32_t len = loadLE32(p.data + pos);
      const uint64_t lenAt = pos;
      pos += 4;
      if (len > p.size - pos) {
        return corrupt("META section: " + std::string(what) + " length " + num(len) + " " +
                       at(mi, lenAt) + " runs past the end of the section");
      }
      const uint8_t* bytes = p.data + pos;
      size_t bad = 0;
      if (part == 0 && len == 0) {
        return corrupt("META section: entry " + num(i) + " " + at(mi, lenAt) + " has an empty key");
      }
      if (!isValidUtf8(bytes, len, &bad)) {
        return corrupt("META section: " + std::string(what) + " of entry " + num(i) + " " +
                       at(mi, pos + bad) + " is not valid UTF-8");
      }
      text[part].assign(reinterpret_cast<const char*>(bytes), len);
      if (part == 0 && i > 0 && !(prevKey < text[0])) {
        return corrupt(
            "META section: key " + detail::quoted(bytes, len) + " " + at(mi, pos) +
            " does not come after " +
            detail::quoted(reinterpret_cast<const uint8_t*>(prevKey.data()), prevKey.size()) +
            " (keys are unique and sorted)");
      }
      pos += len;
    }
    prevKey = text[0];
    meta.emplace(std::move(text[0]), std::move(text[1]));
  }
  if (exactMinor && pos != p.size) {
    return corrupt("META section: " + num(p.size - pos) + " bytes " + at(mi, pos) +
                   " after the last entry");
  }
  info_.metadata = std::move(meta);
  return Status::ok();
}

}  // namespace lsvdag::detail
