// OpenVDB files as voxel sources, and Dags back into OpenVDB files (lsvdag::io).
//
// Import: one grid of a .vdb file becomes a VoxelSource that buildDag()
// consumes chunk by chunk. The source walks the grid's 8^3 leaf nodes (each is
// one height-3 subtree of the Dag) and its tiles; it never copies the grid
// into a second dense or full structure.
//
// Which voxels are set (VdbVoxels), in the grid's index space:
//   active    every active voxel and every voxel of an active tile. With a
//             threshold T (scalar grids only): only those whose value is > T.
//   surface   (scalar grids) every voxel v with value(v) < 0 that has at
//             least one of its 6 face neighbours n with value(n) >= 0.
//   interior  (scalar grids) every voxel with value < 0.
//   auto      surface for level sets (grid class "level set"), active for
//             every other grid; active when a threshold is given.
// In surface and interior modes, values come from the whole tree as a
// ValueAccessor reads them: active and inactive voxels, tiles (active or
// not) and the background outside the tree. A NaN value is neither inside
// (< 0) nor outside (>= 0). Interior tiles are filled brick by brick without
// visiting their voxels; a negative tile contributes surface voxels only on
// its faces. A negative background makes the interior unbounded: an error.
//
// Supported grid types: FloatGrid, DoubleGrid (all modes), BoolGrid and
// MaskGrid (active mode without threshold; for a BoolGrid the values are
// ignored, only the active states count). Other grid types are refused with
// kInvalidInput naming the type.
//
// Placement: let [lo, hi] be the index-space bounding box of the selected
// voxels. The index origin (the OpenVDB index of our voxel (0,0,0)) is lo
// rounded down, per axis, to a multiple of 8, so that every OpenVDB leaf maps
// onto one height-3 node. The levels L are the smallest L >= 3 with
// 2^L >= max(hi - origin + 1), raised to minLevels if that is larger.
// Only linear transforms with a uniform positive scale and no rotation or
// shear are accepted; an OpenVDB voxel is centred on its world position, so
// the GridTransform origin is world(index origin) - voxelSize / 2 per axis.
//
// Export: a Dag becomes a MaskGrid (or a BoolGrid, for readers such as the
// Python bindings that cannot read mask grids) whose leaves are built directly
// from the Dag's height-3 nodes, so export time grows with the number of
// leaves, not voxels. The metadata entries written by the import (kVdbMeta*)
// let the export restore the input's exact index coordinates and transform.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lsvdag/api.h"
#include "lsvdag/build.h"
#include "lsvdag/dag.h"
#include "lsvdag/format.h"
#include "lsvdag/progress.h"
#include "lsvdag/status.h"

namespace lsvdag::io {

/// Which voxels of a grid an import sets (see the file comment).
enum class VdbVoxels {
  kAuto,
  kActive,
  kSurface,
  kInterior,
};

/// "auto", "active", "surface" or "interior".
LSVDAG_API const char* vdbVoxelsName(VdbVoxels voxels);

/// Parses a vdbVoxelsName(); kInvalidArgument listing the valid names otherwise.
LSVDAG_API Result<VdbVoxels> parseVdbVoxels(const std::string& name);

/// Metadata keys an import returns (for the .lsvdag META section) and an export reads.
constexpr const char* kVdbMetaGrid = "vdb.grid";            // grid name
constexpr const char* kVdbMetaClass = "vdb.class";          // "level set", "fog volume", ...
constexpr const char* kVdbMetaVoxels = "vdb.voxels";        // mode used: active|surface|interior
constexpr const char* kVdbMetaThreshold = "vdb.threshold";  // %.17g, only with a threshold
constexpr const char* kVdbMetaIndexOrigin =
    "vdb.index_origin";                                         // "x y z": index of our voxel 0,0,0
constexpr const char* kVdbMetaTranslation = "vdb.translation";  // "x y z", %.17g each

struct VdbImportOptions {
  /// Grid to import; empty: the only grid, or the first that listVdbGrids()
  /// lists (with a note). Used by openVdb() only.
  std::string grid;
  VdbVoxels voxels = VdbVoxels::kAuto;
  /// Active mode only (scalar grids): keep active values > threshold.
  std::optional<double> threshold;
  /// Lower bound on the scene's levels L (0: none). Never lowers L.
  int minLevels = 0;
  /// OpenVDB trusts the bytes inside a grid: a damaged file can make it
  /// abort, crash, allocate without bound or loop. With `checkedRead`
  /// (the default), openVdb() first reads the whole grid in a child process
  /// (fork(); its output closed) limited to `readMemoryLimit` bytes, or 256
  /// times the file's size when that is less (at least 256 MiB), plus 1 GiB
  /// of address space for code and thread stacks, and to
  /// `readSeconds` of wall-clock time; only when that read succeeds does
  /// this process read the grid. The cost is a second read of the grid.
  /// Fork from a process whose other threads hold no OpenVDB locks (the
  /// apps read their inputs first). Used by openVdb() only.
  bool checkedRead = true;
  /// 0: half of the physical memory.
  uint64_t readMemoryLimit = 0;
  /// 0: 60 s plus 1 s per 16 MiB of the file.
  double readSeconds = 0;
  /// Polled about ten times a second during the checked read (phase
  /// "read"); false cancels it (kCancelled).
  ProgressCallback progress;
};

struct VdbImport {
  /// The scene, ready for buildDag(). Keeps the grid alive; for a file opened
  /// by openVdb() with delayed loading, the file must not change while the
  /// source exists.
  std::unique_ptr<VoxelSource> source;
  std::string gridName;
  std::string gridClass;  // OpenVDB's name of the class: "level set", "fog volume", "unknown", ...
  std::string gridType;   // OpenVDB's name of the grid type, e.g. "Tree_float_5_4_3"
  VdbVoxels voxels = VdbVoxels::kActive;  // the mode used (never kAuto)
  /// OpenVDB index of the scene's voxel (0,0,0) (a multiple of 8 per axis).
  std::array<int32_t, 3> indexOrigin{};
  /// Exact number of voxels the source sets.
  uint64_t voxelCount = 0;
  /// Things the caller may want to tell the user (e.g. which grid was chosen).
  std::vector<std::string> notes;
  /// The kVdbMeta* entries describing this import.
  Metadata metadata;
};

/// Names of the grids in the file at `path`, as OpenVDB lists them: sorted by
/// name, a repeated name with a "[N]" suffix (each one selects its grid).
/// Before OpenVDB reads the file, its header, file metadata and table of
/// grids are checked (a truncated file is refused here); OpenVDB itself
/// trusts the bytes inside a grid, so a file damaged there may still make it
/// fail late or allocate much memory. Fails with kIoError (missing or
/// unreadable file, a directory) or kInvalidInput (not an OpenVDB file, or a
/// truncated or malformed one), each naming the path.
LSVDAG_API Result<std::vector<std::string>> listVdbGrids(const std::string& path);

/// Opens one grid of the file at `path` (with delayed loading of voxel values)
/// and makes a source over it. Fails as listVdbGrids(); with kInvalidInput for
/// a file without grids, an unsupported grid type or transform, a negative
/// background in interior mode, or no selected voxel; kInvalidArgument for an
/// unknown grid name (the message lists the names that exist), a threshold
/// that is not finite or given for a non-scalar grid or outside active mode,
/// surface/interior mode on a non-scalar grid, or minLevels < 0; kOutOfRange
/// when the selected voxels (or minLevels) need more than kMaxLevels levels.
/// Every message names the path and the grid. With `checkedRead`, a grid
/// that OpenVDB's reader cannot read within the limits (it throws, crashes,
/// needs more memory or time) is kInvalidInput saying so.
LSVDAG_API Result<VdbImport> openVdb(const std::string& path, const VdbImportOptions& options = {});

/// Whether `path` ends in ".vdb" (case-insensitive).
LSVDAG_API bool isVdbPath(const std::string& path);

enum class VdbGridType {
  kMask,  // openvdb::MaskGrid (the smallest)
  kBool,  // openvdb::BoolGrid, every active voxel true
};

struct VdbExportOptions {
  /// BoolGrid by default: every OpenVDB reader opens it (Debian's pyopenvdb,
  /// for one, cannot read a MaskGrid, which is about half the memory).
  VdbGridType type = VdbGridType::kBool;
  std::string gridName = "voxels";
  /// Export height-`lod` voxels: each node of that height becomes one voxel
  /// of size voxelSize * 2^lod (max-pooling). 0 exports the voxels themselves.
  int lod = 0;
  /// The scene's file metadata. kVdbMetaIndexOrigin and kVdbMetaTranslation,
  /// when both present, consistent with the Dag's transform and lod == 0,
  /// restore the imported grid's index coordinates and transform; otherwise
  /// the index origin is 0 and the translation origin + voxelSize / 2. Every
  /// entry is also stored as grid metadata "lsvdag_<key>": a string, except
  /// "error", stored as a float when it parses as a number.
  Metadata metadata;
  /// The memory the grid may take; 0: half of the physical memory. OpenVDB
  /// holds the whole grid in memory, and its size is known before it is
  /// built (vdbExportBytes()): past the limit the export is refused.
  uint64_t memoryLimit = 0;
  /// Called as leaves are made (phase "export", done and total in leaves);
  /// false cancels (kCancelled).
  ProgressCallback progress;
};

/// About how many bytes OpenVDB takes for the grid of `dag` exported at
/// level of detail `lod`: its leaves (one per occurrence of a node of height
/// 3 + lod in the expanded scene, counted on the Dag without expanding it)
/// and the internal nodes above them, at the sizes of `type`'s node types.
/// A double: the figure of a huge scene passes 2^64.
LSVDAG_API double vdbExportBytes(const Dag& dag, VdbGridType type, int lod = 0);

/// Writes `dag` as a one-grid OpenVDB file: to a temporary file next to
/// `path`, then renamed over it, so a failure leaves no partial file. The
/// grid records the producer ("liblsvdag <version>") as its creator.
/// Fails as exportGrid() (see vdb_grid.h), or with kIoError naming the path
/// and the system's reason.
LSVDAG_API Status writeVdb(const std::string& path, const Dag& dag,
                           const VdbExportOptions& options = {});

}  // namespace lsvdag::io
