// lsvdag-convert: meshes to lossless .lsvdag files.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>
#include <thread>

#include "CLI/CLI.hpp"
#include "app_support.h"
#include "lsvdag/build.h"
#include "lsvdag/format.h"
#include "lsvdag/io/mesh_io.h"
#include "lsvdag/mesh.h"

namespace {

using namespace lsvdag;
using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

std::string baseName(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

bool hasExtension(const std::string& path, const std::string& ext) {
  if (path.size() < ext.size()) return false;
  std::string tail = path.substr(path.size() - ext.size());
  for (char& c : tail) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return tail == ext;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string program = "lsvdag-convert";
  CLI::App app{
      "Converts a triangle mesh (OBJ, PLY, STL, Draco .drc) into a lossless sparse voxel DAG file\n"
      "(.lsvdag). The mesh is voxelized conservatively: a voxel is set iff the closed triangle\n"
      "overlaps the closed voxel box. By default the scene cube is centred on the mesh's bounding\n"
      "box with side equal to its longest extent; --bbox places it explicitly.",
      program};
  std::string input, output, statsPath;
  int levels = 0, threads = 0, chunkLevels = 0;
  std::vector<double> bbox;
  bool quiet = false, zstd = false;
  app.add_option("input", input, "Input mesh: .obj, .ply, .stl or .drc")->required();
  app.add_option("output", output, "Output file (.lsvdag)")->required();
  app.add_option("-l,--levels", levels,
                 "Levels L: the scene is a cube of 2^L voxels per side (3..20)")
      ->required()
      ->check(CLI::Range(kMinLevels, kMaxLevels));
  app.add_option("-j,--threads", threads,
                 "Worker threads (default: all cores); output is identical for any count")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--bbox", bbox,
                 "World box minx miny minz maxx maxy maxz: the scene cube is centred on it with "
                 "side equal to "
                 "its longest extent; geometry outside is clipped")
      ->expected(6);
  app.add_option(
         "--chunk-levels", chunkLevels,
         "Chunk size C in levels (3..L; default min(L, 9)); output is identical for any value")
      ->check(CLI::Range(3, kMaxLevels));
  app.add_flag("--zstd", zstd,
               "Compress the node section with zstd (the file is then not memory-mappable)");
  app.add_option("--stats-json", statsPath,
                 "Write statistics (counts, sizes, timings) as JSON to this file");
  app.add_flag("-q,--quiet", quiet, "No progress bar and no summary");
  app.set_version_flag("--version", app::versionLine(program));
  if (int rc = app::parseCommandLine(app, argc, argv); rc >= 0) return rc;

  if (!hasExtension(output, ".lsvdag")) {
    std::cerr << program << ": output '" << output << "' must end in .lsvdag\n";
    return app::kExitUsage;
  }
  if (!io::isMeshPath(input)) {
    std::cerr << program << ": input '" << input
              << "' is not a supported mesh (.obj, .ply, .stl, .drc)\n";
    return app::kExitUsage;
  }
  if (chunkLevels > levels) {
    std::cerr << program << ": --chunk-levels " << chunkLevels << " exceeds --levels " << levels
              << "\n";
    return app::kExitUsage;
  }

  const auto t0 = Clock::now();
  app::ProgressBar bar(!quiet);
  bar.update(Progress{"read", 0, 0});
  Result<TriangleMesh> mesh = io::readMesh(input);
  if (!mesh) return app::fail(program, mesh.status());
  const auto t1 = Clock::now();

  MeshFit fit;
  if (!bbox.empty()) {
    fit.useBox = true;
    for (int k = 0; k < 3; ++k) {
      fit.boxMin[k] = bbox[static_cast<size_t>(k)];
      fit.boxMax[k] = bbox[static_cast<size_t>(k) + 3];
    }
  }
  Result<std::unique_ptr<VoxelSource>> source = makeMeshSource(*mesh, levels, fit);
  if (!source)
    return app::fail(program,
                     Status(source.status().code(), input + ": " + source.status().message()));
  BuildOptions build;
  build.threads = threads;
  build.chunkLevels = chunkLevels;
  build.progress = bar.callback();
  Result<Dag> dag = buildDag(**source, build);
  if (!dag)
    return app::fail(program, Status(dag.status().code(), input + ": " + dag.status().message()));
  const auto t2 = Clock::now();

  const int effectiveThreads =
      threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int effectiveChunk = chunkLevels > 0 ? chunkLevels : std::min(levels, 9);
  Metadata meta;
  meta[kMetaProducer] = program + " " LSVDAG_VERSION_STRING;
  meta[kMetaSource] = baseName(input);
  std::string options = "levels=" + std::to_string(levels) + " voxelization=conservative-surface";
  if (fit.useBox) {
    options += " bbox=";
    for (size_t i = 0; i < 6; ++i) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%s%.17g", i ? "," : "", bbox[i]);
      options += buf;
    }
  } else {
    options += " fit=bounding-box-cube";
  }
  meta[kMetaOptions] = options;
  WriteOptions wopt;
  if (zstd) wopt.nodeCompression = SectionCompression::kZstd;
  bar.update(Progress{"write", 0, 1});
  Status written = writeFile(output, *dag, meta, wopt);
  bar.finish();
  if (!written.isOk()) return app::fail(program, written);
  const auto t3 = Clock::now();

  const uint64_t voxels = voxelCount(*dag);
  const DagSizes sizes = dagSizes(*dag);
  if (!statsPath.empty()) {
    app::JsonWriter j;
    j.beginObject();
    j.key("input").value(input).key("output").value(output);
    j.key("triangles").value(static_cast<uint64_t>(mesh->triangleCount()));
    j.key("levels")
        .value(levels)
        .key("chunk_levels")
        .value(effectiveChunk)
        .key("threads")
        .value(effectiveThreads);
    j.key("voxels").value(voxels).key("nodes").value(dag->totalNodes());
    j.key("nodes_per_height").beginArray();
    for (int h = 0; h <= levels; ++h) j.value(dag->nodeCount(h));
    j.endArray();
    j.key("bytes_svdag").value(sizes.svdagBytes()).key("bytes_paper").value(sizes.paperBytes);
    j.key("seconds").beginObject();
    j.key("read").value(seconds(t0, t1)).key("build").value(seconds(t1, t2));
    j.key("write").value(seconds(t2, t3)).key("total").value(seconds(t0, t3));
    j.endObject();
    j.endObject();
    Status s = app::writeTextFile(statsPath, j.str() + "\n");
    if (!s.isOk()) return app::fail(program, s);
  }
  if (!quiet) {
    std::printf(
        "%s: %llu voxels, %llu nodes, %llu bytes (svdag), %llu bytes (paper accounting), %.2f s\n",
        output.c_str(), static_cast<unsigned long long>(voxels),
        static_cast<unsigned long long>(dag->totalNodes()),
        static_cast<unsigned long long>(sizes.svdagBytes()),
        static_cast<unsigned long long>(sizes.paperBytes), seconds(t0, t3));
  }
  return app::kExitOk;
}
