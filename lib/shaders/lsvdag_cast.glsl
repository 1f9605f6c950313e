// The compute entry point: one invocation per ray. Casts rays[i] at
// params.lod (or coarser where its cone stops it), names the node of height
// params.nodeHeight holding the hit cell, casts the shadow ray of the hit
// (DagView::castRays with RayCastOptions::shadows; lsvdag::shadowRay()),
// and writes hits[i].
//
// Include after lsvdag_common.glsl, a cursor and lsvdag_ray.glsl.

layout(local_size_x = 64) in;

void main() {
  const uint i = gl_GlobalInvocationID.x;
  if (i >= params.rayCount) return;
  const LsvdagRay r = rays[i];
  LsvdagResult res = castRay(r, params.lod);
  uint node = kNoNode;
  bool shadowed = false;
  if (res.hit) {
    const int g = params.nodeHeight;
    if (g >= 0 && g >= res.lod) {
      node = nodeAtHeight(res.cell << uint(res.lod), g);
    }
    if (params.shadows != 0u && res.normalAxis >= 0) {
      // shadowRay(): the hit point, 2^(lod - 8) voxels off the entered face.
      LsvdagRay s;
      const double offset = ldexp(1.0LF, res.lod - 8);
      for (int a = 0; a < 3; ++a) {
        precise double along = res.t * r.direction[a];
        precise double at = r.origin[a] + along;
        if (a == res.normalAxis) at = res.normalSign > 0 ? at + offset : at - offset;
        s.origin[a] = at;
        s.direction[a] = params.toLight[a];
      }
      s.tMin = 0.0LF;
      s.tMax = 1e300LF;
      s.coneWidth = 0.0LF;
      s.coneSpread = 0.0LF;
      const LsvdagResult shadow = castRay(s, res.lod);
      if (shadow.corrupt) {
        res.hit = false;
        res.corrupt = true;
        node = kNoNode;
      } else {
        shadowed = shadow.hit;
      }
    }
  }
  LsvdagHit h;
  h.t = res.hit ? res.t : 0.0LF;
  h.cell[0] = res.hit ? res.cell.x : 0u;
  h.cell[1] = res.hit ? res.cell.y : 0u;
  h.cell[2] = res.hit ? res.cell.z : 0u;
  uint flags = (res.hit ? 1u : 0u) | (res.corrupt ? 2u : 0u) | (shadowed ? 4u : 0u);
  if (res.hit && res.normalAxis >= 0) {
    flags |= uint(res.normalAxis + 1) << 4;
    if (res.normalSign < 0) flags |= 64u;
  }
  if (res.hit) flags |= uint(res.lod) << 8;
  h.flags = flags;
  h.node = node;
  h.reserved = 0u;
  hits[i] = h;
}
