// Dags as NanoVDB grid files (.nvdb), for NanoVDB's readers and GPU samplers
// (lsvdag::io). Output only: the library does not read .nvdb files.
//
// The grid is made as the .vdb export makes its grid (vdb_io.h, vdb_grid.h):
// the same voxels at the same index coordinates, the same transform (a
// uniform scale and a translation; a voxel centred on its world position)
// and the same level of detail, then converted with NanoVDB's
// openToNanoVDB() and written uncompressed (codec NONE), so that the grid in
// the file, after the file's header and grid metadata, is the bytes NanoVDB
// holds in memory: memory-map it or upload it as is.
//
// Grid types (NanoVdbGridType):
//   float  (default) a float fog volume (GRID_FOG_VOLUME): active voxels
//          1.0, background 0. What NanoVDB's samplers (SampleFromVoxels),
//          its HDDA ray marching and the examples that ship with it read.
//          About 2.1 KiB per 8^3 leaf.
//   mask   a ValueMask grid (class "topology"): the active states only,
//          about 96 bytes per leaf. NanoVDB's accessors tell active voxels
//          (isActive()); its value samplers do not apply.
// The grid's name is options.gridName; NanoVDB grids carry no string
// metadata, so the scene's metadata serves only to restore imported index
// coordinates, as in the .vdb export. Stats (bounding boxes, minimum and
// maximum) and the full checksum are computed, as NanoVDB's tools expect.
#pragma once

#include <cstdint>
#include <string>

#include "lsvdag/api.h"
#include "lsvdag/dag.h"
#include "lsvdag/format.h"
#include "lsvdag/progress.h"
#include "lsvdag/status.h"

namespace lsvdag::io {

enum class NanoVdbGridType {
  kFloat,  // nanovdb::FloatGrid, fog volume: 1 inside, 0 outside
  kMask,   // nanovdb::MaskGrid: topology only
};

/// "float" or "mask".
LSVDAG_API const char* nanoVdbGridTypeName(NanoVdbGridType type);

/// Parses a nanoVdbGridTypeName(); kInvalidArgument listing the valid names otherwise.
LSVDAG_API Result<NanoVdbGridType> parseNanoVdbGridType(const std::string& name);

struct NanoVdbExportOptions {
  NanoVdbGridType type = NanoVdbGridType::kFloat;
  /// At most 255 bytes are kept in the grid's header; a longer name is also
  /// stored whole as blind data (NanoVDB's rule).
  std::string gridName = "voxels";
  /// Export height-`lod` voxels: each node of that height becomes one voxel
  /// of size voxelSize * 2^lod (max-pooling). 0 exports the voxels themselves.
  int lod = 0;
  /// The scene's file metadata: restores an imported grid's index
  /// coordinates and transform as VdbExportOptions::metadata does.
  Metadata metadata;
  /// The memory the export may take; 0: half of the physical memory. The
  /// export holds an OpenVDB grid and the NanoVDB grid at once, and their
  /// size is known before either is built (nanoVdbExportBytes()): past the
  /// limit the export is refused.
  uint64_t memoryLimit = 0;
  /// Phases "export" (OpenVDB leaves made, done and total in leaves),
  /// "convert" (to NanoVDB) and "write"; false cancels (kCancelled).
  ProgressCallback progress;
};

/// About the most bytes the export of `dag` at level of detail `lod` holds at
/// once: the OpenVDB grid(s) it is made from and the NanoVDB grid, counted on
/// the Dag without expanding it. A double: a huge scene's passes 2^64.
LSVDAG_API double nanoVdbExportBytes(const Dag& dag, NanoVdbGridType type, int lod = 0);

/// About the bytes of the NanoVDB grid alone (the file is this plus about 200
/// bytes of header and grid metadata and the grid's name). Exact for a scene
/// whose index origin is a multiple of 4096 (every scene but an imported
/// grid's); otherwise the grid may need a few more internal nodes (264 KiB
/// per upper node of 4096^3 voxels, 33 KiB per lower node of 128^3).
LSVDAG_API double nanoVdbGridBytes(const Dag& dag, NanoVdbGridType type, int lod = 0);

/// Whether `path` ends in ".nvdb" (case-insensitive).
LSVDAG_API bool isNanoVdbPath(const std::string& path);

/// Writes `dag` as a one-grid NanoVDB file: to a temporary file next to
/// `path`, then renamed over it, so a failure leaves no partial file.
/// Fails with kInvalidArgument for a malformed Dag, a lod outside
/// [0, levels] or a transform that is not finite with a positive voxel size;
/// kOutOfRange past the memory limit (the message says which --lod fits) or
/// for index coordinates outside 32 bits; kOutOfMemory when an allocation
/// fails; kCancelled; kIoError naming the path and the system's reason when
/// a write fails. Every message begins with the path.
LSVDAG_API Status writeNanoVdb(const std::string& path, const Dag& dag,
                               const NanoVdbExportOptions& options = {});

}  // namespace lsvdag::io
