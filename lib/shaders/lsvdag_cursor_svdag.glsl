// The svdag cursor (lib/src/format/svdag/cursor.h): NODE words, a header
// word (child mask in bits 0-7) then one absolute word offset per child in
// increasing octant order; a leaf is two words, the low half first. A
// reference is the node's word offset; the encoding has no transforms.
// Every read is checked against its height's range [begin, end) first, so
// hostile words give wrong answers, never a read outside the heights.

#define LSVDAG_TRANSFORMS 0

uint cursorRoot() { return levelRows[params.levels].range.x; }

// The stored child mask of the node at word `node` of height h, or 0 when
// the node is not inside the height's range.
uint cursorMask(uint node, int h) {
  const uint b = levelRows[h].range.x, e = levelRows[h].range.y;
  if (node < b || node >= e) return 0u;
  const uint m = nodeWords[node] & 0xFFu;
  if (1u + uint(bitCount(m)) > e - node) return 0u;
  return m;
}

// The child at stored octant `octant` (set in `storedMask`) of node `node`
// of height h; false when the pointer is not inside height h - 1.
bool cursorChild(uint node, uint transform, int h, uint storedMask, uint octant, out uint child,
                 out uint childTransform) {
  const uint p = nodeWords[node + 1u + uint(bitCount(storedMask & ((1u << octant) - 1u)))];
  const int below = h - 1;
  const uint b = levelRows[below].range.x, e = levelRows[below].range.y;
  child = p;
  childTransform = 0u;
  if (p < b || p >= e) return false;
  if (below == kLeafHeight && e - p < 2u) return false;
  return true;
}

// The stored leaf word of a leaf reached by cursorChild().
uint64_t cursorLeaf(uint node) {
  return uint64_t(nodeWords[node]) | uint64_t(nodeWords[node + 1u]) << 32;
}
