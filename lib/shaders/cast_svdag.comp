// Ray casting over the svdag encoding (NODE + LVLS).
// docs/gpu.md: how to bind the buffers; lsvdag_cast.glsl: what it writes.
#version 450
#extension GL_GOOGLE_include_directive : require

#include "lsvdag_common.glsl"
#include "lsvdag_cursor_svdag.glsl"
#include "lsvdag_ray.glsl"
#include "lsvdag_cast.glsl"
