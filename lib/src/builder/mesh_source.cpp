#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "builder/triangle_voxelizer.h"
#include "core/bits.h"
#include "core/text.h"
#include "lsvdag/mesh.h"

namespace lsvdag {
namespace {

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

class MeshSource final : public VoxelSource {
 public:
  MeshSource(const TriangleMesh& mesh, int levels, GridTransform t)
      : mesh_(mesh), levels_(levels), transform_(t) {
    grid_.resize(mesh.positions.size());
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
      grid_[i] = (static_cast<double>(mesh.positions[i]) - t.origin[i % 3]) / t.voxelSize;
    }
  }

  int levels() const override { return levels_; }
  GridTransform transform() const override { return transform_; }

  Result<std::vector<uint64_t>> prepare(int chunkLevels) override {
    chunkLevels_ = chunkLevels;
    const int64_t maxCoord = (int64_t{1} << levels_) - 1;
    const double chunkSide = static_cast<double>(int64_t{1} << chunkLevels);
    // (chunk, triangle) pairs: each triangle is listed under every chunk
    // whose closed box it touches (slightly enlarged to stay conservative).
    std::vector<std::pair<uint64_t, uint32_t>> bins;
    bins.reserve(mesh_.triangleCount() + mesh_.triangleCount() / 8);
    for (size_t t = 0; t < mesh_.triangleCount(); ++t) {
      const detail::TriangleVoxelizer tri(vertices(t).data());
      int64_t lo[3], hi[3];
      bool outside = false;
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::max<int64_t>(0, clampToInt(std::ceil(tri.boundsMin()[k])) - 1);
        hi[k] = std::min<int64_t>(maxCoord, clampToInt(std::floor(tri.boundsMax()[k])));
        outside |= lo[k] > hi[k];
        lo[k] >>= chunkLevels;
        hi[k] >>= chunkLevels;
      }
      if (outside) continue;
      const bool single = lo[0] == hi[0] && lo[1] == hi[1] && lo[2] == hi[2];
      for (int64_t cz = lo[2]; cz <= hi[2]; ++cz) {
        for (int64_t cy = lo[1]; cy <= hi[1]; ++cy) {
          for (int64_t cx = lo[0]; cx <= hi[0]; ++cx) {
            if (!single) {
              const double slack = 1e-3;
              const double bl[3] = {static_cast<double>(cx) * chunkSide - slack,
                                    static_cast<double>(cy) * chunkSide - slack,
                                    static_cast<double>(cz) * chunkSide - slack};
              const double bh[3] = {bl[0] + chunkSide + 2 * slack, bl[1] + chunkSide + 2 * slack,
                                    bl[2] + chunkSide + 2 * slack};
              if (!tri.overlapsBox(bl, bh)) continue;
            }
            bins.emplace_back(
                detail::mortonEncode(static_cast<uint32_t>(cx), static_cast<uint32_t>(cy),
                                     static_cast<uint32_t>(cz)),
                static_cast<uint32_t>(t));
          }
        }
      }
    }
    std::sort(bins.begin(), bins.end());
    chunkStart_.clear();
    triangles_.clear();
    triangles_.reserve(bins.size());
    std::vector<uint64_t> chunks;
    for (const auto& b : bins) {
      if (chunks.empty() || chunks.back() != b.first) {
        chunks.push_back(b.first);
        chunkStart_.push_back(triangles_.size());
      }
      triangles_.push_back(b.second);
    }
    chunkStart_.push_back(triangles_.size());
    chunks_ = chunks;
    return chunks;
  }

  std::unique_ptr<ChunkWorker> makeWorker() const override {
    return std::make_unique<Worker>(*this);
  }

 private:
  static int64_t clampToInt(double v) {
    if (!(v > -1e15)) return -1;  // also catches NaN
    if (v > 1e15) return int64_t{1} << 50;
    return static_cast<int64_t>(v);
  }

  std::array<double[3], 3> vertices(size_t t) const {
    std::array<double[3], 3> v;
    for (int i = 0; i < 3; ++i) {
      const size_t idx = mesh_.indices[3 * t + static_cast<size_t>(i)];
      for (int k = 0; k < 3; ++k) v[i][k] = grid_[3 * idx + static_cast<size_t>(k)];
    }
    return v;
  }

  class Worker final : public ChunkWorker {
   public:
    explicit Worker(const MeshSource& s) : s_(s) {
      const int bricksPerSide = 1 << (s.chunkLevels_ - 2);
      dense_.assign(size_t{1} << (3 * (s.chunkLevels_ - 2)), 0);
      spread_.resize(static_cast<size_t>(bricksPerSide));
      for (int i = 0; i < bricksPerSide; ++i)
        spread_[i] = static_cast<uint32_t>(detail::spreadBits3(static_cast<uint64_t>(i)));
      // line_[d][p][q]: the brick's voxels with the coordinates after d
      // equal to p and q; range_[d][a][b]: those with coordinate d in [a, b].
      for (int d = 0; d < 3; ++d) {
        for (uint32_t p = 0; p < 4; ++p) {
          for (uint32_t q = 0; q < 4; ++q) {
            line_[d][p][q] = range_[d][p][q] = 0;
            for (uint32_t i = 0; i < 64; ++i) {
              const uint32_t xyz[3] = {i & 3, i >> 2 & 3, i >> 4};
              const uint64_t bit = 1ULL << detail::leafBit(xyz[0], xyz[1], xyz[2]);
              if (xyz[(d + 1) % 3] == p && xyz[(d + 2) % 3] == q) line_[d][p][q] |= bit;
              if (p <= xyz[d] && xyz[d] <= q) range_[d][p][q] |= bit;
            }
          }
        }
      }
    }

    Status leaves(uint64_t chunk, std::vector<LeafEntry>& out) override {
      out.clear();
      const auto it = std::lower_bound(s_.chunks_.begin(), s_.chunks_.end(), chunk);
      if (it == s_.chunks_.end() || *it != chunk) return Status::ok();
      const size_t ci = static_cast<size_t>(it - s_.chunks_.begin());
      uint32_t cx, cy, cz;
      detail::mortonDecode(chunk, cx, cy, cz);
      const int C = s_.chunkLevels_;
      const int64_t base[3] = {int64_t{cx} << C, int64_t{cy} << C, int64_t{cz} << C};
      const int64_t lo[3] = {base[0], base[1], base[2]};
      const int64_t hi[3] = {base[0] + (int64_t{1} << C) - 1, base[1] + (int64_t{1} << C) - 1,
                             base[2] + (int64_t{1} << C) - 1};
      touched_.clear();
      uint64_t* dense = dense_.data();
      const uint32_t* spread = spread_.data();
      for (size_t k = s_.chunkStart_[ci]; k < s_.chunkStart_[ci + 1]; ++k) {
        const detail::TriangleVoxelizer tri(s_.vertices(s_.triangles_[k]).data());
        tri.voxelizeSpans(
            lo, hi, columns_,
            [&](int d, const int64_t* c, int64_t last) {
              const int d1 = (d + 1) % 3, d2 = (d + 2) % 3;
              const uint32_t l1 = static_cast<uint32_t>(c[d1] - base[d1]),
                             l2 = static_cast<uint32_t>(c[d2] - base[d2]);
              const uint32_t first = static_cast<uint32_t>(c[d] - base[d]),
                             end = static_cast<uint32_t>(last - base[d]);
              const uint64_t line = line_[d][l1 & 3][l2 & 3];
              const uint32_t rest = spread[l1 >> 2] << d1 | spread[l2 >> 2] << d2;
              for (uint32_t b = first >> 2; b <= end >> 2; ++b) {
                const uint32_t from = b == first >> 2 ? first & 3 : 0,
                               to = b == end >> 2 ? end & 3 : 3;
                const uint32_t idx = rest | spread[b] << d;
                if (dense[idx] == 0) touched_.push_back(idx);
                dense[idx] |= line & range_[d][from][to];
              }
            },
            [&](int64_t x, int64_t y, int64_t z) {
              const uint32_t lx = static_cast<uint32_t>(x - base[0]),
                             ly = static_cast<uint32_t>(y - base[1]),
                             lz = static_cast<uint32_t>(z - base[2]);
              const uint32_t idx = spread[lx >> 2] | spread[ly >> 2] << 1 | spread[lz >> 2] << 2;
              const uint64_t bit = 1ULL << detail::leafBit(lx & 3, ly & 3, lz & 3);
              if (dense[idx] == 0) touched_.push_back(idx);
              dense[idx] |= bit;
            });
      }
      std::sort(touched_.begin(), touched_.end());
      out.reserve(touched_.size());
      for (uint32_t idx : touched_) {
        out.push_back({idx, dense[idx]});
        dense[idx] = 0;
      }
      return Status::ok();
    }

   private:
    const MeshSource& s_;
    std::vector<uint64_t> dense_;
    std::vector<uint32_t> spread_;
    std::vector<uint32_t> touched_;
    std::vector<detail::ColumnRange> columns_;
    uint64_t line_[3][4][4];
    uint64_t range_[3][4][4];
  };

  const TriangleMesh& mesh_;
  int levels_;
  GridTransform transform_;
  std::vector<double> grid_;  // vertex positions in grid coordinates
  int chunkLevels_ = 0;
  std::vector<uint64_t> chunks_;
  std::vector<size_t> chunkStart_;
  std::vector<uint32_t> triangles_;
};

}  // namespace

Status checkMesh(const TriangleMesh& mesh) {
  if (mesh.positions.size() % 3 != 0)
    return invalidInput("positions are not a multiple of 3 floats");
  if (mesh.indices.size() % 3 != 0) return invalidInput("indices are not a multiple of 3");
  if (mesh.triangleCount() == 0) return invalidInput("the mesh has no triangles");
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    if (!std::isfinite(mesh.positions[i])) {
      const size_t v = i / 3;
      return invalidInput("vertex " + std::to_string(v) + " has a non-finite coordinate (" +
                          fmt(mesh.positions[3 * v]) + ", " + fmt(mesh.positions[3 * v + 1]) +
                          ", " + fmt(mesh.positions[3 * v + 2]) + ")");
    }
  }
  const size_t n = mesh.vertexCount();
  for (size_t i = 0; i < mesh.indices.size(); ++i) {
    if (mesh.indices[i] >= n) {
      return invalidInput("triangle " + std::to_string(i / 3) + " references vertex " +
                          std::to_string(mesh.indices[i]) + " but the mesh has " +
                          std::to_string(n) + " vertices");
    }
  }
  return Status::ok();
}

Result<GridTransform> fitMesh(const TriangleMesh& mesh, int levels, const MeshFit& fit) {
  if (levels < kMinLevels || levels > kMaxLevels) {
    return invalidArgument("levels " + std::to_string(levels) + " outside [" +
                           std::to_string(kMinLevels) + ", " + std::to_string(kMaxLevels) + "]");
  }
  double lo[3], hi[3];
  if (fit.useBox) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = fit.boxMin[k];
      hi[k] = fit.boxMax[k];
      if (!std::isfinite(lo[k]) || !std::isfinite(hi[k]) || hi[k] < lo[k]) {
        return invalidArgument("bounding box: max must be finite and >= min on every axis");
      }
    }
  } else {
    LSVDAG_RETURN_IF_ERROR(checkMesh(mesh));
    for (int k = 0; k < 3; ++k) {
      lo[k] = hi[k] = mesh.positions[static_cast<size_t>(k)];
    }
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
      const double p = mesh.positions[i];
      lo[i % 3] = std::min(lo[i % 3], p);
      hi[i % 3] = std::max(hi[i % 3], p);
    }
  }
  const double side = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  const std::string what = fit.useBox ? "bounding box" : "the mesh";
  if (!std::isfinite(side)) {
    return invalidArgument(what + ": its extent (max - min) " + detail::formatNumber(side) +
                           " is past what a double holds; keep coordinates within +-1e300");
  }
  if (!(side > 0)) {
    return fit.useBox
               ? invalidArgument("bounding box has zero extent: min equals max on every axis")
               : invalidInput(
                     "the mesh has zero extent (all vertices coincide); pass an explicit box");
  }
  GridTransform t;
  for (int k = 0; k < 3; ++k) t.origin[k] = 0.5 * (lo[k] + hi[k]) - 0.5 * side;
  t.voxelSize = side / static_cast<double>(int64_t{1} << levels);
  // Voxels must be told apart at the box's coordinates: a double resolves
  // about 2.2e-16 of a coordinate's magnitude.
  const double far = std::max({std::fabs(lo[0]), std::fabs(lo[1]), std::fabs(lo[2]),
                               std::fabs(hi[0]), std::fabs(hi[1]), std::fabs(hi[2])});
  if (!(t.voxelSize >= 1e-12 * far) || !std::isnormal(t.voxelSize)) {
    return invalidArgument(
        what + ": a side of " + detail::formatNumber(side) + " at " + std::to_string(levels) +
        " levels gives voxels of " + detail::formatNumber(t.voxelSize) +
        ", too small to place at coordinates as large as " + detail::formatNumber(far) +
        " (voxels must be at least 1e-12 of them, and a normal double)");
  }
  return t;
}

Result<std::unique_ptr<VoxelSource>> makeMeshSource(const TriangleMesh& mesh, int levels,
                                                    const MeshFit& fit) {
  LSVDAG_RETURN_IF_ERROR(checkMesh(mesh));
  LSVDAG_ASSIGN_OR_RETURN(GridTransform t, fitMesh(mesh, levels, fit));
  return std::unique_ptr<VoxelSource>(std::make_unique<MeshSource>(mesh, levels, t));
}

}  // namespace lsvdag
