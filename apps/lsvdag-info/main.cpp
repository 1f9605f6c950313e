// lsvdag-info: what a .lsvdag file holds, as text or as JSON; for a mesh, a
// .vdb or a .svdag file, what the scene built from it in memory holds.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "CLI/CLI.hpp"
#include "app_support.h"
#include "core/text.h"
#include "info_report.h"
#include "input_options.h"
#include "lsvdag/dag.h"
#include "lsvdag/format.h"
#include "lsvdag/io/scene_io.h"
#include "lsvdag/view.h"

namespace {

using namespace lsvdag;
using info::builtJson;
using info::printBuilt;
using info::printText;
using info::toJson;

// --contains: one point query through a read-only view: for a .lsvdag file
// it maps the file and reads only the nodes on the query's path; a scene
// built in memory is encoded for it first.
void query(const std::string& path, const DagView& view, const std::vector<int64_t>& xyz, int lod,
           bool json) {
  // A point outside the scene, negative coordinates too, is empty.
  bool inside = true;
  for (int64_t c : xyz) inside = inside && c >= 0 && c <= int64_t{UINT32_MAX};
  const bool solid =
      inside && view.contains(static_cast<uint32_t>(xyz[0]), static_cast<uint32_t>(xyz[1]),
                              static_cast<uint32_t>(xyz[2]), lod);
  if (json) {
    app::JsonWriter j;
    j.beginObject();
    j.key("file").value(path);
    j.key("point").beginArray();
    for (int64_t c : xyz) j.value(c);
    j.endArray();
    j.key("lod").value(lod);
    j.key("contains").value(solid);
    j.endObject();
    std::cout << j.str() << "\n";
  } else {
    std::cout << (lod == 0 ? "voxel (" : "cell at lod " + std::to_string(lod) + " of (") << xyz[0]
              << ", " << xyz[1] << ", " << xyz[2] << "): " << (solid ? "set" : "empty") << "\n";
  }
}

// The scene of a mesh, .vdb or .svdag input, and a view of it at `lod`.
Result<DagView> builtView(const io::Scene& scene, const std::string& path, int lod) {
  LSVDAG_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, encodeFile(scene.dag, scene.metadata));
  return DagView::fromEncoded(std::move(bytes), ViewOptions{lod}, path);
}

int finish(const std::string& program) {
  std::cout.flush();
  if (!std::cout) {
    std::cerr << program << ": cannot write to standard output\n";
    return app::kExitFailure;
  }
  return app::kExitOk;
}

}  // namespace

static int mainBody(int argc, char** argv) {
  const std::string program = "lsvdag-info";
  CLI::App app{
      "Prints what a .lsvdag file holds: format version, grid, node counts per height, "
      "sizes, sections and metadata.\n"
      "A mesh (.obj .ply .stl .drc .gltf .glb), a .vdb, or the paper tool's .svdag, .esvdag or "
      ".ssvdag\n"
      "file is built into a scene in memory first (a mesh needs --levels), and what it would\n"
      "hold is printed: levels, voxels, nodes per height, sizes, grid and how it was made. Any\n"
      "other name is read as .lsvdag.",
      program};
  std::string path;
  bool json = false;
  int threads = 0;
  app::InputOptions in;
  app.add_option("file", path,
                 "The scene: .lsvdag, or a mesh, .vdb, .svdag, .esvdag or .ssvdag built in memory")
      ->required();
  app.add_flag("--json", json, "Print one JSON object instead of text");
  std::vector<int64_t> contains;
  int lod = 0;
  app.add_option("--contains", contains,
                 "Only answer whether voxel X Y Z (voxel coordinates) is set, through a "
                 "memory-mapped view: the file is not read whole")
      ->expected(3)
      ->type_name("X Y Z");
  app.add_option("--lod", lod,
                 "With --contains: ask at this level of detail (a cell of 2^LOD voxels per side "
                 "is set when any voxel in it is); only the heights it needs are read")
      ->check(CLI::Range(0, kMaxLevels));
  app::addInputOptions(app, in);
  app.add_option("-j,--threads", threads,
                 "Worker threads that build a mesh or .vdb input (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  app.set_version_flag("--version", app::versionLine(program));
  if (const int rc = app::parseCommandLine(app, argc, argv); rc >= 0) return rc;
  if (const int rc = app::refuseStandardStreams(program, {path}); rc >= 0) return rc;
  const bool built = app::builtInMemory(path);
  const io::SceneFormat format = built ? io::sceneFormatOf(path) : io::SceneFormat::kLsvdag;
  if (const std::string m = app::checkInputOptions(app, in, {format}); !m.empty()) {
    return app::usage(program, m);
  }
  if (contains.empty() && lod != 0) return app::usage(program, "--lod needs --contains");

  if (!built) {
    if (!contains.empty()) {
      Result<FileInfo> info = readFileInfo(path);
      if (!info) return app::fail(program, info.status());
      if (lod > info->levels) return app::usage(program, app::lodExceeds(lod, info->levels, path));
      Result<DagView> view = DagView::openFile(path, ViewOptions{lod});
      if (!view) return app::fail(program, view.status());
      query(path, *view, contains, lod, json);
      return finish(program);
    }
    Result<FileContents> file = readFile(path);
    if (!file) return app::fail(program, file.status());
    const DagSizes sizes = dagSizes(file->dag);
    if (file->info.version.minor > kFormatVersion.minor) {
      std::cerr << program << ": note: " << path << " is format "
                << formatVersionString(file->info.version) << ", newer than this reader ("
                << formatVersionString(kFormatVersion)
                << "); parts it does not know were skipped\n";
    }
    if (json) {
      std::cout << toJson(path, *file, sizes) << "\n";
    } else {
      printText(path, *file, sizes);
    }
    return finish(program);
  }

  app::ProgressBar bar(true);
  Result<io::Scene> scene = app::readInput(path, in, threads, bar);
  bar.finish();
  if (!scene) return app::fail(program, scene.status());
  for (const std::string& note : scene->notes) std::cerr << program << ": note: " << note << "\n";
  if (!contains.empty()) {
    if (lod > scene->dag.levels)
      return app::usage(program, app::lodExceeds(lod, scene->dag.levels, path));
    Result<DagView> view = builtView(*scene, path, lod);
    if (!view) return app::fail(program, view.status());
    query(path, *view, contains, lod, json);
    return finish(program);
  }
  const DagSizes sizes = dagSizes(scene->dag);
  if (json) {
    std::cout << builtJson(path, *scene, sizes) << "\n";
  } else {
    printBuilt(path, *scene, sizes);
  }
  return finish(program);
}

int main(int argc, char** argv) {
  return lsvdag::app::runGuarded("lsvdag-info", [&] { return mainBody(argc, argv); });
}
