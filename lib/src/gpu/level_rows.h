// The level table of lsvdag_common.glsl (LsvdagLevels) from a view's node
// section: what an engine computes once per scene from LVLS or XLVL, the
// heads of the compact heights and XCRL (docs/gpu.md, "The level table").
#pragma once

#include <array>
#include <cstdint>

#include "lsvdag/dag.h"
#include "lsvdag/status.h"
#include "lsvdag/view.h"

namespace lsvdag::detail::gpu {

/// One LsvdagLevel (std140: three uvec4).
struct LevelRow {
  uint32_t range[4] = {0, 0, 0, 0};   // begin, end, table, tableCount
  uint32_t widths[4] = {0, 0, 0, 0};  // W2, W3, radix, crossFrom
  uint32_t extra[4] = {0, 0, 0, 0};   // crossInHeight
};
static_assert(sizeof(LevelRow) == 48, "LsvdagLevel is three uvec4");

struct LevelRows {
  std::array<LevelRow, kMaxLevels + 1> rows{};  // indexed by height
  /// XCRL's entries (u32 each, in the section's bytes) and their count.
  const uint8_t* crossEntries = nullptr;
  uint32_t crossCount = 0;
};

/// The rows of `section`: for svdag each height's word range; for the
/// compact encodings the byte range of its nodes, its table and its head's
/// pointer widths and radix, with XCRL's counts. Fails with kCorruptFile for
/// a head or an XCRL section that does not fit (a view has checked them: this
/// keeps the function safe on its own) and kOutOfRange for a section of 4 GiB
/// or more (the shaders' offsets are 32-bit).
Result<LevelRows> levelRowsOf(const NodeSection& section);

}  // namespace lsvdag::detail::gpu
