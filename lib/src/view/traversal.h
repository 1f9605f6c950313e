// The view's point, box and ray traversals, written once over a node cursor
// (dag/cursor.h: root(), mask(), child(), leaf()) and instantiated for each
// cursor the view serves from: the svdag words (format/svdag/cursor.h) and an
// in-memory Dag (dag/cursor.h). docs/architecture.md §Read-only view.
//
// A cursor's references are (node, transform). The traversals work in scene
// coordinates and apply each reference's transform: the child at octant o of
// the cube of (n, T) is the stored child at octant T⁻¹(o), and a leaf's word
// is T applied to the stored word. A cursor whose references are always the
// identity says so with kTransforms = false, and that work is compiled out.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/bits.h"
#include "core/node_transform.h"
#include "lsvdag/dag.h"
#include "lsvdag/view.h"

namespace lsvdag::detail {

/// What the traversals need to know of a scene besides its nodes.
struct SceneShape {
  int levels = 0;
  uint64_t voxels = 0;  // 0: the scene is empty (no root)
};

// The reference's transform applied, compiled out for cursors without transforms.
template <class Cursor>
inline int storedOctant(NodeRef n, int octant) {
  if constexpr (Cursor::kTransforms) return n.transform.inverse().octant(octant);
  return octant;
}
template <class Cursor>
inline uint8_t sceneMask(NodeRef n, uint8_t storedMask) {
  if constexpr (Cursor::kTransforms) return n.transform.mask(storedMask);
  return storedMask;
}
template <class Cursor>
inline uint64_t sceneLeaf(NodeRef n, uint64_t storedLeaf) {
  if constexpr (Cursor::kTransforms) return n.transform.leaf(storedLeaf);
  return storedLeaf;
}

// The key of a memo of walks over subtrees: (node, height, transform); a
// node handle (a word or byte offset in a section of at most 2^34 bytes) is
// below 2^36.
inline uint64_t memoKey(NodeRef n, int h) {
  return n.node | uint64_t{static_cast<uint32_t>(h)} << 36 |
         uint64_t{static_cast<uint32_t>(n.transform.index())} << 44;
}

inline int octantOf(uint32_t x, uint32_t y, uint32_t z, int bit) {
  return static_cast<int>((x >> bit & 1) | (y >> bit & 1) << 1 | (z >> bit & 1) << 2);
}

// ---------------------------------------------------------------------------
// Points

/// Whether the cell at lod H (finest lod <= H < levels) holding voxel
/// (x, y, z), inside the scene, is solid.
template <class Cursor>
bool containsCell(const Cursor& cur, int levels, uint32_t x, uint32_t y, uint32_t z, int H) {
  NodeRef n = cur.root();
  for (int h = levels;; --h) {
    const uint8_t m = cur.mask(n, h);
    const int s = h - 1;
    const int octant = storedOctant<Cursor>(n, octantOf(x, y, z, s));
    if (!(m >> octant & 1)) return false;
    if (s == H) return true;
    NodeRef c;
    if (!cur.child(n, h, m, octant, &c)) return false;
    if (s == kLeafHeight) {
      const uint64_t leaf = sceneLeaf<Cursor>(c, cur.leaf(c));
      if (H == 1) return (leaf >> (8 * octantOf(x, y, z, 1)) & 0xFFu) != 0;
      return (leaf >> leafBit(x & 3, y & 3, z & 3) & 1) != 0;
    }
    n = c;
  }
}

// ---------------------------------------------------------------------------
// Boxes

/// Cells at lod H in a leaf word (H = 0: voxels, H = 1: non-empty 2³ blocks).
inline uint64_t leafCells(uint64_t leaf, int H) {
  if (H == 0) return static_cast<uint64_t>(popcount64(leaf));
  uint64_t n = 0;
  for (int b = 0; b < 8; ++b) n += (leaf >> (8 * b) & 0xFFu) != 0;
  return n;
}

/// One countInBox() or forEachInBox() call; visit is null when counting.
template <class Cursor>
class BoxWalk {
 public:
  using Visit = std::function<void(const std::array<uint32_t, 3>&)>;
  BoxWalk(const Cursor& cur, SceneShape scene, int H, const std::array<uint32_t, 3>& lo,
          const std::array<uint32_t, 3>& hi, const Visit* visit)
      : cur_(cur), scene_(scene), H_(H), lo_(lo), hi_(hi), visit_(visit) {}

  void run() {
    const uint32_t side = 1u << scene_.levels;
    for (int a = 0; a < 3; ++a) {
      hi_[a] = std::min(hi_[a], side);
      if (lo_[a] >= hi_[a]) return;
    }
    if (H_ >= scene_.levels) {
      if (scene_.voxels > 0) emit(0, 0, 0);
      return;
    }
    interior(cur_.root(), scene_.levels, 0, 0, 0);
  }

  uint64_t count() const { return count_; }

 private:
  bool overlaps(uint32_t x, uint32_t y, uint32_t z, uint32_t size) const {
    return x < hi_[0] && y < hi_[1] && z < hi_[2] && x + size > lo_[0] && y + size > lo_[1] &&
           z + size > lo_[2];
  }
  bool inside(uint32_t x, uint32_t y, uint32_t z, uint32_t size) const {
    return x >= lo_[0] && y >= lo_[1] && z >= lo_[2] && x + size <= hi_[0] && y + size <= hi_[1] &&
           z + size <= hi_[2];
  }
  void emit(uint32_t x, uint32_t y, uint32_t z) {
    if (visit_ == nullptr) {
      ++count_;
    } else {
      (*visit_)({x >> H_, y >> H_, z >> H_});
    }
  }

  // Cells at lod H in the subtree of the existing node `n` of height h > H.
  // A transform permutes the cells of a subtree, so the count is that of the
  // stored node. Shared subtrees are counted once per call; nodes less than
  // four heights above the lod (at most 8^3 nodes below each) are counted
  // again instead: they are the most numerous, and the memo stays far smaller
  // than the DAG.
  uint64_t subtreeCells(NodeRef n, int h) {
    const bool memoised = h >= H_ + 4;
    const uint64_t key = memoKey(n, h);
    if (memoised) {
      const auto found = memo_.find(key);
      if (found != memo_.end()) return found->second;
    }
    const uint8_t m = cur_.mask(n, h);
    uint64_t cells = 0;
    if (h - 1 == H_) {
      cells = static_cast<uint64_t>(popcount8(m));
    } else {
      for (int o = 0; o < 8; ++o) {
        NodeRef c;
        if (!(m >> o & 1) || !cur_.child(n, h, m, o, &c)) continue;
        cells += h - 1 == kLeafHeight ? leafCells(cur_.leaf(c), H_) : subtreeCells(c, h - 1);
      }
    }
    if (memoised) memo_.emplace(key, cells);
    return cells;
  }

  // An existing interior node of height h > H at voxel corner (x, y, z).
  void interior(NodeRef n, int h, uint32_t x, uint32_t y, uint32_t z) {
    if (visit_ == nullptr && inside(x, y, z, 1u << h)) {
      count_ += subtreeCells(n, h);
      return;
    }
    const uint8_t m = cur_.mask(n, h);
    const uint32_t half = 1u << (h - 1);
    for (int o = 0; o < 8; ++o) {  // octants of the scene, in Morton order
      const int stored = storedOctant<Cursor>(n, o);
      if (!(m >> stored & 1)) continue;
      const uint32_t cx = x + (o & 1 ? half : 0), cy = y + (o & 2 ? half : 0),
                     cz = z + (o & 4 ? half : 0);
      if (!overlaps(cx, cy, cz, half)) continue;
      if (h - 1 == H_) {
        emit(cx, cy, cz);
        continue;
      }
      NodeRef c;
      if (!cur_.child(n, h, m, stored, &c)) continue;
      if (h - 1 == kLeafHeight) {
        leaf(sceneLeaf<Cursor>(c, cur_.leaf(c)), cx, cy, cz);
      } else {
        interior(c, h - 1, cx, cy, cz);
      }
    }
  }

  // A leaf word at voxel corner (x, y, z), for H = 0 or 1; bit order is Morton order.
  void leaf(uint64_t w, uint32_t x, uint32_t y, uint32_t z) {
    for (int b = 0; b < 8; ++b) {
      const uint32_t block = static_cast<uint32_t>(w >> (8 * b) & 0xFFu);
      if (block == 0) continue;
      const uint32_t bx = x + (b & 1 ? 2 : 0), by = y + (b & 2 ? 2 : 0), bz = z + (b & 4 ? 2 : 0);
      if (!overlaps(bx, by, bz, 2)) continue;
      if (H_ == 1) {
        emit(bx, by, bz);
        continue;
      }
      for (int o = 0; o < 8; ++o) {
        if (!(block >> o & 1)) continue;
        const uint32_t vx = bx + (o & 1), vy = by + (o >> 1 & 1), vz = bz + (o >> 2 & 1);
        if (overlaps(vx, vy, vz, 1)) emit(vx, vy, vz);
      }
    }
  }

  const Cursor& cur_;
  const SceneShape scene_;
  const int H_;
  std::array<uint32_t, 3> lo_, hi_;
  const Visit* visit_;
  uint64_t count_ = 0;
  std::unordered_map<uint64_t, uint64_t> memo_;  // cells per reference, for this call only
};

// ---------------------------------------------------------------------------
// Nodes

/// The stored node of height H (kLeafHeight <= H <= levels) whose cube holds
/// voxel (x, y, z) inside the scene of a non-empty view; kNoNode when the
/// cube is empty.
template <class Cursor>
uint64_t nodeAtHeight(const Cursor& cur, int levels, uint32_t x, uint32_t y, uint32_t z, int H) {
  NodeRef n = cur.root();
  for (int h = levels; h > H; --h) {
    const uint8_t m = cur.mask(n, h);
    const int octant = storedOctant<Cursor>(n, octantOf(x, y, z, h - 1));
    NodeRef c;
    if (!(m >> octant & 1) || !cur.child(n, h, m, octant, &c)) return kNoNode;
    n = c;
  }
  return n.node;
}

/// The effective reference counts of the stored nodes of height H
/// (kLeafHeight <= H <= levels) of a non-empty view, sorted by node: height
/// by height from the root, the distinct nodes of one height with their
/// counts give the references to the next. A reference's transform does not
/// change which stored node it names, so the walk reads stored masks only.
template <class Cursor>
std::vector<NodeCount> referenceCountsAt(const Cursor& cur, int levels, int H) {
  std::vector<NodeCount> here = {{cur.root().node, 1}}, below;
  for (int h = levels; h > H; --h) {
    below.clear();
    for (const NodeCount& p : here) {
      const NodeRef n{p.node, NodeTransform::identity()};
      const uint8_t m = cur.mask(n, h);
      for (int o = 0; o < 8; ++o) {
        NodeRef c;
        if ((m >> o & 1) && cur.child(n, h, m, o, &c)) below.push_back({c.node, p.count});
      }
    }
    std::sort(below.begin(), below.end(),
              [](const NodeCount& a, const NodeCount& b) { return a.node < b.node; });
    size_t out = 0;
    for (size_t i = 0; i < below.size(); ++i) {
      if (out > 0 && below[out - 1].node == below[i].node) {
        below[out - 1].count += below[i].count;
      } else {
        below[out++] = below[i];
      }
    }
    below.resize(out);
    std::swap(here, below);
  }
  return here;
}

/// One DagView::occupiedBox() call at lod H < levels: the box of each
/// subtree, in the scene's orientation and relative to its cube's corner.
template <class Cursor>
class BoundsWalk {
 public:
  struct Box {
    std::array<uint32_t, 3> lo, hi;  // empty: lo > hi
  };

  BoundsWalk(const Cursor& cur, int levels, int H) : cur_(cur), levels_(levels), H_(H) {}

  Box run() { return interior(cur_.root(), levels_); }

  static Box empty() { return {{UINT32_MAX, UINT32_MAX, UINT32_MAX}, {0, 0, 0}}; }

 private:
  static void grow(Box& b, const Box& part, uint32_t x, uint32_t y, uint32_t z) {
    if (part.lo[0] > part.hi[0]) return;
    const uint32_t at[3] = {x, y, z};
    for (int a = 0; a < 3; ++a) {
      b.lo[a] = std::min(b.lo[a], at[a] + part.lo[a]);
      b.hi[a] = std::max(b.hi[a], at[a] + part.hi[a]);
    }
  }

  // The bits of a leaf word whose voxel has coordinate c along axis a.
  static constexpr std::array<std::array<uint64_t, 4>, 3> kSlices = [] {
    std::array<std::array<uint64_t, 4>, 3> m{};
    for (int bit = 0; bit < 64; ++bit) {
      const int b = bit >> 3, o = bit & 7;
      const int at[3] = {2 * (b & 1) + (o & 1), 2 * (b >> 1 & 1) + (o >> 1 & 1),
                         2 * (b >> 2 & 1) + (o >> 2 & 1)};
      for (int a = 0; a < 3; ++a) m[a][at[a]] |= uint64_t{1} << bit;
    }
    return m;
  }();

  // The solid cells at lod H (0 or 1) of a non-empty leaf word in scene
  // orientation: per axis the first and the last slice holding a voxel
  // (whole 2x2x2 blocks at lod 1).
  Box leaf(uint64_t w) const {
    Box b = empty();
    if (w == 0) return b;
    for (int a = 0; a < 3; ++a) {
      uint32_t lo = 0, hi = 4;
      while (!(w & kSlices[a][lo])) ++lo;
      while (!(w & kSlices[a][hi - 1])) --hi;
      if (H_ == 1) {
        lo &= ~1u;
        hi = (hi + 1) & ~1u;
      }
      b.lo[a] = lo;
      b.hi[a] = hi;
    }
    return b;
  }

  // The existing interior node `n` of height h > H.
  Box interior(NodeRef n, int h) {
    const bool memoised = h >= H_ + 4;
    const uint64_t key = memoKey(n, h);
    if (memoised) {
      const auto found = memo_.find(key);
      if (found != memo_.end()) return found->second;
    }
    Box b = empty();
    const uint8_t m = cur_.mask(n, h);
    const uint32_t half = 1u << (h - 1);
    for (int o = 0; o < 8; ++o) {  // octants of the scene
      const int stored = storedOctant<Cursor>(n, o);
      if (!(m >> stored & 1)) continue;
      const uint32_t cx = o & 1 ? half : 0, cy = o & 2 ? half : 0, cz = o & 4 ? half : 0;
      if (h - 1 == H_) {
        grow(b, {{0, 0, 0}, {half, half, half}}, cx, cy, cz);
        continue;
      }
      NodeRef c;
      if (!cur_.child(n, h, m, stored, &c)) continue;
      grow(b, h - 1 == kLeafHeight ? leaf(sceneLeaf<Cursor>(c, cur_.leaf(c))) : interior(c, h - 1),
           cx, cy, cz);
    }
    if (memoised) memo_.emplace(key, b);
    return b;
  }

  const Cursor& cur_;
  const int levels_;
  const int H_;
  std::unordered_map<uint64_t, Box> memo_;  // boxes per reference, for this call only
};

// ---------------------------------------------------------------------------
// Rays

namespace ray {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The t-interval of the ray inside [lo, hi) along one axis.
struct Slab {
  double enter;
  double exit;
};

inline Slab slabOf(double o, double d, double lo, double hi) {
  if (d == 0.0) return (o >= lo && o < hi) ? Slab{-kInf, kInf} : Slab{kInf, -kInf};
  const double a = (lo - o) / d;
  const double b = (hi - o) / d;
  return d > 0.0 ? Slab{a, b} : Slab{b, a};
}

// A cube on the traversal stack. `payload` is the node's handle (height >=
// 3), its stored leaf word (height 2: turned by `transform` when the leaf is
// visited, so the many leaves pushed but never visited cost nothing) or its
// block mask (height 1); a cube of the level of detail itself is a solid
// cell. Trivial, so the stack costs nothing to set up.
struct Item {
  uint64_t payload;
  double enter;  // t where the ray enters the cube (not clipped to tMin)
  uint32_t x, y, z;
  int height;
  int axis;           // the axis of the entry face
  uint8_t transform;  // NodeTransform::index() of the reference, for height >= 2
};

struct Candidate {
  double from;  // max(enter, tMin): the sort key
  double enter;
  int octant;
  int axis;
};

// At most 7 siblings left per height plus the children of the deepest cube.
constexpr int kStackSize = 8 * (kMaxLevels + 2);

}  // namespace ray

/// The first solid cell at lod H (finest lod <= H <= levels) along `r`, or
/// at a coarser lod where the ray's cone stops it: a stack-based
/// front-to-back walk, children sorted by entry t, down to 2×2×2 blocks and
/// voxels inside the leaf words. The GPU traversal (shaders/lsvdag_ray.glsl)
/// is this walk with the same operations in the same order.
template <class Cursor>
RayHit castRay(const Cursor& cur, SceneShape scene, const Ray& r, int H) {
  using ray::Candidate;
  using ray::Item;
  using ray::kInf;
  using ray::Slab;
  using ray::slabOf;
  RayHit result;
  const double tMin = r.tMin, tMax = r.tMax;
  const double* o = r.origin.data();
  const double* d = r.direction.data();
  // Whether the cube with slabs s[0..2] meets the ray within [tMin, tMax];
  // sets its entry t and entry axis.
  auto meets = [&](const Slab* s, double* enter, int* axis) {
    double t0 = s[0].enter, t1 = s[0].exit;
    int a = 0;
    for (int k = 1; k < 3; ++k) {
      if (s[k].enter > t0) {
        t0 = s[k].enter;
        a = k;
      }
      t1 = std::min(t1, s[k].exit);
    }
    *enter = t0;
    *axis = a;
    return t0 < t1 && t1 > tMin && std::max(t0, tMin) <= std::min(t1, tMax);
  };

  Item stack[ray::kStackSize];
  int top = 0;
  // The transform is stored only for cursors that have them.
  auto push = [&stack, &top](uint64_t payload, double enter, uint32_t x, uint32_t y, uint32_t z,
                             int height, int axis, uint8_t transform) {
    Item& item = stack[top++];
    item.payload = payload;
    item.enter = enter;
    item.x = x;
    item.y = y;
    item.z = z;
    item.height = height;
    item.axis = axis;
    if constexpr (Cursor::kTransforms) item.transform = transform;
    static_cast<void>(transform);
  };
  {
    const double side = static_cast<double>(uint64_t{1} << scene.levels);
    const Slab s[3] = {slabOf(o[0], d[0], 0.0, side), slabOf(o[1], d[1], 0.0, side),
                       slabOf(o[2], d[2], 0.0, side)};
    double enter;
    int axis;
    if (!meets(s, &enter, &axis)) return result;
    if (H >= scene.levels && scene.voxels == 0) return result;
    const NodeRef root = cur.root();
    push(root.node, enter, 0, 0, 0, scene.levels, axis,
         static_cast<uint8_t>(root.transform.index()));
  }

  // The ray's cone (Ray::coneWidth, coneSpread): a cube of side 2^h entered
  // at t >= tMin is a solid cell when 2^h <= coneWidth + coneSpread * t.
  const bool cone = r.coneWidth != 0.0 || r.coneSpread != 0.0;
  auto coneStops = [&](const Item& it) {
    if (it.height == scene.levels && scene.voxels == 0) return false;
    const double from = it.enter < tMin ? tMin : it.enter;
    const double reach = r.coneWidth + r.coneSpread * from;
    return static_cast<double>(uint64_t{1} << it.height) <= reach;
  };

  while (top > 0) {
    Item it = stack[--top];
    if (it.height == H || (cone && coneStops(it))) {
      const int lod = it.height;
      result.hit = true;
      result.lod = lod;
      result.cell = {it.x >> lod, it.y >> lod, it.z >> lod};
      if (it.enter < tMin || it.enter == -kInf) {
        result.t = tMin;
      } else {
        result.t = it.enter;
        result.normal[static_cast<size_t>(it.axis)] = d[it.axis] > 0.0 ? -1 : 1;
      }
      return result;
    }
    // The existing children, as octants of the scene.
    const int h = it.height;
    NodeRef node{it.payload, NodeTransform::identity()};
    if constexpr (Cursor::kTransforms) node.transform = NodeTransform::fromIndex(it.transform);
    uint8_t mask = 0;    // of the scene's octants
    uint8_t stored = 0;  // the node's own (height >= 3)
    if (h > kLeafHeight) {
      mask = cur.mask(node, h);
      if constexpr (Cursor::kTransforms) {
        stored = mask;
        mask = sceneMask<Cursor>(node, stored);
      }
    } else if (h == kLeafHeight) {
      // A leaf is pushed in stored orientation and turned here, when visited.
      if constexpr (Cursor::kTransforms) it.payload = node.transform.leaf(it.payload);
      for (int b = 0; b < 8; ++b) {
        if ((it.payload >> (8 * b) & 0xFFu) != 0) mask = static_cast<uint8_t>(mask | 1u << b);
      }
    } else {
      mask = static_cast<uint8_t>(it.payload);
    }
    if (mask == 0) {
      // No valid file holds an interior node without children; a hostile
      // one full of them would make every ray wander the whole scene.
      result.corrupt = true;
      return result;
    }
    // Each axis' slab of the lower and the upper half of the cube.
    const uint32_t half = 1u << (h - 1);
    const uint32_t corner[3] = {it.x, it.y, it.z};
    Slab halves[3][2];
    for (int a = 0; a < 3; ++a) {
      const double lo = corner[a], mid = lo + half, hi = mid + half;
      halves[a][0] = slabOf(o[a], d[a], lo, mid);
      halves[a][1] = slabOf(o[a], d[a], mid, hi);
    }
    Candidate cand[8];
    int n = 0;
    for (int c = 0; c < 8; ++c) {
      if (!(mask >> c & 1)) continue;
      const Slab s[3] = {halves[0][c & 1], halves[1][c >> 1 & 1], halves[2][c >> 2 & 1]};
      double enter;
      int axis;
      if (!meets(s, &enter, &axis)) continue;
      // Insertion by entry t, nearest first.
      Candidate k{std::max(enter, tMin), enter, c, axis};
      int i = n++;
      while (i > 0 && cand[i - 1].from > k.from) {
        cand[i] = cand[i - 1];
        --i;
      }
      cand[i] = k;
    }
    // Push the farthest first so the nearest is visited first.
    for (int i = n - 1; i >= 0; --i) {
      const int c = cand[i].octant;
      uint64_t payload = 0;
      uint8_t transform = 0;
      if (h - 1 != H) {
        if (h > kLeafHeight) {
          NodeRef child;
          const uint8_t own = Cursor::kTransforms ? stored : mask;
          if (!cur.child(node, h, own, storedOctant<Cursor>(node, c), &child) ||
              (h - 1 == kLeafHeight && (payload = cur.leaf(child)) == 0)) {
            result.corrupt = true;  // out of range, or a leaf without voxels
            return result;
          }
          if (h - 1 != kLeafHeight) payload = child.node;
          if constexpr (Cursor::kTransforms) {
            transform = static_cast<uint8_t>(child.transform.index());
          }
        } else {
          payload = it.payload >> (8 * c) & 0xFFu;  // h = 2: the block's voxel mask
        }
      }
      if (top >= ray::kStackSize) return result;  // cannot happen: see kStackSize
      push(payload, cand[i].enter, it.x + (c & 1 ? half : 0), it.y + (c & 2 ? half : 0),
           it.z + (c & 4 ? half : 0), h - 1, cand[i].axis, transform);
    }
  }
  return result;
}

}  // namespace lsvdag::detail
