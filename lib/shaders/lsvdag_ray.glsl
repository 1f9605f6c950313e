// The ray walk: DagView::castRay (lib/src/view/traversal.h) with the same
// double-precision operations in the same order, so that its hits are the
// same: front to back through the octree, children sorted by the t at which
// the ray enters them, down to 2x2x2 blocks and voxels inside the leaf
// words. The C++ walk keeps one stack entry per pending child; this one keeps
// one frame per height (the node and its children still to visit, nearest
// first), which visits the same cubes in the same order in 21 frames.
//
// Include after a cursor (lsvdag_cursor_*.glsl), which defines
// LSVDAG_TRANSFORMS and cursorRoot(), cursorMask(), cursorChild(),
// cursorLeaf().

double lsvdagInfinity() { return packDouble2x32(uvec2(0u, 0x7FF00000u)); }

// std::min and std::max as the C++ walk uses them (the NaN cases alike).
double minOf(double a, double b) { return b < a ? b : a; }
double maxOf(double a, double b) { return a < b ? b : a; }

// The t-interval of the ray inside [lo, hi) along one axis.
void slabOf(double o, double d, double lo, double hi, out double enter, out double exit) {
  const double inf = lsvdagInfinity();
  if (d == 0.0LF) {
    const bool inside = o >= lo && o < hi;
    enter = inside ? -inf : inf;
    exit = inside ? inf : -inf;
    return;
  }
  precise double a = (lo - o) / d;
  precise double b = (hi - o) / d;
  enter = d > 0.0LF ? a : b;
  exit = d > 0.0LF ? b : a;
}

struct LsvdagResult {
  bool hit;
  bool corrupt;
  double t;
  int lod;
  uvec3 cell;
  int normalAxis;  // -1: none
  int normalSign;
};

// One frame per height: a cube whose children are being visited.
struct LsvdagFrame {
  uint64_t payload;  // node reference (height >= 3), leaf word turned (2), block mask (1)
  uvec3 corner;
  uint packed;  // height (bits 0-4), transform (8-13), stored mask (16-23)
  uint order;   // the children still to visit: octants, 4 bits each, nearest first
  uint next;    // count (bits 0-3), visited (bits 4-7)
};

// Whether the cube whose slabs along the axes are [es[a], xs[a]] meets the
// ray within [tMin, tMax]; sets its entry t and entry axis (the C++ walk's
// `meets`).
bool slabsMeet(LsvdagRay r, double es[3], double xs[3], out double enter, out int axis) {
  double t0 = es[0], t1 = xs[0];
  int ax = 0;
  for (int k = 1; k < 3; ++k) {
    if (es[k] > t0) {
      t0 = es[k];
      ax = k;
    }
    t1 = minOf(t1, xs[k]);
  }
  enter = t0;
  axis = ax;
  return t0 < t1 && t1 > r.tMin && maxOf(t0, r.tMin) <= minOf(t1, r.tMax);
}

// The scene cube [0, side)^3.
bool sceneMeets(LsvdagRay r, double side, out double enter, out int axis) {
  double es[3], xs[3];
  for (int a = 0; a < 3; ++a) slabOf(r.origin[a], r.direction[a], 0.0LF, side, es[a], xs[a]);
  return slabsMeet(r, es, xs, enter, axis);
}

// Child c of a cube: the lower or upper half along each axis, with the
// bounds computed as the C++ walk computes them (lo, mid = lo + half,
// hi = mid + half).
bool childMeets(LsvdagRay r, uvec3 corner, uint halfSide, uint c, out double enter, out int axis) {
  const double h = double(halfSide);
  double es[3], xs[3];
  for (int a = 0; a < 3; ++a) {
    const double lo = double(corner[a]);
    precise double mid = lo + h;
    precise double hi = mid + h;
    if (((c >> a) & 1u) == 0u) {
      slabOf(r.origin[a], r.direction[a], lo, mid, es[a], xs[a]);
    } else {
      slabOf(r.origin[a], r.direction[a], mid, hi, es[a], xs[a]);
    }
  }
  return slabsMeet(r, es, xs, enter, axis);
}

// The stored octant of scene octant o of a reference with transform t.
uint storedOctant(uint t, uint o) {
#if LSVDAG_TRANSFORMS
  return transformOctant(inverseTransform(t), o);
#else
  return o;
#endif
}

// Whether the cone of `r` stops the walk at a cube of height h entered at t.
bool coneStops(LsvdagRay r, int h, double enter) {
  if (h == params.levels && params.voxels == 0u) return false;
  const double from = enter < r.tMin ? r.tMin : enter;
  precise double reach = r.coneWidth + r.coneSpread * from;
  return double(1u << h) <= reach;
}

LsvdagResult castRay(LsvdagRay r, int H) {
  LsvdagResult result;
  result.hit = false;
  result.corrupt = false;
  result.t = 0.0LF;
  result.lod = 0;
  result.cell = uvec3(0u);
  result.normalAxis = -1;
  result.normalSign = 0;
  const double inf = lsvdagInfinity();
  const int levels = params.levels;
  const bool cone = r.coneWidth != 0.0LF || r.coneSpread != 0.0LF;

  // The item being visited.
  double enter;
  int axis;
  if (!sceneMeets(r, double(1u << levels), enter, axis)) return result;
  if (H >= levels && params.voxels == 0u) return result;
  uint64_t payload = uint64_t(cursorRoot());
  uvec3 corner = uvec3(0u);
  int height = levels;
  uint transform = 0u;

  LsvdagFrame frames[21];
  int depth = 0;
  for (;;) {
    if (height == H || (cone && coneStops(r, height, enter))) {
      result.hit = true;
      result.lod = height;
      result.cell = corner >> uint(height);
      if (enter < r.tMin || enter == -inf) {
        result.t = r.tMin;
      } else {
        result.t = enter;
        result.normalAxis = axis;
        result.normalSign = r.direction[axis] > 0.0LF ? -1 : 1;
      }
      return result;
    }
    // The existing children, as octants of the scene.
    uint mask = 0u, stored = 0u;
    if (height > kLeafHeight) {
      stored = cursorMask(uint(payload), height);
#if LSVDAG_TRANSFORMS
      mask = transformMask(transform, stored);
#else
      mask = stored;
#endif
    } else if (height == kLeafHeight) {
#if LSVDAG_TRANSFORMS
      payload = transformLeaf(transform, payload);
#endif
      for (uint b = 0u; b < 8u; ++b) {
        if ((uint(payload >> (8u * b)) & 0xFFu) != 0u) mask |= 1u << b;
      }
    } else {
      mask = uint(payload);
    }
    if (mask == 0u) {
      result.corrupt = true;  // no valid file holds an interior node without children
      return result;
    }
    const uint halfSide = 1u << uint(height - 1);
    // Children met, sorted by max(enter, tMin), nearest first (stable).
    uint octs[8];
    double froms[8];
    int n = 0;
    for (uint c = 0u; c < 8u; ++c) {
      if (((mask >> c) & 1u) == 0u) continue;
      double e;
      int ax;
      if (!childMeets(r, corner, halfSide, c, e, ax)) continue;
      const double from = maxOf(e, r.tMin);
      int i = n++;
      while (i > 0 && froms[i - 1] > from) {
        froms[i] = froms[i - 1];
        octs[i] = octs[i - 1];
        --i;
      }
      froms[i] = from;
      octs[i] = c;
    }
    // As the C++ walk, every child met is checked before any is visited.
    if (height - 1 != H && height > kLeafHeight) {
      for (int i = 0; i < n; ++i) {
        uint child, ct;
        if (!cursorChild(uint(payload), transform, height, stored, storedOctant(transform, octs[i]),
                         child, ct) ||
            (height - 1 == kLeafHeight && cursorLeaf(child) == 0ul)) {
          result.corrupt = true;  // out of range, or a leaf without voxels
          return result;
        }
      }
    }
    if (n > 0) {
      LsvdagFrame f;
      f.payload = payload;
      f.corner = corner;
      f.packed = uint(height) | transform << 8 | stored << 16;
      f.order = 0u;
      for (int i = 0; i < n; ++i) f.order |= octs[i] << (4 * i);
      f.next = uint(n);
      frames[depth++] = f;
    }
    // The next cube: the nearest child not visited of the deepest frame.
    bool found = false;
    while (depth > 0) {
      LsvdagFrame f = frames[depth - 1];
      const uint count = f.next & 15u, visited = f.next >> 4;
      if (visited == count) {
        --depth;
        continue;
      }
      frames[depth - 1].next = count | (visited + 1u) << 4;
      const uint c = (f.order >> (4u * visited)) & 15u;
      const int h = int(f.packed & 31u);
      const uint t = (f.packed >> 8) & 63u;
      const uint st = (f.packed >> 16) & 255u;
      const uint hf = 1u << uint(h - 1);
      childMeets(r, f.corner, hf, c, enter, axis);
      corner = f.corner + uvec3((c & 1u) != 0u ? hf : 0u, (c & 2u) != 0u ? hf : 0u,
                                (c & 4u) != 0u ? hf : 0u);
      height = h - 1;
      payload = 0ul;
      transform = 0u;
      if (height != H) {
        if (h > kLeafHeight) {
          uint child, ct;
          cursorChild(uint(f.payload), t, h, st, storedOctant(t, c), child, ct);
          payload = height == kLeafHeight ? cursorLeaf(child) : uint64_t(child);
          transform = ct;
        } else {
          payload = (f.payload >> (8u * c)) & 0xFFul;  // h = 2: the block's voxel mask
        }
      }
      found = true;
      break;
    }
    if (!found) return result;
  }
  return result;
}

// The stored node of height g whose cube holds voxel v (DagView::nodeAt on
// a non-empty scene); kNoNode when the cube is empty.
uint nodeAtHeight(uvec3 v, int g) {
  uint n = cursorRoot();
  uint t = 0u;
  for (int h = params.levels; h > g; --h) {
    const uint m = cursorMask(n, h);
    const uint s = uint(h - 1);
    const uint o = ((v.x >> s) & 1u) | ((v.y >> s) & 1u) << 1 | ((v.z >> s) & 1u) << 2;
    const uint stored = storedOctant(t, o);
    uint c, ct;
    if (((m >> stored) & 1u) == 0u || !cursorChild(n, t, h, m, stored, c, ct)) return kNoNode;
    n = c;
    t = ct;
  }
  return n;
}
