// Any scene file the library reads, into a Dag (lsvdag::io target): a mesh
// voxelized (lsvdag/io/mesh_io.h, lsvdag/mesh.h), one grid of a .vdb file
// imported (lsvdag/io/vdb_io.h), the paper tool's .svdag
// (lsvdag/io/svdag_io.h), .esvdag or .ssvdag (lsvdag/io/paper_compact_io.h)
// or a .lsvdag file (lsvdag/format.h), chosen by the file's extension. The command-line tools read
// their inputs through it.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "lsvdag/api.h"
#include "lsvdag/build.h"
#include "lsvdag/dag.h"
#include "lsvdag/format.h"
#include "lsvdag/io/vdb_io.h"
#include "lsvdag/mesh.h"
#include "lsvdag/status.h"

namespace lsvdag::io {

/// The kinds of scene file readScene() reads.
enum class SceneFormat {
  kUnknown,
  kMesh,    // .obj .ply .stl .drc .gltf .glb, voxelized
  kVdb,     // .vdb: one OpenVDB grid
  kSvdag,   // the paper tool's .svdag
  kEsvdag,  // the paper tool's .esvdag (compact)
  kSsvdag,  // the paper tool's .ssvdag (compact, shared up to reflection)
  kLsvdag,  // .lsvdag
  kNvdb,    // .nvdb: a NanoVDB grid, written (nanovdb_io.h), never read
};

/// The format that `path`'s extension names (case-insensitive), or kUnknown.
LSVDAG_API SceneFormat sceneFormatOf(const std::string& path);

/// "mesh", ".vdb", ".svdag", ".esvdag", ".ssvdag", ".lsvdag", ".nvdb" or "unknown".
LSVDAG_API const char* sceneFormatName(SceneFormat format);

/// Whether readScene() builds a scene of this format from its voxels with
/// buildDag() (meshes and .vdb grids), so that the build's options apply.
inline bool builtFromVoxels(SceneFormat format) {
  return format == SceneFormat::kMesh || format == SceneFormat::kVdb;
}

struct SceneOptions {
  /// Levels L, 3 to 20: a mesh's scene is a cube of 2^L voxels per side
  /// (required); for a .vdb grid the least L to use (0: the grid's own
  /// extent decides, see VdbImportOptions::minLevels). .svdag, .esvdag,
  /// .ssvdag and .lsvdag files carry their own: must be 0.
  int levels = 0;
  /// Meshes only: where the scene cube goes (MeshFit; by default the
  /// bounding-box cube).
  MeshFit fit;
  /// .vdb only: the grid, which voxels, and a threshold, as in VdbImportOptions.
  std::string grid;
  VdbVoxels voxels = VdbVoxels::kAuto;
  std::optional<double> threshold;
  /// How meshes and .vdb grids are built (threads, chunk size, memory limit,
  /// spill directory, progress). `build.progress` also sees the "read" phase
  /// of every format and may cancel it.
  BuildOptions build;
  /// When set, called once the input is in memory and before the build
  /// starts; what it returns replaces build.memoryLimit (for a limit on the
  /// whole run: the limit less what the input took). Meshes and .vdb only.
  std::function<uint64_t()> buildMemoryLimit;
};

/// What reading a scene took.
struct SceneStats {
  double readSeconds = 0;   // reading the input file
  double buildSeconds = 0;  // voxelizing and building the DAG (meshes and .vdb; else 0)
  uint64_t triangles = 0;   // meshes: the triangles voxelized
  BuildStats build;         // meshes and .vdb: what the build cost
};

/// A scene and what it was made from, in the {dag, stats} shape of
/// BuildResult and LossyResult.
struct Scene {
  /// Canonical, except from a .lsvdag file whose nodes are not (readFile()
  /// does not reorder them).
  Dag dag;
  SceneFormat format = SceneFormat::kUnknown;
  /// Metadata for the scene's file: a .lsvdag file's own; otherwise how the
  /// scene was made: kMetaSource (the file's name without its folder) and
  /// kMetaOptions ("levels=10 voxelization=conservative-surface
  /// fit=bounding-box-cube", "levels=8 grid=ls voxels=surface", "levels=10
  /// from=svdag", "levels=10 from=ssvdag"), with the kVdbMeta* entries of a
  /// .vdb import and the kMetaSource{Meshes,Instances,Triangles} entries of a
  /// glTF scene (io::readMeshFile()).
  Metadata metadata;
  /// Things to tell the user, such as which grid of a .vdb file was chosen.
  std::vector<std::string> notes;
  SceneStats stats;
};

/// Reads the scene file at `path`, its format chosen by sceneFormatOf().
/// Meshes are read with readMesh() and voxelized with makeMeshSource() and
/// buildDag(); .vdb files are imported with openVdb() and built; .svdag
/// files are read with readSvdag(), .esvdag and .ssvdag files with
/// readPaperCompact() and .lsvdag files with readFile().
///
/// Fails with kInvalidArgument naming the path for an unknown extension
/// (the message lists the known ones), a .nvdb file (NanoVDB output is
/// written, not read), a mesh without `levels`, `levels`
/// outside [3, 20] or given for a file that has its own, `fit.useBox` for
/// anything but a mesh, or a grid, voxel selection or threshold for anything
/// but a .vdb file; kCancelled when `build.progress` asks to stop; otherwise
/// with the error of the reader or the build, its message beginning with
/// the path (kIoError for a missing or unreadable file, kInvalidInput for a
/// malformed one or an empty scene, kCorruptFile and kUnsupportedFormat from
/// the .lsvdag, .svdag, .esvdag and .ssvdag readers, ...).
LSVDAG_API Result<Scene> readScene(const std::string& path, const SceneOptions& options = {});

}  // namespace lsvdag::io
