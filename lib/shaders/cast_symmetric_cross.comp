// Ray casting over the symmetric-cross encoding (XNOD + XLVL + XCRL, with symmetries).
// docs/gpu.md: how to bind the buffers; lsvdag_cast.glsl: what it writes.
#version 450
#extension GL_GOOGLE_include_directive : require

#include "lsvdag_common.glsl"
#define LSVDAG_TRANSFORMS 1
#define LSVDAG_CROSS 1
#include "lsvdag_cursor_compact.glsl"
#include "lsvdag_ray.glsl"
#include "lsvdag_cast.glsl"
