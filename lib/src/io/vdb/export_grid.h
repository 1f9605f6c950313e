// The OpenVDB export's grid as a FloatGrid, for the NanoVDB export
// (nanovdb_export.cpp), which converts it: built from the Dag as exportGrid()
// builds its MaskGrid and BoolGrid (lsvdag/io/vdb_grid.h), one leaf per
// height-3 node.
#pragma once

#include <openvdb/openvdb.h>

#include "lsvdag/dag.h"
#include "lsvdag/io/vdb_io.h"
#include "lsvdag/status.h"

namespace lsvdag::detail {

/// Frees the nodes of `grid`'s tree one by one (RootNode::clear()), which
/// allocates nothing. OpenVDB's Tree destructor first gathers the nodes into
/// vectors and deletes them on TBB threads: after memory ran out, that
/// allocation or thread start throws, in a destructor, and ends the process.
/// Called on the grids dropped on the way out of a failure, and on the grids
/// the NanoVDB export has converted.
template <typename GridT>
void releaseNodes(GridT& grid) {
  grid.tree().root().clear();
}

/// exportGrid() with a FloatGrid (options.type is not read): active voxels
/// 1, inactive ones and the background 0, class fog volume; the same
/// voxels, transform, level of detail, metadata and failures. The memory
/// limit is checked against the FloatGrid alone.
Result<openvdb::FloatGrid::Ptr> exportFloatGrid(const Dag& dag,
                                                const io::VdbExportOptions& options);

}  // namespace lsvdag::detail
