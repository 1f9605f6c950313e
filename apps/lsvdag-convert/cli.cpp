#include "cli.h"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "CLI/CLI.hpp"
#include "app_support.h"

namespace lsvdag::convert {
namespace {

const char* kProgram = "lsvdag-convert";

// "0.02" or "2%" -> 0.02; false when it is neither.
bool parseFraction(const std::string& text, double& out) {
  if (text.empty()) return false;
  const bool percent = text.back() == '%';
  const std::string number = percent ? text.substr(0, text.size() - 1) : text;
  char* end = nullptr;
  const double v = std::strtod(number.c_str(), &end);
  if (number.empty() || end != number.c_str() + number.size() || !std::isfinite(v) || v < 0)
    return false;
  out = percent ? v / 100.0 : v;
  return true;
}

int usage(const std::string& message) {
  std::cerr << kProgram << ": " << message << "\nRun with --help for more information.\n";
  return app::kExitUsage;
}

// The checks that CLI11 cannot make: which options apply to these files.
int check(const CLI::App& app, Options& o) {
  o.inFormat = io::sceneFormatOf(o.input);
  o.outFormat = io::sceneFormatOf(o.output);
  using io::SceneFormat;
  if (o.inFormat == SceneFormat::kUnknown) {
    return usage("input '" + o.input +
                 "' is not a supported format (.obj .ply .stl .drc .vdb .svdag .esvdag .ssvdag "
                 ".lsvdag)");
  }
  if (o.outFormat != SceneFormat::kLsvdag && o.outFormat != SceneFormat::kVdb &&
      o.outFormat != SceneFormat::kSvdag && o.outFormat != SceneFormat::kEsvdag &&
      o.outFormat != SceneFormat::kSsvdag) {
    return usage("output '" + o.output + "' must end in .lsvdag, .vdb, .svdag, .esvdag or .ssvdag");
  }
  if (const std::string m = app::checkInputOptions(app, o.in, {o.inFormat}); !m.empty()) {
    return usage(m);
  }
  if (o.outFormat != SceneFormat::kVdb && app.count("--vdb-type"))
    return usage("--vdb-type applies to .vdb output only");
  if (o.outFormat != SceneFormat::kLsvdag && o.zstd)
    return usage("--zstd applies to .lsvdag output only");
  if (o.outFormat != SceneFormat::kLsvdag && app.count("--encoding"))
    return usage("--encoding applies to .lsvdag output only");
  parseEncoding(o.encodingName, &o.encoding);  // CLI11 checked the name
  for (const char* flag :
       {"--diff-factor", "--inflation", "--max-refcount", "--strict", "--max-error"}) {
    if (!o.lossy && app.count(flag)) return usage(std::string(flag) + " applies with --lossy only");
  }
  if (o.lossy && !(o.lossyOptions.inflation > 1.0 && std::isfinite(o.lossyOptions.inflation)))
    return usage("--inflation must be a number > 1");
  if (app.count("--max-error") && !parseFraction(o.maxError, o.lossyOptions.maxError)) {
    return usage("--max-error '" + o.maxError +
                 "' is not a fraction (0.02) or a percentage (2%) >= 0");
  }
  o.lossyOptions.threads = o.threads;
  return -1;
}

// The names --encoding takes: every encoding's.
std::vector<std::string> encodingNames() {
  std::vector<std::string> names;
  for (const NodeEncoding e : kNodeEncodings) names.emplace_back(encodingName(e));
  return names;
}

}  // namespace

int parseCommandLine(int argc, char** argv, Options& o) {
  CLI::App app{
      "Converts between voxel scene formats. Inputs: triangle meshes (.obj .ply .stl .drc), "
      "OpenVDB\n"
      "grids (.vdb), the paper tool's .svdag, .esvdag and .ssvdag files, and .lsvdag. Outputs: "
      ".lsvdag\n"
      "(lossless sparse voxel DAG), .vdb (a MaskGrid, or --vdb-type bool), .svdag, .esvdag and\n"
      ".ssvdag.\n"
      "Meshes are voxelized conservatively: a voxel is set iff the closed triangle overlaps the\n"
      "closed voxel box. By default the scene cube is centred on the mesh's bounding box with\n"
      "side equal to its longest extent; --bbox places it explicitly. A .vdb grid keeps its\n"
      "transform; L is the smallest with 2^L >= the grid's extent (--levels may raise it).",
      kProgram};
  app.add_option("input", o.input, "Input: .obj .ply .stl .drc .vdb .svdag .esvdag .ssvdag .lsvdag")
      ->required();
  app.add_option("output", o.output, "Output: .lsvdag .vdb .svdag .esvdag .ssvdag")->required();
  app::addInputOptions(app, o.in);
  app.add_option("-j,--threads", o.threads,
                 "Worker threads (default: all cores); output is identical for any count")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--vdb-type", o.vdbType,
                 ".vdb output: mask (MaskGrid, default) or bool (BoolGrid)")
      ->check(CLI::IsMember({"mask", "bool"}));
  app.add_option("--lod", o.lod,
                 "Coarsen to level of detail H before writing: each 2^H cube becomes one voxel")
      ->check(CLI::Range(0, kMaxLevels));
  app.add_option("--encoding", o.encodingName,
                 ".lsvdag output: the node encoding. svdag (default; format 1.0): 32-bit words, "
                 "one per pointer. compact (1.1): pointer compression, nodes by reference count "
                 "with variable-width pointers. symmetric (1.1): subtrees equal up to the 48 "
                 "rotations and reflections of the cube stored once, then compact's pointer "
                 "compression. compact-cross, symmetric-cross (1.2): compact or symmetric after "
                 "cross-level merging, where a subtree equal to the top of a larger one is "
                 "stored once; symmetric-cross is usually the smallest. Every encoding is "
                 "traversed in place")
      ->check(CLI::IsMember(encodingNames()));
  app.add_flag("--zstd", o.zstd,
               ".lsvdag output: compress the node section with zstd (not memory-mappable)");
  app.add_option("--stats-json", o.statsPath,
                 "Write statistics (counts, sizes, timings) as JSON to this file");
  app.add_flag("--lossy", o.lossy,
               "Run the lossy pass: merge similar rare subtrees (van der Laan et al. 2020). The "
               "exact error is measured and stored in the file's metadata");
  app.add_option("--diff-factor", o.lossyOptions.diffFactor,
                 "--lossy: difference factor p; subtrees of height h are similar when they differ "
                 "in at most round(h^2 p) voxels (default 1)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--inflation", o.lossyOptions.inflation,
                 "--lossy: Markov clustering inflation r > 1; larger makes smaller clusters "
                 "(default 2)");
  app.add_option("--max-refcount", o.lossyOptions.maxRefCount,
                 "--lossy: merge only subtrees that appear at most N times in the scene "
                 "(default 1)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--strict", o.lossyOptions.strict,
               "--lossy: replace only cluster members within the threshold of their "
               "representative");
  app.add_option("--max-error", o.maxError,
                 "--lossy: error budget, a fraction (0.02) or a percentage (2%) of the voxels; "
                 "the merges with the most bytes saved per voxel changed are applied first and "
                 "the exact error never exceeds it");
  app.add_flag("-q,--quiet", o.quiet, "No progress bar and no summary");
  app.set_version_flag("--version", app::versionLine(kProgram));
  if (int rc = app::parseCommandLine(app, argc, argv); rc >= 0) return rc;
  return check(app, o);
}

}  // namespace lsvdag::convert
