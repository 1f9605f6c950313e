// Test scenes for the format tests: voxel lists, a reference voxels -> Dag
// construction (an SVO, then lsvdag::reduce), and the coordinate hash the
// golden sidecars record.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "lsvdag/dag.h"

namespace lsvdag::test {

using Voxel = std::array<uint32_t, 3>;

/// A reduced, canonical Dag holding exactly `voxels` (duplicates ignored).
/// Each coordinate must be below 2^levels.
Dag dagFromVoxels(int levels, std::vector<Voxel> voxels, const GridTransform& transform = {});

/// The tree without any sharing, nodes in post-order: not canonical.
Dag svoFromVoxels(int levels, std::vector<Voxel> voxels, const GridTransform& transform = {});

/// Every set voxel of `dag`, sorted by x, then y, then z.
std::vector<Voxel> sortedVoxels(const Dag& dag);

/// xxh64 (seed 0) of the voxels sorted by (x, y, z), each written as three
/// little-endian uint32 (x, y, z): the "coords_xxh64" of golden sidecars.
uint64_t coordinateHash(std::vector<Voxel> voxels);

/// Structural equality of two Dags (levels, transform, every array).
bool sameDag(const Dag& a, const Dag& b);

// Scenes.
std::vector<Voxel> singleVoxelScene();           // L = 3
std::vector<Voxel> fewVoxelsScene();             // L = 5
std::vector<Voxel> sierpinskiScene(int levels);  // (x & y & z) == 0: maximal sharing
std::vector<Voxel> sphereShellScene(int levels, double inner, double outer);
std::vector<Voxel> randomScene(int levels, size_t count, uint64_t seed);
/// Random shapes in octant 0 and, in octant 7's first octant, the same
/// shapes at half the resolution (a voxel set wherever any of its 2³ block
/// is) with the symmetry `transform` (a NodeTransform index) applied: a
/// subtree equal to the top of another one, for cross-level merging.
std::vector<Voxel> selfCopyScene(int levels, uint64_t seed, int transform = 0);

}  // namespace lsvdag::test
