// Independent references for the DagView tests: the max-pooled scene as a
// dense grid, an Amanatides-Woo walk of a ray through it, random scenes and
// random rays of every kind the view must handle.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "lsvdag/dag.h"
#include "lsvdag/encoding.h"
#include "lsvdag/format.h"
#include "lsvdag/view.h"
#include "support/test_support.h"

namespace lsvdag::testing {

struct ViewScene {
  int levels = 0;
  std::vector<Voxel> voxels;  // no duplicates
  Dag dag;
};

/// A random non-empty scene of 2^levels voxels per side: filled boxes, sphere
/// shells, scattered voxels and a copied region (so subtrees are shared).
ViewScene randomViewScene(uint64_t seed, int levels);

/// A scene whose nodes are the tops of others, for cross-level merging: a
/// random scene of levels - 1 in octant 0 and, in the first octant of
/// octant 7, the same at half the resolution with the symmetry `transform`
/// (a NodeTransform index) applied; with `fractal`, (x & y & z) == 0.
ViewScene selfSimilarViewScene(uint64_t seed, int levels, int transform, bool fractal = false);

/// The scene at level of detail `lod` as a dense grid of 2^(levels - lod)
/// cells per side; a cell is solid when any voxel inside it is set.
class PooledGrid {
 public:
  PooledGrid(int levels, const std::vector<Voxel>& voxels, int lod);

  int levels() const { return levels_; }
  int lod() const { return lod_; }
  uint32_t cellsPerSide() const { return n_; }
  /// False outside the grid.
  bool solid(int64_t cx, int64_t cy, int64_t cz) const;
  /// Solid cells with any voxel in the voxel box [lo, hi), in Morton order.
  std::vector<Voxel> cellsInBox(const Voxel& lo, const Voxel& hi) const;

 private:
  int levels_;
  int lod_;
  uint32_t n_;
  std::vector<uint8_t> cells_;
};

struct ReferenceHit {
  bool hit = false;
  double t = 0.0;
  Voxel cell{0, 0, 0};
  std::array<int, 3> normal{0, 0, 0};
  /// The walk came within rounding of an edge, a corner or an end of the
  /// ray, where either answer is right: not to be compared.
  bool tie = false;
};

/// The first solid cell of `grid` along `ray` within [tMin, tMax], by a 3D
/// DDA over the cells.
ReferenceHit referenceCast(const PooledGrid& grid, const Ray& ray);

/// `count` random rays for `scene`: from outside towards the scene, from
/// inside it, from inside a solid voxel, axis-parallel (one or two zero
/// direction components), rays that miss, and rays cut short by tMin/tMax.
std::vector<Ray> randomRays(Rng& rng, const ViewScene& scene, size_t count);

/// `dag` as a whole .lsvdag file in `encoding`, its node section stored
/// with `compression`; empty (and a test failure) when it cannot be encoded.
std::vector<uint8_t> encodedFile(const Dag& dag, NodeEncoding encoding,
                                 SectionCompression compression);

}  // namespace lsvdag::testing
