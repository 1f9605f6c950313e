// liblsvdag GPU traversal: what every encoding's shader shares. The buffers
// an engine binds, the level table, the ray and hit layouts, and the 48
// symmetries of the cube (lib/src/core/node_transform.h). docs/gpu.md
// describes each binding; the C++ host is lib/src/gpu/ray_caster.cpp.
//
// Needs shaderFloat64 (the walk's arithmetic is in double precision, so its
// hits equal DagView::castRay's) and shaderInt64 (leaf words and pointers).
#extension GL_ARB_gpu_shader_int64 : require

// The node section's bytes as they are in the file (NODE for svdag, XNOD
// for the compact encodings), read as little-endian 32-bit words.
layout(std430, set = 0, binding = 0) readonly buffer LsvdagNodes { uint nodeWords[]; };
// The XCRL section's cross-level entries (u32 byte offsets, one per entry);
// one unused word for the encodings without.
layout(std430, set = 0, binding = 1) readonly buffer LsvdagCross { uint crossEntries[]; };

// One row per height h (index h, 0..20), from the level table (LVLS, XLVL)
// and, for the compact encodings, each height's head and XCRL counts:
//   range  = (begin, end, table, tableCount)  svdag: word offsets of the
//            height's nodes [begin, end); compact: byte offsets of its first
//            node (after head and table) and of its end, of its pointer
//            table, and the table's entry count
//   widths = (W2, W3, radix, crossFrom)       compact: pointer widths, 1 or 48,
//            the first XCRL entry of height h
//   extra  = (crossInHeight, 0, 0, 0)         XCRL entries of height h
// A height the view does not serve has an empty range.
struct LsvdagLevel {
  uvec4 range;
  uvec4 widths;
  uvec4 extra;
};
layout(std140, set = 0, binding = 2) uniform LsvdagLevels { LsvdagLevel levelRows[21]; };

// lsvdag::Ray, 80 bytes: origin, direction, [tMin, tMax], the cone.
struct LsvdagRay {
  double origin[3];
  double direction[3];
  double tMin;
  double tMax;
  double coneWidth;
  double coneSpread;
};
layout(std430, set = 0, binding = 3) readonly buffer LsvdagRays { LsvdagRay rays[]; };

// A hit, 32 bytes: t, the cell (in cells of its lod), flags, the node.
//   flags bit 0 hit, bit 1 corrupt, bit 2 shadowed, bits 4-5 the normal's
//   axis + 1 (0: no normal), bit 6 the normal is negative, bits 8-15 lod
//   node  the stored node of height nodeHeight holding the cell (a word or
//         byte offset, as DagView::nodeAt names it), 0xFFFFFFFF for none
struct LsvdagHit {
  double t;
  uint cell[3];
  uint flags;
  uint node;
  uint reserved;
};
layout(std430, set = 0, binding = 4) writeonly buffer LsvdagHits { LsvdagHit hits[]; };

layout(push_constant) uniform LsvdagParams {
  double toLight[3];  // with shadows: towards the light, voxel coordinates
  uint rayCount;
  int lod;            // the cast's level of detail, finestLod..levels
  int levels;
  uint voxels;        // 0: the scene is empty
  int nodeHeight;     // the height of LsvdagHit.node, -1 for none (one the
                      // view serves, >= lod)
  uint shadows;       // 1: a shadow ray per hit
  uint crossCount;    // XCRL entries in all (cross-level encodings)
} params;

const uint kNoNode = 0xFFFFFFFFu;
const int kLeafHeight = 2;

// ---------------------------------------------------------------------------
// The 48 symmetries: index 8 * permutation + reflections (bit a reflects
// output axis a). The permutations, in order, (x y z) (x z y) (y x z)
// (y z x) (z x y) (z y x), give the source axes (s0, s1, s2) of output x, y,
// z: permutation = 2 * s0 + (s1 > s2). Arithmetic only: no tables, which a
// GPU would read per lane.

uvec3 sourceAxes(uint t) {
  const uint p = t >> 3;
  const uint s0 = p >> 1;
  const uint lo = s0 == 0u ? 1u : 0u, hi = s0 == 2u ? 1u : 2u;
  return (p & 1u) != 0u ? uvec3(s0, hi, lo) : uvec3(s0, lo, hi);
}

uint permutationIndex(uvec3 s) { return 2u * s.x + (s.y > s.z ? 1u : 0u); }

// Where octant o of a cube goes under t.
uint transformOctant(uint t, uint o) {
  const uvec3 s = sourceAxes(t);
  return (((o >> s.x) & 1u) | ((o >> s.y) & 1u) << 1 | ((o >> s.z) & 1u) << 2) ^ (t & 7u);
}

// The octant map of t: 3 bits per octant, octant o's image at bits 3o.
uint octantMap(uint t) {
  uint map = 0u;
  for (uint o = 0u; o < 8u; ++o) map |= transformOctant(t, o) << (3u * o);
  return map;
}

// A child mask with every octant moved by the octant map.
uint mapMask(uint map, uint m) {
  uint result = 0u;
  for (uint o = 0u; o < 8u; ++o) {
    if (((m >> o) & 1u) != 0u) result |= 1u << ((map >> (3u * o)) & 7u);
  }
  return result;
}

uint transformMask(uint t, uint m) { return t == 0u ? m : mapMask(octantMap(t), m); }

// A leaf word (a 4^3 brick) under t: block b goes to block t(b), its voxels
// moved as a mask.
uint64_t transformLeaf(uint t, uint64_t w) {
  if (t == 0u) return w;
  const uint map = octantMap(t);
  uint64_t result = 0ul;
  for (uint b = 0u; b < 8u; ++b) {
    const uint block = uint(w >> (8u * b)) & 0xFFu;
    if (block != 0u) result |= uint64_t(mapMask(map, block)) << (8u * ((map >> (3u * b)) & 7u));
  }
  return result;
}

// a ∘ b: b first, then a.
uint composeTransforms(uint a, uint b) {
  if (b == 0u) return a;
  const uvec3 sa = sourceAxes(a), sb = sourceAxes(b);
  uint reflections = 0u;
  for (uint k = 0u; k < 3u; ++k) reflections |= (((a >> k) & 1u) ^ ((b >> sa[k]) & 1u)) << k;
  return 8u * permutationIndex(uvec3(sb[sa.x], sb[sa.y], sb[sa.z])) + reflections;
}

uint inverseTransform(uint t) {
  const uvec3 s = sourceAxes(t);
  // inv[s[a]] = a
  const uvec3 inv = uvec3(s.x == 0u ? 0u : s.y == 0u ? 1u : 2u, s.x == 1u ? 0u : s.y == 1u ? 1u : 2u,
                          s.x == 2u ? 0u : s.y == 2u ? 1u : 2u);
  const uint reflections = ((t >> inv.x) & 1u) | ((t >> inv.y) & 1u) << 1 | ((t >> inv.z) & 1u) << 2;
  return 8u * permutationIndex(inv) + reflections;
}

// ---------------------------------------------------------------------------
// Little-endian reads from the node words.

uint nodeByte(uint at) { return (nodeWords[at >> 2] >> (8u * (at & 3u))) & 0xFFu; }
// Four bytes from any offset (the host pads the buffer by a word).
uint nodeLoad32(uint at) {
  const uint w = at >> 2, shift = 8u * (at & 3u);
  const uint low = nodeWords[w];
  return shift == 0u ? low : low >> shift | nodeWords[w + 1u] << (32u - shift);
}
uint nodeLoad16(uint at) { return nodeLoad32(at) & 0xFFFFu; }
// A 4-byte aligned 64-bit value (leaf words sit at multiples of 4 bytes).
uint64_t nodeLoad64Aligned(uint at) {
  return uint64_t(nodeWords[at >> 2]) | uint64_t(nodeWords[(at >> 2) + 1u]) << 32;
}
