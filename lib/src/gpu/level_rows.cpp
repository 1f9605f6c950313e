#include "gpu/level_rows.h"

#include <string>

namespace lsvdag::detail::gpu {

namespace {

uint32_t le32(const uint8_t* p) {
  return uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24;
}

}  // namespace

Result<LevelRows> levelRowsOf(const NodeSection& section) {
  LevelRows out;
  if (section.size >= (uint64_t{1} << 32)) {
    return outOfRange("GPU: node sections of 4 GiB or more are not supported (" +
                      std::to_string(section.size) + " bytes)");
  }
  if (section.levels < 0 || section.levels > kMaxLevels) {
    return corruptFile("GPU: levels out of range");
  }
  const bool compact = section.encoding != NodeEncoding::kSvdag;
  for (const LevelInfo& lv : section.rows) {
    if (lv.height < kLeafHeight || lv.height > section.levels ||
        lv.wordOffset + lv.wordCount > section.size / 4) {
      return corruptFile("GPU: level table row of height " + std::to_string(lv.height) +
                         " outside the node section");
    }
    LevelRow& row = out.rows[static_cast<size_t>(lv.height)];
    const uint64_t b = lv.wordOffset, e = lv.wordOffset + lv.wordCount;
    if (!compact) {
      row.range[0] = static_cast<uint32_t>(b);
      row.range[1] = static_cast<uint32_t>(e);
      continue;
    }
    // Bytes; an interior height starts with its head and pointer table.
    const uint64_t bb = 4 * b, eb = 4 * e;
    row.range[0] = static_cast<uint32_t>(bb);
    row.range[1] = static_cast<uint32_t>(eb);
    if (lv.height == kLeafHeight) continue;
    const std::string where = "GPU: height " + std::to_string(lv.height);
    if (eb - bb < 8) return corruptFile(where + " is shorter than its head");
    const uint8_t* head = section.bytes + bb;
    const uint32_t tableCount = le32(head + 4);
    if (head[1] < 1 || head[1] > head[2] || head[2] > 5 || tableCount > 256 ||
        8 + 8 * uint64_t{tableCount} > eb - bb) {
      return corruptFile(where + ": bad head (pointer widths or table count)");
    }
    row.range[0] = static_cast<uint32_t>(bb + 8 + 8 * uint64_t{tableCount});
    row.range[2] = static_cast<uint32_t>(bb + 8);
    row.range[3] = tableCount;
    row.widths[0] = head[1];
    row.widths[1] = head[2];
    row.widths[2] = head[0];
  }
  if (section.cross != nullptr) {
    // u32 L - 2, u32 0, a count per height L down to 3, then the entries.
    const uint64_t heights = section.levels > kLeafHeight ? section.levels - kLeafHeight : 0;
    const uint64_t head = 8 + 4 * heights;
    if (section.crossSize < head || le32(section.cross) != heights) {
      return corruptFile("GPU: XCRL section does not fit its levels");
    }
    uint64_t total = 0;
    for (int g = section.levels; g > kLeafHeight; --g) {
      const uint32_t n = le32(section.cross + 8 + 4 * (section.levels - g));
      LevelRow& row = out.rows[static_cast<size_t>(g)];
      row.widths[3] = static_cast<uint32_t>(total);
      row.extra[0] = n;
      total += n;
    }
    if (head + 4 * total > section.crossSize || total >= (uint64_t{1} << 31)) {
      return corruptFile("GPU: XCRL section shorter than its entries");
    }
    out.crossEntries = section.cross + head;
    out.crossCount = static_cast<uint32_t>(total);
  }
  return out;
}

}  // namespace lsvdag::detail::gpu
