#include "camera.h"

#include <algorithm>

namespace lsvdag::render {
namespace {

constexpr double kPi = 3.14159265358979323846;
// The fraction of the view the default camera fills with the occupied box.
constexpr double kFill = 0.95;

V3 corner(const V3& lo, const V3& hi, int i) {
  return {i & 1 ? hi[0] : lo[0], i & 2 ? hi[1] : lo[1], i & 4 ? hi[2] : lo[2]};
}

}  // namespace

bool makeUpFrame(const std::string& name, UpFrame* f) {
  if (name == "y") {
    *f = {'y', 1, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  } else if (name == "z") {
    *f = {'z', 2, {1, 0, 0}, {0, 0, 1}, {0, -1, 0}};
  } else if (name == "x") {
    *f = {'x', 0, {0, -1, 0}, {1, 0, 0}, {0, 0, 1}};
  } else {
    return false;
  }
  return true;
}

Camera makeCamera(const V3& eye, const V3& target, double fovDegrees, int width, int height,
                  const UpFrame& frame) {
  Camera c;
  c.eye = eye;
  c.target = target;
  c.width = width;
  c.height = height;
  c.aspect = static_cast<double>(width) / height;
  c.tanHalfFov = std::tan(fovDegrees * kPi / 360.0);
  c.forward = normalized(sub(target, eye));
  V3 upHint = frame.up;
  if (length(cross(c.forward, upHint)) < 1e-6) upHint = frame.front;  // looking along the up axis
  c.right = normalized(cross(c.forward, upHint));
  c.up = cross(c.right, c.forward);
  return c;
}

// The distance from the target, along the camera's axis, at which every
// corner of the world box [lo, hi] lies inside kFill of the view of `c`.
double frameDistance(const Camera& c, const V3& lo, const V3& hi) {
  const double tanY = kFill * c.tanHalfFov, tanX = tanY * c.aspect;
  double distance = 0;
  for (int i = 0; i < 8; ++i) {
    const V3 q = sub(corner(lo, hi, i), c.target);
    // At eye distance d the corner's depth is d + dot(q, forward).
    const double towards = -dot(q, c.forward);
    distance = std::max(distance, std::abs(dot(q, c.right)) / tanX + towards);
    distance = std::max(distance, std::abs(dot(q, c.up)) / tanY + towards);
  }
  return distance > 0 ? distance : 1.0;
}

// Moves the perspective camera `c` (keeping its direction) to where the box
// [lo, hi] fills the view: each corner inside kFill of the view, the extreme
// corners on the edges of kFill along the binding dimension and centred
// along the other. With a = dot(p, right), b = dot(p, up), c = dot(p,
// forward) of a corner p and the eye at (ea, eb, ec), a corner is in view
// when |a - ea| <= tx (c - ec); the tightest ea, ec meet the extreme corners
// max(a - tx c) = ea - tx ec and min(a + tx c) = ea + tx ec. The eye takes
// the smaller ec of the two dimensions; the target is the point on the axis
// at the depth of the box's centre.
void fitPerspective(Camera& c, const V3& lo, const V3& hi) {
  const double ty = kFill * c.tanHalfFov, tx = ty * c.aspect;
  double pa = -1e300, qa = 1e300, pb = -1e300, qb = 1e300;
  for (int i = 0; i < 8; ++i) {
    const V3 p = corner(lo, hi, i);
    const double a = dot(p, c.right), b = dot(p, c.up), d = dot(p, c.forward);
    pa = std::max(pa, a - tx * d);
    qa = std::min(qa, a + tx * d);
    pb = std::max(pb, b - ty * d);
    qb = std::min(qb, b + ty * d);
  }
  const double ea = (pa + qa) / 2, eb = (pb + qb) / 2;
  const double ec = std::min((qa - pa) / (2 * tx), (qb - pb) / (2 * ty));
  c.eye = add(scale(c.right, ea), add(scale(c.up, eb), scale(c.forward, ec)));
  const double depth = dot(scale(add(lo, hi), 0.5), c.forward) - ec;
  c.target = add(c.eye, scale(c.forward, depth > 0 ? depth : 1.0));
}

// The ortho width at which the projection of the box [lo, hi] onto the view
// plane of `c`, about the view's centre, fills kFill of the view.
double orthoFrameWidth(const Camera& c, const V3& lo, const V3& hi) {
  double half = 0;
  for (int i = 0; i < 8; ++i) {
    const V3 q = sub(corner(lo, hi, i), c.eye);
    half = std::max(half, std::abs(dot(q, c.right)));
    half = std::max(half, std::abs(dot(q, c.up)) * c.aspect);
  }
  return half > 0 ? 2 * half / kFill : 1.0;
}

}  // namespace lsvdag::render
