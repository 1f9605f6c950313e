// lsvdag-diff: the exact number of voxels in which two scenes differ.
#include <cstdio>
#include <iostream>
#include <string>

#include "CLI/CLI.hpp"
#include "app_support.h"
#include "lsvdag/diff.h"
#include "lsvdag/format.h"

int main(int argc, char** argv) {
  using namespace lsvdag;
  const std::string program = "lsvdag-diff";
  CLI::App app{
      "Compares two .lsvdag files of the same levels voxel by voxel, exactly, without expanding\n"
      "them: a simultaneous walk of both DAGs, memoised on node pairs. Prints the voxel counts,\n"
      "the number of voxels set in exactly one of the two, and the error = differing / voxels of "
      "A.\n"
      "Exit status: 0 compared (whatever the difference), 1 a file could not be read or the "
      "levels\n"
      "differ, 2 usage error.",
      program};
  std::string pathA, pathB;
  bool json = false;
  app.add_option("a", pathA, "Scene A (the reference), .lsvdag")->required();
  app.add_option("b", pathB, "Scene B, .lsvdag")->required();
  app.add_flag("--json", json, "Print one JSON object: voxels_a, voxels_b, differing, error");
  app.set_version_flag("--version", app::versionLine(program));
  if (int rc = app::parseCommandLine(app, argc, argv); rc >= 0) return rc;

  Result<FileContents> a = readFile(pathA);
  if (!a) return app::fail(program, a.status());
  Result<FileContents> b = readFile(pathB);
  if (!b) return app::fail(program, b.status());
  Result<VoxelDiff> d = diffVoxels(a->dag, b->dag);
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
