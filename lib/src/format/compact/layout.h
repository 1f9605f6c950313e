// The compact node encodings (format-spec/lsvdag-format.md §12.1): the byte
// layout that their encoder, decoder, cursor and size share.
//
// One section, XNOD, holds heights L (the root) down to 2 (the leaves),
// top-down, each in a range that starts at a multiple of 4 bytes (its row of
// the level table, XLVL, gives the range in 32-bit words) and is padded with
// zero bytes to a multiple of 4.
//
//   interior height h >= 3                      leaf height 2
//   ┌──────────────────────────────────────┐    ┌─────────────────────┐
//   │ head, 8 bytes: radix, W2, W3, 0,     │    │ leaf 0: u64 (8 B)   │
//   │               table count T (u32)    │    │ leaf 1 ...          │
//   ├──────────────────────────────────────┤    └─────────────────────┘
//   │ table: T entries of 8 bytes:         │
//   │   target (u32), transform (u8), 0 0 0│
//   ├──────────────────────────────────────┤ <- node base of height h
//   │ node: header u16, 2 bits per octant: │
//   │   0 none, 1 table index (1 byte),    │
//   │   2 direct W2 bytes, 3 direct W3     │
//   │ then one pointer per child, in       │
//   │ increasing octant order              │
//   │ ...                                  │
//   └──────────────────────────────────────┘
//
// A direct pointer is the little-endian value target * radix + transform
// (radix 1: no transform; radix 48: a NodeTransform index). A target is the
// child's byte offset from the node base of height h - 1, or for a leaf its
// index. In a file merged across levels (format 1.2), a target at or past
// the extent of height h - 1 (its leaves, or the bytes from its node base to
// the end of its range) is an index into the XCRL entries of heights >= h:
//
//   XCRL: u32 L - 2, u32 0, u32 count per height L down to 3, then the
//         entries (u32 byte offsets from their height's node base), the
//         root's first, each height's ascending
//
// and the pointer stands for that node truncated to height h - 1
// (cross_level.h).
#pragma once

#include <array>
#include <cstdint>

#include "core/bits.h"
#include "core/endian.h"
#include "lsvdag/dag.h"

namespace lsvdag::detail::compact {

constexpr char kTagNodes[5] = "XNOD";
constexpr char kTagLevels[5] = "XLVL";
/// Cross-level entries (format 1.2): an XCRL section beside XNOD and XLVL.
constexpr char kTagCross[5] = "XCRL";
constexpr uint32_t kCrossCountAt = 0;     // u32: L - 2, the heights L down to 3
constexpr uint32_t kCrossReservedAt = 4;  // u32, zero
constexpr uint32_t kCrossHeadSize = 8;
/// XLVL has LVLS's layout (§7) but for its head's second field: flags, bit 0
/// set when the pointers carry transforms (radix 48), the others zero.
constexpr uint32_t kLevelsFlagTransforms = 1;

// Height head.
constexpr uint32_t kHeadRadixAt = 0;
constexpr uint32_t kHeadWidth2At = 1;
constexpr uint32_t kHeadWidth3At = 2;
constexpr uint32_t kHeadReservedAt = 3;
constexpr uint32_t kHeadTableCountAt = 4;
constexpr uint32_t kHeadSize = 8;
static_assert(kHeadWidth2At == kHeadRadixAt + 1 && kHeadWidth3At == kHeadWidth2At + 1 &&
                  kHeadReservedAt == kHeadWidth3At + 1 &&
                  kHeadTableCountAt == kHeadReservedAt + 1 && kHeadSize == kHeadTableCountAt + 4,
              "height head: radix, W2, W3, reserved (u8 each), table count (u32): 8 bytes");

// Table entry.
constexpr uint32_t kEntryTargetAt = 0;
constexpr uint32_t kEntryTransformAt = 4;
constexpr uint32_t kEntrySize = 8;
static_assert(kEntryTransformAt == kEntryTargetAt + 4 && kEntrySize == kEntryTransformAt + 4,
              "table entry: target (u32), transform (u8), 3 reserved bytes");
constexpr uint32_t kMaxTableEntries = 256;

constexpr uint8_t kRadixPlain = 1;
constexpr uint8_t kRadixTransforms = 48;
constexpr int kMaxPointerBytes = 5;
constexpr uint32_t kHeaderBytes = 2;
constexpr uint32_t kLeafBytes = 8;
/// The largest interior node: header and eight 5-byte pointers.
constexpr uint32_t kMaxNodeBytes = kHeaderBytes + 8 * kMaxPointerBytes;

constexpr uint8_t kCodeNone = 0;
constexpr uint8_t kCodeTable = 1;
constexpr uint8_t kCodeShort = 2;
constexpr uint8_t kCodeLong = 3;

/// The code of octant `o` in a node header.
constexpr int codeOf(uint16_t header, int o) { return header >> (2 * o) & 3; }

/// For each byte of a header (four codes): bit i set where code i is not 0.
struct CodeMasks {
  uint8_t of[256] = {};
  constexpr CodeMasks() {
    for (int b = 0; b < 256; ++b) {
      for (int i = 0; i < 4; ++i) {
        if ((b >> (2 * i) & 3) != kCodeNone) of[b] = static_cast<uint8_t>(of[b] | 1u << i);
      }
    }
  }
};
inline constexpr CodeMasks kCodeMasks{};

/// The child mask of a header: bit o set where octant o's code is not 0.
constexpr uint8_t maskOf(uint16_t header) {
  return static_cast<uint8_t>(kCodeMasks.of[header & 0xFF] | kCodeMasks.of[header >> 8] << 4);
}
static_assert(maskOf(0x8001) == 0x81 && maskOf(0x3C) == 0x06, "octant o's code at bits 2o, 2o+1");

/// Per-height pointer widths in bytes.
struct Widths {
  uint8_t w2 = 1;
  uint8_t w3 = 1;
  constexpr uint32_t of(int code) const {
    return code == kCodeNone ? 0 : code == kCodeTable ? 1 : code == kCodeShort ? w2 : w3;
  }
};

/// An interior height's head, read from its first kHeadSize bytes; the
/// checks that make it usable are widthsValid() and tableFits().
struct Head {
  uint8_t radix = 0;
  Widths widths;
  uint8_t reserved = 0;
  uint32_t tableCount = 0;

  static Head read(const uint8_t* p) {
    Head h;
    h.radix = p[kHeadRadixAt];
    h.widths = Widths{p[kHeadWidth2At], p[kHeadWidth3At]};
    h.reserved = p[kHeadReservedAt];
    h.tableCount = loadLE32(p + kHeadTableCountAt);
    return h;
  }
  /// 1 <= W2 <= W3 <= kMaxPointerBytes.
  bool widthsValid() const {
    return widths.w2 >= 1 && widths.w2 <= widths.w3 && widths.w3 <= kMaxPointerBytes;
  }
  /// Bytes of the head and the table: where the height's nodes start.
  uint64_t nodesAt() const { return kHeadSize + uint64_t{kEntrySize} * tableCount; }
  /// At most kMaxTableEntries entries, and the table inside a height of `bytes`.
  bool tableFits(uint64_t bytes) const {
    return tableCount <= kMaxTableEntries && nodesAt() <= bytes;
  }
};

/// For each byte of a header (four codes): how many are 1, 2 and 3, so that
/// a node's pointer offsets take two lookups, not a loop over its codes.
struct CodeCounts {
  uint8_t tableCodes[256] = {}, shortCodes[256] = {}, longCodes[256] = {};
  constexpr CodeCounts() {
    for (int b = 0; b < 256; ++b) {
      for (int i = 0; i < 4; ++i) {
        const int code = b >> (2 * i) & 3;
        if (code == kCodeTable) ++tableCodes[b];
        if (code == kCodeShort) ++shortCodes[b];
        if (code == kCodeLong) ++longCodes[b];
      }
    }
  }
};
inline constexpr CodeCounts kCodeCounts{};

/// Bytes of the pointers of the codes in `bits` (a header masked to some
/// octants).
constexpr uint32_t pointerBytes(uint16_t bits, Widths w) {
  const int lo = bits & 0xFF, hi = bits >> 8;
  return static_cast<uint32_t>(kCodeCounts.tableCodes[lo] + kCodeCounts.tableCodes[hi]) +
         static_cast<uint32_t>(kCodeCounts.shortCodes[lo] + kCodeCounts.shortCodes[hi]) * w.w2 +
         static_cast<uint32_t>(kCodeCounts.longCodes[lo] + kCodeCounts.longCodes[hi]) * w.w3;
}
static_assert(pointerBytes(0xE4, Widths{2, 4}) == 1 + 2 + 4, "codes 0, 1, 2, 3: 0 + 1 + W2 + W3");

/// Bytes of a node with this header.
inline uint32_t nodeBytes(uint16_t header, Widths w) {
  return kHeaderBytes + pointerBytes(header, w);
}

/// Offset, from the node's header, of the pointer of octant `o`.
inline uint32_t pointerAt(uint16_t header, int o, Widths w) {
  return kHeaderBytes + pointerBytes(static_cast<uint16_t>(header & ((1u << (2 * o)) - 1u)), w);
}

/// Bytes needed for `v` (1..8).
inline int bytesFor(uint64_t v) {
  int n = 1;
  while (n < 8 && (v >> (8 * n)) != 0) ++n;
  return n;
}

/// A little-endian unsigned value of `n` bytes (1..8).
inline uint64_t loadLE(const uint8_t* p, int n) {
  switch (n) {  // the pointer widths (1..5) as whole loads
    case 1:
      return p[0];
    case 2:
      return loadLE16(p);
    case 3:
      return loadLE16(p) | uint64_t{p[2]} << 16;
    case 4:
      return loadLE32(p);
    case 5:
      return loadLE32(p) | uint64_t{p[4]} << 32;
    default: {
      uint64_t v = 0;
      for (int i = n - 1; i >= 0; --i) v = v << 8 | p[i];
      return v;
    }
  }
}
inline void storeLE(uint8_t* p, uint64_t v, int n) {
  for (int i = 0; i < n; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}

/// The entries of an XCRL section: entry j is the byte offset,
/// from the node base of its height, of a node cross-level pointers reach.
/// Entries are numbered top-down: those of height L first.
struct CrossEntries {
  const uint8_t* entries = nullptr;  // u32 each
  uint64_t count = 0;
  std::array<uint64_t, kMaxLevels + 2> from{};      // [g]: the first entry of height g
  std::array<uint64_t, kMaxLevels + 2> inHeight{};  // [g]: entries of height g
  /// Entries a pointer held at height h may use: those of heights >= h.
  uint64_t usableAt(int h) const {
    return from[static_cast<size_t>(h)] + inHeight[static_cast<size_t>(h)];
  }
  /// The height of entry j, or 0 when j >= count.
  int heightOf(uint64_t j, int levels) const {
    for (int g = levels; g > kLeafHeight; --g) {
      if (j < from[static_cast<size_t>(g)] + inHeight[static_cast<size_t>(g)]) return g;
    }
    return 0;
  }
  uint32_t offset(uint64_t j) const { return loadLE32(entries + 4 * j); }
};

}  // namespace lsvdag::detail::compact
