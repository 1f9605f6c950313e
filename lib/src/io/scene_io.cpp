// io::readScene(): any scene file into a Dag, by extension (lsvdag/io/scene_io.h).
#include "lsvdag/io/scene_io.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "core/text.h"
#include "lsvdag/io/mesh_io.h"
#include "lsvdag/io/nanovdb_io.h"
#include "lsvdag/io/paper_compact_io.h"
#include "lsvdag/io/svdag_io.h"

namespace lsvdag::io {
namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

bool hasExtension(const std::string& path, const std::string& ext) {
  if (path.size() < ext.size()) return false;
  std::string tail = path.substr(path.size() - ext.size());
  for (char& c : tail) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return tail == ext;
}

std::string baseName(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// The status, its message beginning with the path.
Status withPath(const std::string& path, const Status& s) {
  if (s.message().rfind(path, 0) == 0) return s;  // already names the file
  return Status(s.code(), path + ": " + s.message());
}

Status checkOptions(const std::string& path, SceneFormat format, const SceneOptions& o) {
  if (format == SceneFormat::kUnknown) {
    return invalidArgument(path +
                           ": not a scene file this library reads (by extension: .obj .ply .stl "
                           ".drc .gltf .glb .vdb .svdag .esvdag .ssvdag .lsvdag)");
  }
  if (format == SceneFormat::kNvdb) {
    return invalidArgument(path +
                           ": NanoVDB input is not read (.nvdb is an output format only); read "
                           "the .vdb or .lsvdag file it was made from");
  }
  const bool built = builtFromVoxels(format);
  if (format == SceneFormat::kMesh && o.levels == 0) {
    return invalidArgument(path + ": a mesh needs the levels of its scene (3 to 20)");
  }
  if (!built && o.levels != 0) {
    return invalidArgument(path + ": a " + sceneFormatName(format) +
                           " file has its own levels; levels apply to meshes and .vdb files");
  }
  if (o.levels != 0 && (o.levels < kMinLevels || o.levels > kMaxLevels)) {
    return invalidArgument(path + ": levels " + std::to_string(o.levels) + " outside [" +
                           std::to_string(kMinLevels) + ", " + std::to_string(kMaxLevels) + "]");
  }
  if (o.fit.useBox && format != SceneFormat::kMesh) {
    return invalidArgument(path + ": a box to fit applies to meshes only");
  }
  if (format != SceneFormat::kVdb &&
      (!o.grid.empty() || o.voxels != VdbVoxels::kAuto || o.threshold)) {
    return invalidArgument(path +
                           ": a grid, a voxel selection and a threshold apply to .vdb files only");
  }
  return Status::ok();
}

// The "options" metadata of a voxelized mesh.
std::string meshOptionsText(int levels, const MeshFit& fit) {
  std::string text = "levels=" + std::to_string(levels) + " voxelization=conservative-surface";
  if (!fit.useBox) return text + " fit=bounding-box-cube";
  text += " bbox=";
  for (size_t i = 0; i < 6; ++i) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%s%.17g", i ? "," : "",
                  i < 3 ? fit.boxMin[i] : fit.boxMax[i - 3]);
    text += buf;
  }
  return text;
}

// Builds `source` with the options, once the input is in memory.
Result<BuildResult> build(const std::string& path, VoxelSource& source, const SceneOptions& o) {
  BuildOptions b = o.build;
  if (o.buildMemoryLimit) b.memoryLimit = o.buildMemoryLimit();
  Result<BuildResult> built = buildDag(source, b);
  if (!built) return withPath(path, built.status());
  return built;
}

Status readMeshScene(const std::string& path, const SceneOptions& o, Scene& scene) {
  const auto start = Clock::now();
  LSVDAG_ASSIGN_OR_RETURN(MeshFile file, readMeshFile(path));
  const TriangleMesh& mesh = file.mesh;
  const auto read = Clock::now();
  auto source = makeMeshSource(mesh, o.levels, o.fit);
  if (!source) return withPath(path, source.status());
  Result<BuildResult> attempt = build(path, **source, o);
  if (!attempt && o.fit.useBox && attempt.status().code() == StatusCode::kInvalidInput &&
      attempt.status().message().find("the scene is empty") != std::string::npos) {
    // Say where the box is against the mesh.
    std::string text = "; no triangle meets the box [";
    for (int k = 0; k < 6; ++k) {
      text += (k == 3 ? ", "
               : k    ? " "
                      : "") +
              detail::formatNumber(k < 3 ? o.fit.boxMin[k] : o.fit.boxMax[k - 3]);
    }
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
      lo[i % 3] = std::min(lo[i % 3], double(mesh.positions[i]));
      hi[i % 3] = std::max(hi[i % 3], double(mesh.positions[i]));
    }
    text += "] of the --bbox; the mesh lies in [";
    for (int k = 0; k < 6; ++k) {
      text += (k == 3 ? ", " : k ? " " : "") + detail::formatNumber(k < 3 ? lo[k] : hi[k - 3]);
    }
    return Status(attempt.status().code(), attempt.status().message() + text + "]");
  }
  LSVDAG_ASSIGN_OR_RETURN(BuildResult built, std::move(attempt));
  scene.dag = std::move(built.dag);
  scene.stats.build = built.stats;
  scene.stats.readSeconds = seconds(start, read);
  scene.stats.buildSeconds = seconds(read, Clock::now());
  scene.stats.triangles = mesh.triangleCount();
  scene.metadata = std::move(file.metadata);  // a glTF scene's make-up
  scene.metadata[kMetaOptions] = meshOptionsText(o.levels, o.fit);
  scene.notes = std::move(file.notes);
  return Status::ok();
}

Status readVdbScene(const std::string& path, const SceneOptions& o, Scene& scene) {
  const auto start = Clock::now();
  VdbImportOptions vo;
  vo.grid = o.grid;
  vo.voxels = o.voxels;
  vo.threshold = o.threshold;
  vo.minLevels = o.levels;
  vo.readMemoryLimit = o.build.memoryLimit;
  vo.progress = o.build.progress;
  LSVDAG_ASSIGN_OR_RETURN(VdbImport vdb, openVdb(path, vo));
  const auto read = Clock::now();
  LSVDAG_ASSIGN_OR_RETURN(BuildResult built, build(path, *vdb.source, o));
  scene.dag = std::move(built.dag);
  scene.stats.build = built.stats;
  scene.stats.readSeconds = seconds(start, read);
  scene.stats.buildSeconds = seconds(read, Clock::now());
  scene.metadata = vdb.metadata;
  scene.notes = vdb.notes;
  std::string options = "levels=" + std::to_string(scene.dag.levels) + " grid=" + vdb.gridName;
  options += " voxels=" + vdb.metadata[kVdbMetaVoxels];
  if (o.threshold) options += " threshold=" + std::to_string(*o.threshold);
  scene.metadata[kMetaOptions] = options;
  return Status::ok();
}

}  // namespace

SceneFormat sceneFormatOf(const std::string& path) {
  if (isMeshPath(path)) return SceneFormat::kMesh;
  if (isVdbPath(path)) return SceneFormat::kVdb;
  if (hasExtension(path, ".svdag")) return SceneFormat::kSvdag;
  if (hasExtension(path, ".esvdag")) return SceneFormat::kEsvdag;
  if (hasExtension(path, ".ssvdag")) return SceneFormat::kSsvdag;
  if (hasExtension(path, ".lsvdag")) return SceneFormat::kLsvdag;
  if (isNanoVdbPath(path)) return SceneFormat::kNvdb;
  return SceneFormat::kUnknown;
}

const char* sceneFormatName(SceneFormat format) {
  switch (format) {
    case SceneFormat::kMesh:
      return "mesh";
    case SceneFormat::kVdb:
      return ".vdb";
    case SceneFormat::kSvdag:
      return ".svdag";
    case SceneFormat::kEsvdag:
      return ".esvdag";
    case SceneFormat::kSsvdag:
      return ".ssvdag";
    case SceneFormat::kLsvdag:
      return ".lsvdag";
    case SceneFormat::kNvdb:
      return ".nvdb";
    case SceneFormat::kUnknown:
      break;
  }
  return "unknown";
}

Result<Scene> readScene(const std::string& path, const SceneOptions& options) {
  const SceneFormat format = sceneFormatOf(path);
  LSVDAG_RETURN_IF_ERROR(checkOptions(path, format, options));
  if (options.build.progress && !options.build.progress(Progress{"read", 0, 0, 0})) {
    return cancelled(path + ": cancelled before reading");
  }
  Scene scene;
  scene.format = format;
  switch (format) {
    case SceneFormat::kMesh:
      LSVDAG_RETURN_IF_ERROR(readMeshScene(path, options, scene));
      break;
    case SceneFormat::kVdb:
      LSVDAG_RETURN_IF_ERROR(readVdbScene(path, options, scene));
      break;
    case SceneFormat::kSvdag: {
      const auto start = Clock::now();
      LSVDAG_ASSIGN_OR_RETURN(scene.dag, readSvdag(path));
      scene.stats.readSeconds = seconds(start, Clock::now());
      scene.metadata[kMetaOptions] = "levels=" + std::to_string(scene.dag.levels) + " from=svdag";
      break;
    }
    case SceneFormat::kEsvdag:
    case SceneFormat::kSsvdag: {
      const auto start = Clock::now();
      LSVDAG_ASSIGN_OR_RETURN(scene.dag, readPaperCompact(path));
      scene.stats.readSeconds = seconds(start, Clock::now());
      scene.metadata[kMetaOptions] = "levels=" + std::to_string(scene.dag.levels) + " from=" +
                                     (format == SceneFormat::kEsvdag ? "esvdag" : "ssvdag");
      break;
    }
    case SceneFormat::kLsvdag: {
      const auto start = Clock::now();
      LSVDAG_ASSIGN_OR_RETURN(FileContents file, readFile(path));
      scene.stats.readSeconds = seconds(start, Clock::now());
      scene.dag = std::move(file.dag);
      scene.metadata = std::move(file.info.metadata);
      return scene;  // the file's own metadata
    }
    case SceneFormat::kNvdb:  // refused by checkOptions()
    case SceneFormat::kUnknown:
      return internalError(path + ": unknown scene format");
  }
  scene.metadata[kMetaSource] = baseName(path);
  return scene;
}

}  // namespace lsvdag::io
