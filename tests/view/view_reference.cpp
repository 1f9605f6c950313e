#include "view/view_reference.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include <gtest/gtest.h>

#include "core/node_transform.h"

namespace lsvdag::testing {

ViewScene randomViewScene(uint64_t seed, int levels) {
  Rng rng(seed);
  const uint32_t n = 1u << levels;
  std::set<uint64_t> codes;
  auto add = [&](int64_t x, int64_t y, int64_t z) {
    if (x < 0 || y < 0 || z < 0 || x >= n || y >= n || z >= n) return;
    codes.insert(
        morton(static_cast<uint32_t>(x), static_cast<uint32_t>(y), static_cast<uint32_t>(z)));
  };
  // Filled boxes.
  const int boxes = 1 + static_cast<int>(rng.below(3));
  for (int b = 0; b < boxes; ++b) {
    const uint32_t sx = 1 + rng.below(std::max(1u, n / 3)), sy = 1 + rng.below(std::max(1u, n / 3)),
                   sz = 1 + rng.below(std::max(1u, n / 3));
    const uint32_t x0 = rng.below(n), y0 = rng.below(n), z0 = rng.below(n);
    for (uint32_t z = z0; z < z0 + sz; ++z)
      for (uint32_t y = y0; y < y0 + sy; ++y)
        for (uint32_t x = x0; x < x0 + sx; ++x) add(x, y, z);
  }
  // Sphere shells.
  const int shells = static_cast<int>(rng.below(3));
  for (int s = 0; s < shells; ++s) {
    const double cx = rng.uniform(0, n), cy = rng.uniform(0, n), cz = rng.uniform(0, n);
    const double r = rng.uniform(1.0, n / 2.0);
    for (uint32_t z = 0; z < n; ++z)
      for (uint32_t y = 0; y < n; ++y)
        for (uint32_t x = 0; x < n; ++x) {
          const double dx = x + 0.5 - cx, dy = y + 0.5 - cy, dz = z + 0.5 - cz;
          const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
          if (d >= r - 0.9 && d <= r) add(x, y, z);
        }
  }
  // Scattered voxels.
  const uint32_t scattered = rng.below(4 * n + 1);
  for (uint32_t i = 0; i < scattered; ++i) add(rng.below(n), rng.below(n), rng.below(n));
  // A copy of the lowest octant into the highest one (shared subtrees).
  std::vector<uint64_t> copy(codes.begin(), codes.end());
  const uint32_t half = n / 2;
  for (uint64_t c : copy) {
    const Voxel v = unmorton(c);
    if (v[0] < half && v[1] < half && v[2] < half) add(v[0] + half, v[1] + half, v[2] + half);
  }
  if (codes.empty()) add(rng.below(n), rng.below(n), rng.below(n));

  ViewScene scene;
  scene.levels = levels;
  for (uint64_t c : codes) scene.voxels.push_back(unmorton(c));
  scene.dag = buildFromVoxels(levels, scene.voxels);
  return scene;
}

ViewScene selfSimilarViewScene(uint64_t seed, int levels, int transform, bool fractal) {
  ViewScene scene;
  scene.levels = levels;
  const uint32_t n = 1u << levels;
  if (fractal) {
    for (uint32_t z = 0; z < n; ++z)
      for (uint32_t y = 0; y < n; ++y)
        for (uint32_t x = 0; x < n; ++x)
          if ((x & y & z) == 0) scene.voxels.push_back({x, y, z});
  } else {
    const ViewScene part = randomViewScene(seed, levels - 1);
    const uint32_t half = n / 2, quarter = n / 4;
    const detail::NodeTransform t = detail::NodeTransform::fromIndex(transform);
    std::set<uint64_t> codes;
    for (const Voxel& v : part.voxels) {
      codes.insert(morton(v[0], v[1], v[2]));
      const Voxel c{v[0] >> 1, v[1] >> 1, v[2] >> 1};
      Voxel m{};
      for (int a = 0; a < 3; ++a) {
        const uint32_t q = c[static_cast<size_t>(t.sourceAxis(a))];
        m[static_cast<size_t>(a)] = t.reflects(a) ? quarter - 1 - q : q;
      }
      codes.insert(morton(half + m[0], half + m[1], half + m[2]));
    }
    for (uint64_t c : codes) scene.voxels.push_back(unmorton(c));
  }
  scene.dag = buildFromVoxels(levels, scene.voxels);
  return scene;
}

PooledGrid::PooledGrid(int levels, const std::vector<Voxel>& voxels, int lod)
    : levels_(levels), lod_(lod), n_(1u << (levels - lod)) {
  cells_.assign(static_cast<size_t>(n_) * n_ * n_, 0);
  for (const Voxel& v : voxels) {
    const size_t x = v[0] >> lod, y = v[1] >> lod, z = v[2] >> lod;
    cells_[(z * n_ + y) * n_ + x] = 1;
  }
}

bool PooledGrid::solid(int64_t cx, int64_t cy, int64_t cz) const {
  if (cx < 0 || cy < 0 || cz < 0 || cx >= n_ || cy >= n_ || cz >= n_) return false;
  return cells_[(static_cast<size_t>(cz) * n_ + static_cast<size_t>(cy)) * n_ +
                static_cast<size_t>(cx)] != 0;
}

std::vector<Voxel> PooledGrid::cellsInBox(const Voxel& lo, const Voxel& hi) const {
  // The cell c covers voxels [c * s, (c + 1) * s): it meets [lo, hi) when
  // c * s < hi and (c + 1) * s > lo.
  const uint64_t s = uint64_t{1} << lod_;
  uint64_t first[3], last[3];
  for (int a = 0; a < 3; ++a) {
    if (lo[a] >= hi[a]) return {};  // an empty box
    first[a] = lo[a] / s;
    last[a] = std::min<uint64_t>(n_, (uint64_t{hi[a]} + s - 1) / s);
  }
  std::vector<std::pair<uint64_t, Voxel>> found;
  for (uint64_t z = first[2]; z < last[2]; ++z)
    for (uint64_t y = first[1]; y < last[1]; ++y)
      for (uint64_t x = first[0]; x < last[0]; ++x) {
        if (!solid(static_cast<int64_t>(x), static_cast<int64_t>(y), static_cast<int64_t>(z)))
          continue;
        const Voxel c{static_cast<uint32_t>(x), static_cast<uint32_t>(y), static_cast<uint32_t>(z)};
        found.push_back({morton(c[0], c[1], c[2]), c});
      }
  std::sort(found.begin(), found.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Voxel> out;
  for (const auto& f : found) out.push_back(f.second);
  return out;
}

ReferenceHit referenceCast(const PooledGrid& grid, const Ray& ray) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  ReferenceHit out;
  const double s = std::ldexp(1.0, grid.lod());
  const int64_t n = grid.cellsPerSide();
  const double side = s * static_cast<double>(n);
  const double* o = ray.origin.data();
  const double* d = ray.direction.data();
  auto close = [](double a, double b) {
    if (!std::isfinite(a) || !std::isfinite(b)) return false;
    return std::fabs(a - b) <= 1e-12 * std::max({1.0, std::fabs(a), std::fabs(b)});
  };

  // The scene box.
  double t0 = -kInf, t1 = kInf;
  int enterAxis = -1;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (!(o[a] >= 0.0 && o[a] < side)) return out;
      continue;
    }
    double ta = (0.0 - o[a]) / d[a], tb = (side - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    if (ta > t0) {
      if (close(ta, t0)) out.tie = true;
      t0 = ta;
      enterAxis = a;
    } else if (close(ta, t0)) {
      out.tie = true;
    }
    t1 = std::min(t1, tb);
  }
  const double tStart = std::max(t0, ray.tMin);
  const double tEnd = std::min(t1, ray.tMax);
  if (close(t0, t1) || close(tStart, tEnd) || close(t1, ray.tMin)) out.tie = true;
  if (!(t0 < t1) || !(t1 > ray.tMin) || tStart > tEnd) return out;
  const bool inside = t0 < ray.tMin;
  if (!inside && close(t0, ray.tMin)) out.tie = true;

  // The first cell.
  int64_t cell[3];
  int step[3];
  double tNext[3];
  for (int a = 0; a < 3; ++a) {
    step[a] = d[a] > 0 ? 1 : (d[a] < 0 ? -1 : 0);
    if (!inside && a == enterAxis) {
      cell[a] = d[a] > 0 ? 0 : n - 1;
    } else {
      const double p = (o[a] + tStart * d[a]) / s;
      if (std::fabs(p - std::round(p)) < 1e-9) out.tie = true;
      cell[a] = std::clamp<int64_t>(static_cast<int64_t>(std::floor(p)), 0, n - 1);
    }
  }
  auto nextCrossing = [&](int a) {
    if (step[a] == 0) return kInf;
    const double boundary = static_cast<double>(cell[a] + (step[a] > 0 ? 1 : 0)) * s;
    return (boundary - o[a]) / d[a];
  };
  for (int a = 0; a < 3; ++a) tNext[a] = nextCrossing(a);

  double t = tStart;
  int lastAxis = inside ? -1 : enterAxis;
  for (;;) {
    if (grid.solid(cell[0], cell[1], cell[2])) {
      out.hit = true;
      out.t = t;
      out.cell = {static_cast<uint32_t>(cell[0]), static_cast<uint32_t>(cell[1]),
                  static_cast<uint32_t>(cell[2])};
      if (lastAxis >= 0) out.normal[static_cast<size_t>(lastAxis)] = -step[lastAxis];
      return out;
    }
    int a = 0;
    for (int k = 1; k < 3; ++k) {
      if (tNext[k] < tNext[a]) a = k;
    }
    for (int k = 0; k < 3; ++k) {
      if (k != a && tNext[k] != kInf && close(tNext[k], tNext[a])) out.tie = true;
    }
    if (tNext[a] != kInf && close(tNext[a], ray.tMax)) out.tie = true;
    if (tNext[a] > tEnd) return out;
    t = tNext[a];
    cell[a] += step[a];
    if (cell[a] < 0 || cell[a] >= n) return out;
    lastAxis = a;
    tNext[a] = nextCrossing(a);
  }
}

namespace {

std::array<double, 3> randomDirection(Rng& rng) {
  for (;;) {
    std::array<double, 3> v{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (len > 0.05 && len <= 1.0) return {v[0] / len, v[1] / len, v[2] / len};
  }
}

}  // namespace

std::vector<Ray> randomRays(Rng& rng, const ViewScene& scene, size_t count) {
  const double n = std::ldexp(1.0, scene.levels);
  const std::array<double, 3> center{n / 2, n / 2, n / 2};
  std::vector<Ray> rays;
  rays.reserve(count);
  auto solidPoint = [&] {
    const Voxel& v = scene.voxels[rng.below(static_cast<uint32_t>(scene.voxels.size()))];
    return std::array<double, 3>{v[0] + rng.uniform(0.001, 0.999), v[1] + rng.uniform(0.001, 0.999),
                                 v[2] + rng.uniform(0.001, 0.999)};
  };
  for (size_t i = 0; i < count; ++i) {
    Ray r;
    const uint32_t kind = rng.below(7);
    const double scale = std::exp(rng.uniform(std::log(0.05), std::log(20.0)));
    if (kind == 0 || kind == 6) {
      // From outside towards a point near the scene (or a solid voxel).
      const std::array<double, 3> u = randomDirection(rng);
      const double dist = n * rng.uniform(0.9, 2.5);
      std::array<double, 3> target = rng.below(2)
                                         ? solidPoint()
                                         : std::array<double, 3>{rng.uniform(-0.1 * n, 1.1 * n),
                                                                 rng.uniform(-0.1 * n, 1.1 * n),
                                                                 rng.uniform(-0.1 * n, 1.1 * n)};
      for (int a = 0; a < 3; ++a) {
        r.origin[a] = center[a] + u[a] * dist;
        r.direction[a] = (target[a] - r.origin[a]) * scale;
      }
      if (kind == 6) {
        // t = 1/scale at the target.
        r.tMin = rng.uniform(0.0, 1.0) / scale;
        r.tMax = r.tMin + rng.uniform(0.0, 1.0) / scale;
      }
    } else if (kind == 1) {
      r.origin = {rng.uniform(0, n), rng.uniform(0, n), rng.uniform(0, n)};
      const std::array<double, 3> u = randomDirection(rng);
      for (int a = 0; a < 3; ++a) r.direction[a] = u[a] * scale;
      if (rng.below(3) == 0) r.tMin = rng.uniform(0.0, n / 2) / scale;
    } else if (kind == 2) {
      r.origin = solidPoint();
      const std::array<double, 3> u = randomDirection(rng);
      for (int a = 0; a < 3; ++a) r.direction[a] = u[a] * scale;
    } else if (kind == 3 || kind == 4) {
      // Axis-parallel (one non-zero component) or in an axis plane (two).
      r.origin = solidPoint();
      const int a = static_cast<int>(rng.below(3));
      r.direction = {0, 0, 0};
      r.direction[a] = (rng.below(2) ? 1.0 : -1.0) * scale;
      if (kind == 4) {
        const int b = (a + 1 + static_cast<int>(rng.below(2))) % 3;
        r.direction[b] = rng.uniform(-1, 1) * scale;
      }
      // Often start outside the scene along the moving axis.
      if (rng.below(2))
        r.origin[a] = r.direction[a] > 0 ? rng.uniform(-n, -0.01) : rng.uniform(n + 0.01, 2 * n);
    } else {
      // Away from the scene: misses.
      const std::array<double, 3> u = randomDirection(rng);
      for (int a = 0; a < 3; ++a) {
        r.origin[a] = center[a] + u[a] * 2 * n;
        r.direction[a] = u[a] * scale;
      }
    }
    rays.push_back(r);
  }
  return rays;
}

std::vector<uint8_t> encodedFile(const Dag& dag, NodeEncoding encoding,
                                 SectionCompression compression) {
  WriteOptions w;
  w.encoding = encoding;
  w.nodeCompression = compression;
  Result<std::vector<uint8_t>> b = encodeFile(dag, {}, w);
  EXPECT_TRUE(b) << b.status().toString();
  return b ? *b : std::vector<uint8_t>{};
}

}  // namespace lsvdag::testing
