// Reading .nvdb and .vdb files back in the tests: a NanoVDB grid's active
// voxels (read with nanovdb::io::readGrid), an OpenVDB file's, and NanoVDB's
// own checks (GridValidator, full checksum). Header-only; the test target
// links lsvdag_nanovdb (NanoVDB's headers) and OpenVDB.
#pragma once

#include <nanovdb/NanoVDB.h>
#include <nanovdb/util/GridChecksum.h>
#include <nanovdb/util/GridHandle.h>
#include <nanovdb/util/GridValidator.h>
#include <nanovdb/util/IO.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace lsvdag::testing {

using IndexCoords = std::vector<std::array<int32_t, 3>>;

/// The first grid of a .nvdb file (throws what readGrid() throws).
inline nanovdb::GridHandle<nanovdb::HostBuffer> readNanoVdb(const std::string& path) {
  return nanovdb::io::readGrid<nanovdb::HostBuffer>(path);
}

/// Every active voxel of a NanoVDB grid whose leaves hold them all (the
/// export makes no tiles; an active tile would show as a count mismatch
/// against activeVoxelCount()), in sorted order. Each voxel's value goes to
/// `check`, with its coordinates.
template <typename BuildT, typename CheckT>
IndexCoords nanoActiveVoxels(const nanovdb::NanoGrid<BuildT>& grid, CheckT&& check) {
  const auto& tree = grid.tree();
  IndexCoords out;
  out.reserve(grid.activeVoxelCount());
  const auto* leaves = tree.getFirstLeaf();
  for (uint32_t i = 0; i < tree.nodeCount(0); ++i) {
    for (auto it = leaves[i].beginValueOn(); it; ++it) {
      const nanovdb::Coord c = it.getCoord();
      check(c, *it);
      out.push_back({c[0], c[1], c[2]});
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

template <typename BuildT>
IndexCoords nanoActiveVoxels(const nanovdb::NanoGrid<BuildT>& grid) {
  return nanoActiveVoxels(grid, [](const nanovdb::Coord&, const auto&) {});
}

/// Every active voxel of an OpenVDB grid (tiles expanded), sorted.
template <typename GridT>
IndexCoords vdbActiveVoxels(const GridT& grid) {
  IndexCoords out;
  for (auto it = grid.cbeginValueOn(); it; ++it) {
    const openvdb::CoordBBox b = it.getBoundingBox();
    for (auto c = b.begin(); c; ++c) out.push_back({(*c).x(), (*c).y(), (*c).z()});
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// The only grid of a .vdb file (a MaskGrid or a BoolGrid, as lsvdag writes).
inline openvdb::GridBase::Ptr readVdbGrid(const std::string& path) {
  openvdb::initialize();
  openvdb::io::File file(path);
  file.open(false);
  openvdb::GridPtrVecPtr grids = file.getGrids();
  file.close();
  return grids && grids->size() == 1 ? grids->front() : openvdb::GridBase::Ptr();
}

inline IndexCoords vdbFileActiveVoxels(const std::string& path) {
  const openvdb::GridBase::Ptr g = readVdbGrid(path);
  if (auto b = openvdb::gridPtrCast<openvdb::BoolGrid>(g)) return vdbActiveVoxels(*b);
  if (auto m = openvdb::gridPtrCast<openvdb::MaskGrid>(g)) return vdbActiveVoxels(*m);
  return {};
}

/// NanoVDB's validator (detailed: every node) and its full checksum.
template <typename BuildT>
bool nanoGridChecksOut(const nanovdb::NanoGrid<BuildT>& grid) {
  return nanovdb::isValid(grid, /*detailed=*/true, /*verbose=*/false) &&
         nanovdb::validateChecksum(grid, nanovdb::ChecksumMode::Full);
}

}  // namespace lsvdag::testing
