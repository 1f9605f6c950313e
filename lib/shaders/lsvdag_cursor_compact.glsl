// The compact cursor (lib/src/format/compact/cursor.h): XNOD bytes. An
// interior height starts with its head (radix, W2, W3, table count) and
// pointer table; a node is a 16-bit header (2 bits per octant: 0 none,
// 1 table index, 2 a W2-byte pointer, 3 a W3-byte pointer) and its pointers
// in increasing octant order; a leaf is 8 bytes. A direct pointer is
// target * radix + transform; a target at or past the extent of height
// h - 1 is an XCRL entry (the cross-level encodings). A reference is the
// node's byte offset in the section and a transform index.
//
// Before including, define LSVDAG_TRANSFORMS (0 or 1: radix 48) and
// LSVDAG_CROSS (0 or 1: XCRL entries).

uint cursorRoot() { return levelRows[params.levels].range.x; }

// Bytes of the pointers whose codes are in `codes` (a header masked to
// some octants): table indices 1 byte, short W2, long W3.
uint pointerBytes(uint codes, uint w2, uint w3) {
  const uint low = codes & 0x5555u, high = (codes >> 1) & 0x5555u;
  return uint(bitCount(low & ~high)) + w2 * uint(bitCount(high & ~low)) +
         w3 * uint(bitCount(low & high));
}

// Offset from the header of octant o's pointer.
uint pointerAt(uint header, uint o, uint w2, uint w3) {
  return 2u + pointerBytes(header & ((1u << (2u * o)) - 1u), w2, w3);
}

// The child mask of a header: bit o where octant o's code is not 0.
uint headerMask(uint header) {
  uint m = (header | header >> 1) & 0x5555u;
  m = (m | m >> 1) & 0x3333u;
  m = (m | m >> 2) & 0x0F0Fu;
  return (m | m >> 4) & 0x00FFu;
}

// The height whose range holds the node at byte `at`, reached at height h:
// h, or with XCRL a greater one (read truncated); 0 when none.
int storedHeight(uint at, int h) {
  if (at >= levelRows[h].range.x && at < levelRows[h].range.y) return h;
#if LSVDAG_CROSS
  for (int g = h + 1; g <= params.levels; ++g) {
    if (at >= levelRows[g].range.x && at < levelRows[g].range.y) return g;
  }
#endif
  return 0;
}

// The stored child mask of the node at byte `node` reached at height h
// (>= 3), or 0 when it is not inside a height's range.
uint cursorMask(uint node, int h) {
  const int g = storedHeight(node, h);
  if (g <= kLeafHeight) return 0u;
  const uint e = levelRows[g].range.y;
  if (e - node < 2u) return 0u;
  const uint header = nodeLoad16(node);
  const uvec4 w = levelRows[g].widths;
  if (pointerAt(header, 8u, w.x, w.y) > e - node) return 0u;
  return headerMask(header);
}

// The child at stored octant `octant` of the node reached at height h, with
// its transform composed; false when the pointer does not reach inside
// height h - 1 or, through an XCRL entry, a greater height.
bool cursorChild(uint node, uint transform, int h, uint storedMask, uint octant, out uint child,
                 out uint childTransform) {
  child = 0u;
  childTransform = 0u;
#if LSVDAG_CROSS
  const int g = storedHeight(node, h);
#else
  const int g = h;
#endif
  if (g <= kLeafHeight) return false;
  const uvec4 range = levelRows[g].range;
  const uvec4 w = levelRows[g].widths;
  const uint header = nodeLoad16(node);
  const uint code = (header >> (2u * octant)) & 3u;
  const uint p = node + pointerAt(header, octant, w.x, w.y);
  uint64_t target;
  uint t;
  if (code == 1u) {
    const uint index = nodeByte(p);
    if (index >= range.w) return false;
    const uint entry = range.z + 8u * index;
    target = uint64_t(nodeLoad32(entry));
    t = nodeByte(entry + 4u);
  } else {
    // A little-endian value of n (1..5) bytes: target * radix + transform.
    const uint n = code == 2u ? w.x : w.y;
    const uint word = nodeLoad32(p);
    const uint low = n >= 4u ? word : word & ((1u << (8u * n)) - 1u);
    const uint high = n == 5u ? nodeByte(p + 4u) : 0u;
    if (w.z == 48u) {
      // (high * 2^32 + low) / 48 in 32-bit arithmetic: 2^32 = 48 * 89478485 + 16.
      const uint rest = high * 16u + low % 48u;
      target = uint64_t(high) * 89478485ul + uint64_t(low / 48u + rest / 48u);
      t = rest % 48u;
    } else {
      target = uint64_t(low) | uint64_t(high) << 32;
      t = 0u;
    }
  }
  if (t >= 48u) return false;
  int below = g - 1;
  const uint span = levelRows[below].range.y - levelRows[below].range.x;
  const uint extent = below == kLeafHeight ? span / 8u : span;
  if (target < uint64_t(extent)) {
    if (below == kLeafHeight) target *= 8ul;
  } else {
#if LSVDAG_CROSS
    const uint64_t j = target - uint64_t(extent);
    if (j >= uint64_t(levelRows[g].widths.w + levelRows[g].extra.x)) return false;
    below = 0;
    for (int k = params.levels; k > kLeafHeight; --k) {
      if (j < uint64_t(levelRows[k].widths.w + levelRows[k].extra.x)) {
        below = k;
        break;
      }
    }
    if (below == 0) return false;
    target = uint64_t(crossEntries[uint(j)]);
    if (target >= uint64_t(levelRows[below].range.y - levelRows[below].range.x)) return false;
#else
    return false;
#endif
  }
  child = levelRows[below].range.x + uint(target);
#if LSVDAG_TRANSFORMS
  childTransform = composeTransforms(transform, t);
#else
  childTransform = 0u;
#endif
  return true;
}

// The occupancy of a leaf word as a child mask.
uint leafOccupancy(uint64_t w) {
  uint m = 0u;
  for (uint b = 0u; b < 8u; ++b) {
    if ((uint(w >> (8u * b)) & 0xFFu) != 0u) m |= 1u << b;
  }
  return m;
}

// The stored word of a leaf reached by cursorChild(): a leaf's, or with
// XCRL an interior node's truncated to a brick (byte o: the occupancy of
// its child o).
uint64_t cursorLeaf(uint node) {
#if LSVDAG_CROSS
  if (node < levelRows[kLeafHeight].range.x) {
    const uint m = cursorMask(node, kLeafHeight + 1);
    uint64_t word = 0ul;
    for (uint o = 0u; o < 8u; ++o) {
      uint c, ct;
      if (((m >> o) & 1u) == 0u || !cursorChild(node, 0u, kLeafHeight + 1, m, o, c, ct)) continue;
      const uint occ = c >= levelRows[kLeafHeight].range.x ? leafOccupancy(nodeLoad64Aligned(c))
                                                           : cursorMask(c, kLeafHeight + 1);
      word |= uint64_t(transformMask(ct, occ)) << (8u * o);
    }
    return word;
  }
#endif
  return nodeLoad64Aligned(node);
}
