#include "support/reference_voxelizer.h"

#include <algorithm>
#include <cmath>

#include "support/test_support.h"

namespace lsvdag::testing {
namespace {

void cross(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Whether `axis` separates the triangle (vertices relative to the box
// centre) from the box. A zero axis separates nothing.
bool separates(const double axis[3], const double v[3][3], const double half[3]) {
  if (axis[0] == 0 && axis[1] == 0 && axis[2] == 0) return false;
  const double p0 = dot(axis, v[0]), p1 = dot(axis, v[1]), p2 = dot(axis, v[2]);
  const double r =
      half[0] * std::fabs(axis[0]) + half[1] * std::fabs(axis[1]) + half[2] * std::fabs(axis[2]);
  // Closed sets: only a strict gap separates.
  return std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r;
}

}  // namespace

bool triangleOverlapsBox(const double centre[3], const double half[3], const double tri[3][3]) {
  double v[3][3];
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) v[i][k] = tri[i][k] - centre[k];
  }
  // The three box normals (the triangle's bounding box against the box).
  for (int k = 0; k < 3; ++k) {
    const double lo = std::min({v[0][k], v[1][k], v[2][k]});
    const double hi = std::max({v[0][k], v[1][k], v[2][k]});
    if (lo > half[k] || hi < -half[k]) return false;
  }
  double e[3][3];
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) e[i][k] = v[(i + 1) % 3][k] - v[i][k];
  }
  // The triangle normal.
  double n[3];
  cross(e[0], e[1], n);
  if (separates(n, v, half)) return false;
  // The nine edge x box-axis cross products.
  const double units[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) {
      double a[3];
      cross(e[i], units[k], a);
      if (separates(a, v, half)) return false;
    }
  }
  return true;
}

std::vector<uint64_t> referenceVoxelize(const TriangleMesh& mesh, const GridTransform& transform,
                                        int levels) {
  const uint32_t side = 1u << levels;
  std::vector<bool> hit(size_t{1} << (3 * levels), false);
  const double s = transform.voxelSize;
  const double half[3] = {0.5 * s, 0.5 * s, 0.5 * s};
  for (size_t t = 0; t < mesh.triangleCount(); ++t) {
    double tri[3][3];
    for (int i = 0; i < 3; ++i) {
      const size_t idx = mesh.indices[3 * t + static_cast<size_t>(i)];
      for (int k = 0; k < 3; ++k)
        tri[i][k] = static_cast<double>(mesh.positions[3 * idx + static_cast<size_t>(k)]);
    }
    for (uint32_t z = 0; z < side; ++z) {
      for (uint32_t y = 0; y < side; ++y) {
        for (uint32_t x = 0; x < side; ++x) {
          const uint32_t c[3] = {x, y, z};
          double centre[3];
          for (int k = 0; k < 3; ++k)
            centre[k] = transform.origin[k] + (static_cast<double>(c[k]) + 0.5) * s;
          if (triangleOverlapsBox(centre, half, tri)) hit[morton(x, y, z)] = true;
        }
      }
    }
  }
  std::vector<uint64_t> out;
  for (uint64_t m = 0; m < hit.size(); ++m) {
    if (hit[m]) out.push_back(m);
  }
  return out;
}

}  // namespace lsvdag::testing
