// Conservative triangle voxelization in grid space: voxel c (the closed box
// [c, c+1]^3) is set iff it overlaps the closed triangle. The test is the
// separating-axis theorem (Akenine-Möller 2001) with the 13 axes: the three box
// normals (the loop bounds), the triangle normal and the nine edge x axis
// cross products. Columns along the axis where the normal is largest are
// solved for their range analytically, then checked voxel by voxel, so cost
// follows the number of voxels set, not the triangle's bounding box volume.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace lsvdag::detail {

struct SatAxis {
  double a[3];
  double tmin, tmax;  // triangle projection
  double rmin, rmax;  // projection of the unit box [0,1]^3
};

class TriangleVoxelizer {
 public:
  /// `v` are the three vertices in grid coordinates.
  explicit TriangleVoxelizer(const double v[3][3]) {
    for (int i = 0; i < 3; ++i) {
      for (int k = 0; k < 3; ++k) {
        v_[i][k] = v[i][k];
        bmin_[k] = i == 0 ? v[i][k] : std::min(bmin_[k], v[i][k]);
        bmax_[k] = i == 0 ? v[i][k] : std::max(bmax_[k], v[i][k]);
      }
    }
    double e[3][3];
    for (int i = 0; i < 3; ++i) {
      for (int k = 0; k < 3; ++k) e[i][k] = v[(i + 1) % 3][k] - v[i][k];
    }
    const double n[3] = {e[0][1] * e[1][2] - e[0][2] * e[1][1],
                         e[0][2] * e[1][0] - e[0][0] * e[1][2],
                         e[0][0] * e[1][1] - e[0][1] * e[1][0]};
    w_ = 2;
    if (std::fabs(n[0]) >= std::fabs(n[1]) && std::fabs(n[0]) >= std::fabs(n[2])) {
      w_ = 0;
    } else if (std::fabs(n[1]) >= std::fabs(n[2])) {
      w_ = 1;
    }
    u_ = (w_ + 1) % 3;
    vv_ = (w_ + 2) % 3;
    initAxis(normal_, n);
    // Edge axes e x unit_k, grouped by the unit axis k.
    for (int i = 0; i < 3; ++i) {
      for (int k = 0; k < 3; ++k) {
        double a[3] = {0, 0, 0};
        const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
        // e x unit_k has components: [k] = 0, [k1] = e[k2], [k2] = -e[k1].
        a[k1] = e[i][k2];
        a[k2] = -e[i][k1];
        initAxis(edge_[k][i], a);
      }
    }
  }

  const double* boundsMin() const { return bmin_; }
  const double* boundsMax() const { return bmax_; }

  /// Calls emit(x, y, z) for every overlapped voxel with lo[k] <= c[k] <= hi[k].
  template <typename Emit>
  void voxelize(const int64_t lo[3], const int64_t hi[3], Emit&& emit) const {
    int64_t rlo[3], rhi[3];
    for (int k = 0; k < 3; ++k) {
      // Clamp in double first: vertices far outside the box may lie beyond
      // the range of int64_t.
      rlo[k] = toRange(std::ceil(bmin_[k]) - 1, lo[k], hi[k] + 1);
      rhi[k] = toRange(std::floor(bmax_[k]), lo[k] - 1, hi[k]);
      if (rlo[k] > rhi[k]) return;
    }
    const int u = u_, v = vv_, w = w_;
    const SatAxis* colAxes = edge_[w];  // independent of the w coordinate
    const SatAxis* uAxes = edge_[u];    // depend on v and w
    const SatAxis* vAxes = edge_[v];    // depend on w and u
    const double nw = normal_.a[w];
    int64_t c[3];
    for (int64_t cu = rlo[u]; cu <= rhi[u]; ++cu) {
      c[u] = cu;
      for (int64_t cv = rlo[v]; cv <= rhi[v]; ++cv) {
        c[v] = cv;
        const double du = static_cast<double>(cu), dv = static_cast<double>(cv);
        bool inside = true;
        for (int i = 0; i < 3 && inside; ++i) {
          const SatAxis& ax = colAxes[i];
          inside = overlaps(ax, ax.a[u] * du + ax.a[v] * dv);
        }
        if (!inside) continue;
        const double s = normal_.a[u] * du + normal_.a[v] * dv;
        int64_t wlo = rlo[w], whi = rhi[w];
        if (nw != 0.0) {
          double a = (normal_.tmin - s - normal_.rmax) / nw;
          double b = (normal_.tmax - s - normal_.rmin) / nw;
          if (a > b) std::swap(a, b);
          // One voxel of slack on each side; the exact test below decides.
          if (a > static_cast<double>(rhi[w]) + 1 || b < static_cast<double>(rlo[w]) - 1) continue;
          wlo = toRange(std::floor(a) - 1, rlo[w], rhi[w] + 1);
          whi = toRange(std::ceil(b) + 1, rlo[w] - 1, rhi[w]);
        }
        for (int64_t cw = wlo; cw <= whi; ++cw) {
          const double dw = static_cast<double>(cw);
          if (!overlaps(normal_, s + nw * dw)) continue;
          bool hit = true;
          for (int i = 0; i < 3 && hit; ++i) {
            const SatAxis& ax = uAxes[i];
            hit = overlaps(ax, ax.a[v] * dv + ax.a[w] * dw);
          }
          for (int i = 0; i < 3 && hit; ++i) {
            const SatAxis& ax = vAxes[i];
            hit = overlaps(ax, ax.a[w] * dw + ax.a[u] * du);
          }
          if (!hit) continue;
          c[w] = cw;
          emit(c[0], c[1], c[2]);
        }
      }
    }
  }

  /// Whether the closed triangle overlaps the closed box [lo, hi] (any size).
  bool overlapsBox(const double lo[3], const double hi[3]) const {
    for (int k = 0; k < 3; ++k) {
      if (bmax_[k] < lo[k] || bmin_[k] > hi[k]) return false;
    }
    auto test = [&](const SatAxis& ax) {
      double p = 0, rmin = 0, rmax = 0;
      for (int k = 0; k < 3; ++k) {
        p += ax.a[k] * lo[k];
        const double r = ax.a[k] * (hi[k] - lo[k]);
        rmin += std::min(0.0, r);
        rmax += std::max(0.0, r);
      }
      return p + rmax >= ax.tmin && p + rmin <= ax.tmax;
    };
    if (!test(normal_)) return false;
    for (int k = 0; k < 3; ++k) {
      for (int i = 0; i < 3; ++i) {
        if (!test(edge_[k][i])) return false;
      }
    }
    return true;
  }

 private:
  /// `v` (an integer value or huge) as an int64_t clamped to [lo, hi]; NaN gives lo.
  static int64_t toRange(double v, int64_t lo, int64_t hi) {
    if (!(v > static_cast<double>(lo))) return lo;
    if (v >= static_cast<double>(hi)) return hi;
    return static_cast<int64_t>(v);
  }

  static bool overlaps(const SatAxis& ax, double boxOrigin) {
    return boxOrigin + ax.rmax >= ax.tmin && boxOrigin + ax.rmin <= ax.tmax;
  }

  void initAxis(SatAxis& ax, const double a[3]) const {
    ax.rmin = ax.rmax = 0;
    for (int k = 0; k < 3; ++k) {
      ax.a[k] = a[k];
      ax.rmin += std::min(0.0, a[k]);
      ax.rmax += std::max(0.0, a[k]);
    }
    for (int i = 0; i < 3; ++i) {
      const double p = a[0] * v_[i][0] + a[1] * v_[i][1] + a[2] * v_[i][2];
      ax.tmin = i == 0 ? p : std::min(ax.tmin, p);
      ax.tmax = i == 0 ? p : std::max(ax.tmax, p);
    }
  }

  double v_[3][3];
  double bmin_[3], bmax_[3];
  int u_, vv_, w_;
  SatAxis normal_;
  SatAxis edge_[3][3];  // edge_[k][i]: edge i x unit axis k
};

}  // namespace lsvdag::detail
