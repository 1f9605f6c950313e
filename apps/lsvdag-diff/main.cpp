// lsvdag-diff: the exact number of voxels in which two scenes differ.
#include <cstdio>
#include <iostream>
#include <string>

#include "CLI/CLI.hpp"
#include "app_support.h"
#include "input_options.h"
#include "lsvdag/diff.h"
#include "lsvdag/format.h"
#include "lsvdag/io/scene_io.h"

namespace {

using namespace lsvdag;

// The Dag of one input: a .lsvdag file (any name but a mesh's, a .vdb's or a
// .svdag's), or the scene built from one of those in memory.
Result<Dag> load(const std::string& program, const std::string& path, const app::InputOptions& in,
                 int threads) {
  if (!app::builtInMemory(path)) {
    LSVDAG_ASSIGN_OR_RETURN(FileContents file, readFile(path));
    return std::move(file.dag);
  }
  app::ProgressBar bar(true);
  Result<io::Scene> scene = app::readInput(path, in, threads, bar);
  bar.finish();
  if (!scene) return scene.status();
  for (const std::string& note : scene->notes) std::cerr << program << ": note: " << note << "\n";
  return std::move(scene->dag);
}

}  // namespace

static int mainBody(int argc, char** argv) {
  const std::string program = "lsvdag-diff";
  CLI::App app{
      "Compares two scenes of the same levels voxel by voxel, exactly, without expanding\n"
      "them: a simultaneous walk of both DAGs, memoised on node pairs. Prints the voxel counts,\n"
      "the number of voxels set in exactly one of the two, and the error = differing / voxels of "
      "A.\n"
      "A and B are .lsvdag files, or meshes (.obj .ply .stl .drc .gltf .glb, with --levels),\n"
      ".vdb, .svdag, .esvdag or .ssvdag files built in memory with the input options, which apply "
      "to both; any "
      "other name is\n"
      "read as .lsvdag.\n"
      "Exit status: 0 compared (whatever the difference), 1 a file could not be read or the "
      "levels\n"
      "differ, 2 usage error.",
      program};
  std::string pathA, pathB;
  bool json = false;
  int threads = 0;
  app::InputOptions in;
  app.add_option("a", pathA, "Scene A (the reference): .lsvdag, or a mesh, .vdb or .svdag")
      ->required();
  app.add_option("b", pathB, "Scene B, the same kinds")->required();
  app.add_flag("--json", json, "Print one JSON object: voxels_a, voxels_b, differing, error");
  app::addInputOptions(app, in);
  app.add_option("-j,--threads", threads,
                 "Worker threads that build a mesh or .vdb input (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  app.set_version_flag("--version", app::versionLine(program));
  if (int rc = app::parseCommandLine(app, argc, argv); rc >= 0) return rc;
  if (int rc = app::refuseStandardStreams(program, {pathA, pathB}); rc >= 0) return rc;
  std::vector<io::SceneFormat> formats;
  for (const std::string& p : {pathA, pathB})
    formats.push_back(app::builtInMemory(p) ? io::sceneFormatOf(p) : io::SceneFormat::kLsvdag);
  if (const std::string m = app::checkInputOptions(app, in, formats); !m.empty()) {
    return app::usage(program, m);
  }

  Result<Dag> a = load(program, pathA, in, threads);
  if (!a) return app::fail(program, a.status());
  Result<Dag> b = load(program, pathB, in, threads);
  if (!b) return app::fail(program, b.status());
  // The walk reports nothing itself: the bar's clock shows it runs.
  app::ProgressBar bar(true);
  bar.update(Progress{"compare", 0, 0, 0});
  Result<VoxelDiff> d = diffVoxels(*a, *b);
  bar.finish();
  if (!d)
    return app::fail(
        program, Status(d.status().code(), pathA + " vs " + pathB + ": " + d.status().message()));
  if (json) {
    app::JsonWriter j;
    j.beginObject();
    j.key("a").value(pathA).key("b").value(pathB);
    j.key("voxels_a").value(d->voxelsA).key("voxels_b").value(d->voxelsB);
    j.key("differing").value(d->differing).key("error").value(d->error());
    j.endObject();
    std::cout << j.str() << "\n";
  } else {
    std::printf("voxels in A  %llu\nvoxels in B  %llu\ndiffering    %llu\nerror        %.6f%%\n",
                static_cast<unsigned long long>(d->voxelsA),
                static_cast<unsigned long long>(d->voxelsB),
                static_cast<unsigned long long>(d->differing), 100.0 * d->error());
  }
  return app::kExitOk;
}

int main(int argc, char** argv) {
  return lsvdag::app::runGuarded("lsvdag-diff", [&] { return mainBody(argc, argv); });
}
