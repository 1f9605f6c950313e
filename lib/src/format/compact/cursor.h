// The node cursor over compact node bytes (format/compact/layout.h): the
// interface of dag/cursor.h over a mapped file's XNOD section, with the
// transforms its pointers carry.
//
// Every read is checked against its height's byte range before it happens
// and a pointer is followed only into the next lower height, so on hostile
// bytes a traversal gives wrong answers but never reads outside the ranges
// (which the view checked against the bytes it holds). A reference's handle
// is the byte offset of the node in the section.
#pragma once

#include <array>
#include <cstdint>

#include "core/endian.h"
#include "core/node_transform.h"
#include "format/compact/cross_level.h"
#include "format/compact/layout.h"
#include "lsvdag/dag.h"

namespace lsvdag::detail::compact {

/// Where each height's bytes are, and its parameters (indexed by height).
/// Heights not served have an empty range.
struct NodeBytes {
  const uint8_t* bytes = nullptr;
  std::array<uint64_t, kMaxLevels + 1> base{};  // first node (after head and table)
  std::array<uint64_t, kMaxLevels + 1> end{};
  std::array<uint64_t, kMaxLevels + 1> table{};  // first table entry
  std::array<uint32_t, kMaxLevels + 1> tableCount{};
  std::array<Widths, kMaxLevels + 1> widths{};
  std::array<uint32_t, kMaxLevels + 1> radix{};
  // Cross-level entries (format 1.2), entries null without.
  CrossEntries cross;
};

class Cursor {
 public:
  static constexpr bool kTransforms = true;

  Cursor(const NodeBytes* b, int levels) : b_(b), levels_(levels) {}

  int levels() const { return levels_; }
  NodeRef root() const {
    return NodeRef{b_->base[static_cast<size_t>(levels_)], NodeTransform::identity()};
  }

  /// The height whose range holds the node at byte `at`, reached at height
  /// h: h, or in a file merged across levels a greater one (the node is
  /// read truncated); 0 when none.
  int storedHeight(uint64_t at, int h) const {
    const size_t hs = static_cast<size_t>(h);
    if (at >= b_->base[hs] && at < b_->end[hs]) return h;
    if (b_->cross.entries == nullptr) return 0;
    for (int g = h + 1; g <= levels_; ++g) {
      if (at >= b_->base[static_cast<size_t>(g)] && at < b_->end[static_cast<size_t>(g)]) return g;
    }
    return 0;
  }

  /// The stored child mask of the node at byte `n.node` reached at height
  /// `h` (>= 3), or 0 when the node is not inside a height's range.
  uint8_t mask(NodeRef n, int h) const {
    const int g = storedHeight(n.node, h);
    if (g <= kLeafHeight) return 0;
    const size_t gs = static_cast<size_t>(g);
    const uint64_t at = n.node;
    if (b_->end[gs] - at < kHeaderBytes) return 0;
    const uint16_t header = loadLE16(b_->bytes + at);
    if (nodeBytes(header, b_->widths[gs]) > b_->end[gs] - at) return 0;
    return maskOf(header);
  }

  /// The child at stored `octant` of the node `n` reached at height `h`
  /// (whose mask mask(n, h) returned, non-zero), with its transform
  /// composed; false when the pointer does not reach inside height h - 1 or,
  /// through a cross-level entry, a greater height.
  bool child(NodeRef n, int h, uint8_t /*mask*/, int octant, NodeRef* out) const {
    // mask() placed the node; only a file merged across levels may hold it
    // at another height than h.
    const int g = b_->cross.entries == nullptr ? h : storedHeight(n.node, h);
    if (g <= kLeafHeight) return false;
    const size_t hs = static_cast<size_t>(g);
    const uint8_t* node = b_->bytes + n.node;
    const uint16_t header = loadLE16(node);
    const int code = codeOf(header, octant);
    const Widths w = b_->widths[hs];
    const uint8_t* p = node + pointerAt(header, octant, w);
    uint64_t target;
    uint32_t t;
    if (code == kCodeTable) {
      if (*p >= b_->tableCount[hs]) return false;
      const uint8_t* e = b_->bytes + b_->table[hs] + uint64_t{kEntrySize} * *p;
      target = loadLE32(e + kEntryTargetAt);
      t = e[kEntryTransformAt];
    } else {
      const uint64_t v = loadLE(p, code == kCodeShort ? w.w2 : w.w3);
      const uint32_t radix = b_->radix[hs];
      if (radix == kRadixTransforms) {
        target = v / kRadixTransforms;
        t = static_cast<uint32_t>(v % kRadixTransforms);
      } else {
        target = v;
        t = 0;
      }
    }
    if (t >= static_cast<uint32_t>(NodeTransform::kCount)) return false;
    size_t below = hs - 1;
    const uint64_t span = b_->end[below] - b_->base[below];
    const uint64_t extent = g - 1 == kLeafHeight ? span / kLeafBytes : span;
    if (target < extent) {
      if (g - 1 == kLeafHeight) target *= kLeafBytes;
    } else {
      // A cross-level entry of a height >= g.
      const CrossEntries& x = b_->cross;
      if (x.entries == nullptr || target - extent >= x.usableAt(g)) return false;
      const uint64_t j = target - extent;
      below = static_cast<size_t>(x.heightOf(j, levels_));
      target = x.offset(j);
      if (target >= b_->end[below] - b_->base[below]) return false;
    }
    *out = NodeRef{b_->base[below] + target,
                   n.transform.compose(NodeTransform::fromIndex(static_cast<int>(t)))};
    return true;
  }

  /// The stored word of a leaf reached by child(): a leaf's, or in a file
  /// merged across levels an interior node's truncated to a brick (byte o
  /// the occupancy of its child o).
  uint64_t leaf(NodeRef n) const {
    if (b_->cross.entries == nullptr || n.node >= b_->base[kLeafHeight]) {
      return loadLE64(b_->bytes + n.node);
    }
    const NodeRef x{n.node, NodeTransform::identity()};
    const uint8_t m = mask(x, kLeafHeight + 1);
    uint64_t word = 0;
    for (int o = 0; o < 8; ++o) {
      NodeRef c;
      if (!(m >> o & 1) || !child(x, kLeafHeight + 1, m, o, &c)) continue;
      const uint8_t occ = c.node >= b_->base[kLeafHeight]
                              ? leafOccupancy(loadLE64(b_->bytes + c.node))
                              : mask(c, kLeafHeight + 1);
      word |= uint64_t{c.transform.mask(occ)} << (8 * o);
    }
    return word;
  }

 private:
  const NodeBytes* b_;
  int levels_;
};

}  // namespace lsvdag::detail::compact
