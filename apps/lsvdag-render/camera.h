// lsvdag-render's camera: the world's up frame (--up), a pinhole or parallel
// camera over continuous pixel coordinates, and the default framing of a
// box of the world.
#pragma once

#include <array>
#include <cmath>
#include <string>

namespace lsvdag::render {

using V3 = std::array<double, 3>;

inline V3 add(const V3& a, const V3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline V3 scale(const V3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
inline double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline double length(const V3& a) { return std::sqrt(dot(a, a)); }
inline V3 normalized(const V3& a) { return scale(a, 1.0 / length(a)); }
inline V3 cross(const V3& a, const V3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// The world axes of the up frame of --up: `right`, `up` and `front` (towards
// the default eye), a rotation of (x, y, z): for --up y they are +x, +y, +z,
// for --up z +x, +z, -y, for --up x -y, +x, +z.
struct UpFrame {
  char name = 'y';
  int upAxis = 1;
  V3 right, up, front;

  V3 toWorld(const V3& v) const {
    return add(scale(right, v[0]), add(scale(up, v[1]), scale(front, v[2])));
  }
  // 0, 1 or 2: which of right, up and front lies along world axis `a`.
  int roleOf(int a) const {
    if (right[a] != 0) return 0;
    return up[a] != 0 ? 1 : 2;
  }
};

// A pinhole camera, or with `ortho` a parallel one. Pixel coordinates (px,
// py) are continuous: pixel (x, y) is [x, x + 1) x [y, y + 1), x to the
// right, y down; sx = (2 px / width - 1), sy = (1 - 2 py / height).
// Perspective: the ray from the eye with direction forward + sx tan(fov/2)
// aspect right + sy tan(fov/2) up. Ortho: the ray with direction forward
// from eye + sx w/2 right + sy w/(2 aspect) up, w the ortho width.
struct Camera {
  V3 eye, target, forward, right, up;
  double tanHalfFov = 0, aspect = 1;
  bool ortho = false;
  double halfWidth = 0;  // ortho: half the view's width in world units
  int width = 1, height = 1;

  V3 direction(double px, double py) const {
    if (ortho) return forward;
    const double sx = (2.0 * px / width - 1.0) * tanHalfFov * aspect;
    const double sy = (1.0 - 2.0 * py / height) * tanHalfFov;
    return add(forward, add(scale(right, sx), scale(up, sy)));
  }
  V3 origin(double px, double py) const {
    if (!ortho) return eye;
    const double sx = (2.0 * px / width - 1.0) * halfWidth;
    const double sy = (1.0 - 2.0 * py / height) * halfWidth / aspect;
    return add(eye, add(scale(right, sx), scale(up, sy)));
  }
};

/// The up frame that --up NAME names (x, y or z); false for another name.
bool makeUpFrame(const std::string& name, UpFrame* f);

/// A camera at `eye` looking at `target`, its up as near the frame's up as
/// the view allows.
Camera makeCamera(const V3& eye, const V3& target, double fovDegrees, int width, int height,
                  const UpFrame& frame);

/// The distance from the target, along the camera's axis, at which every
/// corner of the world box [lo, hi] lies inside the default camera's share
/// of the view.
double frameDistance(const Camera& c, const V3& lo, const V3& hi);

/// Moves the perspective camera (keeping its direction) to where the box
/// [lo, hi] fills the default camera's share of the view.
void fitPerspective(Camera& c, const V3& lo, const V3& hi);

/// The ortho width at which the box's projection fills that share.
double orthoFrameWidth(const Camera& c, const V3& lo, const V3& hi);

}  // namespace lsvdag::render
