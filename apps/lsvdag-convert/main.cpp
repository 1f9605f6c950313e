// lsvdag-convert: meshes, OpenVDB grids and the paper tool's .svdag files to
// .lsvdag, and .lsvdag back to .vdb and .svdag.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <thread>

#include "CLI/CLI.hpp"
#include "app_support.h"
#include "lsvdag/build.h"
#include "lsvdag/format.h"
#include "lsvdag/io/mesh_io.h"
#include "lsvdag/io/svdag_io.h"
#include "lsvdag/io/vdb_io.h"
#include "lsvdag/mesh.h"

namespace {

using namespace lsvdag;
using Clock = std::chrono::steady_clock;

enum class Kind { kMesh, kVdb, kSvdag, kLsvdag, kUnknown };

const char* kindName(Kind k) {
  switch (k) {
    case Kind::kMesh:
      return "mesh";
    case Kind::kVdb:
      return ".vdb";
    case Kind::kSvdag:
      return ".svdag";
    case Kind::kLsvdag:
      return ".lsvdag";
    case Kind::kUnknown:
      break;
  }
  return "unknown";
}

bool hasExtension(const std::string& path, const std::string& ext) {
  if (path.size() < ext.size()) return false;
  std::string tail = path.substr(path.size() - ext.size());
  for (char& c : tail) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return tail == ext;
}

Kind kindOf(const std::string& path) {
  if (io::isMeshPath(path)) return Kind::kMesh;
  if (hasExtension(path, ".vdb")) return Kind::kVdb;
  if (hasExtension(path, ".svdag")) return Kind::kSvdag;
  if (hasExtension(path, ".lsvdag")) return Kind::kLsvdag;
  return Kind::kUnknown;
}

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

std::string baseName(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

Status withPath(const std::string& path, const Status& s) {
  if (s.message().rfind(path, 0) == 0) return s;  // already names the file
  return Status(s.code(), path + ": " + s.message());
}

struct Options {
  std::string input, output, statsPath;
  int levels = 0, threads = 0, chunkLevels = 0, lod = 0;
  std::vector<double> bbox;
  bool quiet = false, zstd = false;
  std::string grid, vdbVoxels, vdbType = "mask";
  std::optional<double> vdbThreshold;
};

// What the input became, plus what to say about it.
struct Loaded {
  Dag dag;
  Metadata metadata;
  uint64_t triangles = 0;
  std::vector<std::string> notes;
  double readSeconds = 0, buildSeconds = 0;  // build: voxelization and DAG construction
};

Result<Loaded> load(const Options& o, Kind kind, app::ProgressBar& bar) {
  Loaded out;
  BuildOptions build;
  build.threads = o.threads;
  build.chunkLevels = o.chunkLevels;
  build.progress = bar.callback();
  bar.update(Progress{"read", 0, 0});
  const auto start = Clock::now();
  auto built = [&](Clock::time_point read) {
    out.readSeconds = seconds(start, read);
    out.buildSeconds = seconds(read, Clock::now());
  };
  switch (kind) {
    case Kind::kMesh: {
      LSVDAG_ASSIGN_OR_RETURN(TriangleMesh mesh, io::readMesh(o.input));
      const auto read = Clock::now();
      MeshFit fit;
      std::string options =
          "levels=" + std::to_string(o.levels) + " voxelization=conservative-surface";
      if (!o.bbox.empty()) {
        fit.useBox = true;
        options += " bbox=";
        for (int k = 0; k < 3; ++k) {
          fit.boxMin[k] = o.bbox[static_cast<size_t>(k)];
          fit.boxMax[k] = o.bbox[static_cast<size_t>(k) + 3];
        }
        for (size_t i = 0; i < 6; ++i) {
          char buf[32];
          std::snprintf(buf, sizeof buf, "%s%.17g", i ? "," : "", o.bbox[i]);
          options += buf;
        }
      } else {
        options += " fit=bounding-box-cube";
      }
      auto source = makeMeshSource(mesh, o.levels, fit);
      if (!source) return withPath(o.input, source.status());
      auto dag = buildDag(**source, build);
      if (!dag) return withPath(o.input, dag.status());
      out.dag = std::move(dag).value();
      built(read);
      out.triangles = mesh.triangleCount();
      out.metadata[kMetaOptions] = options;
      break;
    }
    case Kind::kVdb: {
      io::VdbImportOptions vo;
      vo.grid = o.grid;
      vo.minLevels = o.levels;
      vo.threshold = o.vdbThreshold;
      if (o.vdbVoxels == "active") vo.voxels = io::VdbVoxels::kActive;
      if (o.vdbVoxels == "surface") vo.voxels = io::VdbVoxels::kSurface;
      if (o.vdbVoxels == "interior") vo.voxels = io::VdbVoxels::kInterior;
      LSVDAG_ASSIGN_OR_RETURN(io::VdbImport vdb, io::openVdb(o.input, vo));
      const auto read = Clock::now();
      auto dag = buildDag(*vdb.source, build);
      if (!dag) return withPath(o.input, dag.status());
      out.dag = std::move(dag).value();
      built(read);
      out.metadata = vdb.metadata;
      out.notes = vdb.notes;
      std::string options = "levels=" + std::to_string(out.dag.levels) + " grid=" + vdb.gridName;
      options += " voxels=" + vdb.metadata["vdb.voxels"];
      if (o.vdbThreshold) options += " threshold=" + std::to_string(*o.vdbThreshold);
      out.metadata[kMetaOptions] = options;
      break;
    }
    case Kind::kSvdag: {
      LSVDAG_ASSIGN_OR_RETURN(out.dag, io::readSvdag(o.input));
      built(Clock::now());
      out.metadata[kMetaOptions] = "levels=" + std::to_string(out.dag.levels) + " from=svdag";
      break;
    }
    case Kind::kLsvdag: {
      LSVDAG_ASSIGN_OR_RETURN(FileContents file, readFile(o.input));
      out.dag = std::move(file.dag);
      out.metadata = std::move(file.metadata);
      built(Clock::now());
      break;
    }
    case Kind::kUnknown:
      return internalError("unknown input kind");
  }
  return out;
}

Status save(const Options& o, Kind kind, const Dag& dag, const Metadata& meta) {
  switch (kind) {
    case Kind::kLsvdag: {
      WriteOptions w;
      if (o.zstd) w.nodeCompression = SectionCompression::kZstd;
      return writeFile(o.output, dag, meta, w);
    }
    case Kind::kVdb: {
      io::VdbExportOptions v;
      v.type = o.vdbType == "bool" ? io::VdbGridType::kBool : io::VdbGridType::kMask;
      v.lod = o.lod;
      v.metadata = meta;
      return io::writeVdb(o.output, dag, v);
    }
    case Kind::kSvdag:
      return io::writeSvdag(o.output, dag);
    default:
      return internalError("unknown output kind");
  }
}

int usage(const std::string& program, const std::string& message) {
  std::cerr << program << ": " << message << "\nRun with --help for more information.\n";
  return app::kExitUsage;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string program = "lsvdag-convert";
  CLI::App app{
      "Converts between voxel scene formats. Inputs: triangle meshes (.obj .ply .stl .drc), "
      "OpenVDB\n"
      "grids (.vdb), the paper tool's .svdag files, and .lsvdag. Outputs: .lsvdag (lossless "
      "sparse\n"
      "voxel DAG), .vdb (a MaskGrid, or --vdb-type bool) and .svdag.\n"
      "Meshes are voxelized conservatively: a voxel is set iff the closed triangle overlaps the\n"
      "closed voxel box. By default the scene cube is centred on the mesh's bounding box with\n"
      "side equal to its longest extent; --bbox places it explicitly. A .vdb grid keeps its\n"
      "transform; L is the smallest with 2^L >= the grid's extent (--levels may raise it).",
      program};
  Options o;
  app.add_option("input", o.input, "Input: .obj .ply .stl .drc .vdb .svdag .lsvdag")->required();
  app.add_option("output", o.output, "Output: .lsvdag .vdb .svdag")->required();
  app.add_option(
         "-l,--levels", o.levels,
         "Levels L: the scene is a cube of 2^L voxels per side (3..20). Required for meshes; "
         "for .vdb input the least L to use")
      ->check(CLI::Range(kMinLevels, kMaxLevels));
  app.add_option("-j,--threads", o.threads,
                 "Worker threads (default: all cores); output is identical for any count")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--bbox", o.bbox,
                 "Meshes: world box minx miny minz maxx maxy maxz; the scene cube is centred on it "
                 "with side "
                 "equal to its longest extent; geometry outside is clipped")
      ->expected(6);
  app.add_option(
         "--chunk-levels", o.chunkLevels,
         "Chunk size C in levels (3..L; default min(L, 9)); output is identical for any value")
      ->check(CLI::Range(3, kMaxLevels));
  app.add_option("--grid", o.grid,
                 ".vdb input: the grid to read (default: the only grid, or the first)");
  app.add_option("--vdb-voxels", o.vdbVoxels,
                 ".vdb input: which voxels: active, surface (inside voxels with a face neighbour "
                 "outside) or "
                 "interior (all inside voxels). Default: surface for level sets, active otherwise")
      ->check(CLI::IsMember({"active", "surface", "interior"}));
  app.add_option("--vdb-threshold", o.vdbThreshold,
                 ".vdb input (fog volumes): keep active voxels with value > T");
  app.add_option("--vdb-type", o.vdbType,
                 ".vdb output: mask (MaskGrid, default) or bool (BoolGrid)")
      ->check(CLI::IsMember({"mask", "bool"}));
  app.add_option("--lod", o.lod,
                 "Coarsen to level of detail H before writing: each 2^H cube becomes one voxel")
      ->check(CLI::Range(0, kMaxLevels));
  app.add_flag("--zstd", o.zstd,
               ".lsvdag output: compress the node section with zstd (not memory-mappable)");
  app.add_option("--stats-json", o.statsPath,
                 "Write statistics (counts, sizes, timings) as JSON to this file");
  app.add_flag("-q,--quiet", o.quiet, "No progress bar and no summary");
  app.set_version_flag("--version", app::versionLine(program));
  if (int rc = app::parseCommandLine(app, argc, argv); rc >= 0) return rc;

  const Kind in = kindOf(o.input), out = kindOf(o.output);
  if (in == Kind::kUnknown) {
    return usage(program,
                 "input '" + o.input +
                     "' is not a supported format (.obj .ply .stl .drc .vdb .svdag .lsvdag)");
  }
  if (out != Kind::kLsvdag && out != Kind::kVdb && out != Kind::kSvdag) {
    return usage(program, "output '" + o.output + "' must end in .lsvdag, .vdb or .svdag");
  }
  if (in == Kind::kMesh && o.levels == 0)
    return usage(program, "--levels is required for mesh input");
  if ((in == Kind::kSvdag || in == Kind::kLsvdag) && o.levels != 0) {
    return usage(program, "--levels applies to mesh and .vdb input; a " +
                              std::string(kindName(in)) + " file has its own levels");
  }
  if (!o.bbox.empty() && in != Kind::kMesh)
    return usage(program, "--bbox applies to mesh input only");
  if (o.levels != 0 && o.chunkLevels > o.levels) {
    return usage(program, "--chunk-levels " + std::to_string(o.chunkLevels) + " exceeds --levels " +
                              std::to_string(o.levels));
  }
  if (in != Kind::kVdb && (!o.grid.empty() || !o.vdbVoxels.empty() || o.vdbThreshold)) {
    return usage(program, "--grid, --vdb-voxels and --vdb-threshold apply to .vdb input only");
  }
  if (out != Kind::kVdb && app.count("--vdb-type"))
    return usage(program, "--vdb-type applies to .vdb output only");
  if (out != Kind::kLsvdag && o.zstd)
    return usage(program, "--zstd applies to .lsvdag output only");

  const auto t0 = Clock::now();
  app::ProgressBar bar(!o.quiet);
  Result<Loaded> loaded = load(o, in, bar);
  if (!loaded) {
    bar.finish();
    return app::fail(program, loaded.status());
  }
  const auto t1 = Clock::now();
  bar.finish();
  if (!o.quiet) {
    for (const std::string& note : loaded->notes)
      std::cerr << program << ": note: " << note << "\n";
  }

  Dag dag = std::move(loaded->dag);
  Metadata meta = std::move(loaded->metadata);
  meta[kMetaProducer] = program + " " LSVDAG_VERSION_STRING;
  meta[kMetaSource] = baseName(o.input);
  // A .vdb export applies the level of detail itself, keeping its transform.
  if (o.lod > 0 && out != Kind::kVdb) {
    Result<Dag> coarse = coarsen(dag, o.lod);
    if (!coarse) return app::fail(program, coarse.status());
    dag = std::move(coarse).value();
    meta[kMetaOptions] += " lod=" + std::to_string(o.lod);
  } else if (o.lod > dag.levels) {
    return app::fail(program,
                     invalidArgument("--lod " + std::to_string(o.lod) + " exceeds the scene's " +
                                     std::to_string(dag.levels) + " levels"));
  }
  bar.update(Progress{"write", 0, 0});
  Status written = save(o, out, dag, meta);
  bar.finish();
  if (!written.isOk()) return app::fail(program, withPath(o.output, written));
  const auto t2 = Clock::now();

  const uint64_t voxels = voxelCount(dag);
  const DagSizes sizes = dagSizes(dag);
  if (!o.statsPath.empty()) {
    app::JsonWriter j;
    j.beginObject();
    j.key("input").value(o.input).key("output").value(o.output);
    if (in == Kind::kMesh) j.key("triangles").value(loaded->triangles);
    j.key("levels").value(dag.levels);
    if (in == Kind::kMesh || in == Kind::kVdb) {
      j.key("chunk_levels").value(o.chunkLevels > 0 ? o.chunkLevels : std::min(dag.levels, 9));
      j.key("threads").value(
          o.threads > 0 ? o.threads
                        : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
    }
    j.key("voxels").value(voxels).key("nodes").value(dag.totalNodes());
    j.key("nodes_per_height").beginArray();
    for (int h = 0; h <= dag.levels; ++h) j.value(dag.nodeCount(h));
    j.endArray();
    j.key("bytes_svdag").value(sizes.svdagBytes()).key("bytes_paper").value(sizes.paperBytes);
    j.key("seconds").beginObject();
    j.key("read")
        .value(seconds(t0, t1))
        .key("write")
        .value(seconds(t1, t2))
        .key("total")
        .value(seconds(t0, t2));
    j.endObject();
    j.endObject();
    Status s = app::writeTextFile(o.statsPath, j.str() + "\n");
    if (!s.isOk()) return app::fail(program, s);
  }
  if (!o.quiet) {
    std::printf(
        "%s: %llu voxels, %llu nodes, %llu bytes (svdag), %llu bytes (paper accounting), %.2f "
        "s%s\n",
        o.output.c_str(), static_cast<unsigned long long>(voxels),
        static_cast<unsigned long long>(dag.totalNodes()),
        static_cast<unsigned long long>(sizes.svdagBytes()),
        static_cast<unsigned long long>(sizes.paperBytes), seconds(t0, t2),
        o.lod > 0 && out == Kind::kVdb ? (" (before --lod " + std::to_string(o.lod) + ")").c_str()
                                       : "");
  }
  return app::kExitOk;
}
