#include "cli.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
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

int usage(const std::string& message) { return app::usage(kProgram, message); }

// Whether two paths name one existing file (through links too).
bool sameFile(const std::string& a, const std::string& b) {
  std::error_code ec;
  return std::filesystem::equivalent(a, b, ec) && !ec;
}

// The checks that CLI11 cannot make: which options apply to these files.
int check(const CLI::App& app, Options& o) {
  if (int rc = app::refuseStandardStreams(kProgram, {o.input, o.output, o.statsPath}); rc >= 0)
    return rc;
  std::error_code dirError;
  if (std::filesystem::is_directory(o.input, dirError)) {
    std::cerr << kProgram << ": " << o.input << ": is a directory\n";
    return app::kExitFailure;  // as a file that cannot be read, in every tool
  }
  o.inFormat = io::sceneFormatOf(o.input);
  o.outFormat = io::sceneFormatOf(o.output);
  using io::SceneFormat;
  if (o.inFormat == SceneFormat::kUnknown) {
    return usage("input '" + o.input +
                 "' is not a supported format (.obj .ply .stl .drc .gltf .glb .vdb .svdag .esvdag "
                 ".ssvdag .lsvdag)");
  }
  if (o.inFormat == SceneFormat::kNvdb) {
    return usage("input '" + o.input +
                 "': NanoVDB input is not read (.nvdb is an output format only); convert the "
                 ".vdb or .lsvdag file it was made from");
  }
  if (o.outFormat != SceneFormat::kLsvdag && o.outFormat != SceneFormat::kVdb &&
      o.outFormat != SceneFormat::kNvdb && o.outFormat != SceneFormat::kSvdag &&
      o.outFormat != SceneFormat::kEsvdag && o.outFormat != SceneFormat::kSsvdag) {
    return usage("output '" + o.output +
                 "' must end in .lsvdag, .vdb, .nvdb, .svdag, .esvdag or .ssvdag");
  }
  if (const std::string m = app::checkInputOptions(app, o.in, {o.inFormat}); !m.empty()) {
    return usage(m);
  }
  // Writing over the input would lose it (the output replaces its path).
  if (sameFile(o.input, o.output))
    return usage("output '" + o.output + "' is the input file; write the result to another path");
  if (!o.statsPath.empty() && sameFile(o.input, o.statsPath))
    return usage("--stats-json '" + o.statsPath + "' is the input file");
  if (!o.statsPath.empty() && (o.statsPath == o.output || sameFile(o.output, o.statsPath)))
    return usage("--stats-json '" + o.statsPath + "' is the output file");
  // An existing output is kept unless --force, as gzip and zstd do.
  if (const int rc = app::refuseExistingOutputs(
          kProgram, {{o.output, "output"}, {o.statsPath, "--stats-json"}}, o.force);
      rc >= 0)
    return rc;
  if (o.outFormat != SceneFormat::kVdb && app.count("--vdb-type"))
    return usage("--vdb-type applies to .vdb output only");
  if (o.outFormat != SceneFormat::kNvdb && app.count("--nvdb-type"))
    return usage("--nvdb-type applies to .nvdb output only");
  if (o.outFormat != SceneFormat::kLsvdag && o.zstd)
    return usage("--zstd applies to .lsvdag output only");
  if (o.outFormat != SceneFormat::kLsvdag && app.count("--encoding"))
    return usage("--encoding applies to .lsvdag output only");
  parseEncoding(o.encodingName, &o.encoding);  // CLI11 checked the name
  for (const char* flag :
       {"--diff-factor", "--inflation", "--max-refcount", "--strict", "--max-error", "--method",
        "--min-gain", "--loose-topology", "--max-bytes", "--transforms"}) {
    if (!o.lossy && app.count(flag)) return usage(std::string(flag) + " applies with --lossy only");
  }
  LossyOptions& lo = o.lossyOptions;
  lo.method = o.methodName == "paper" ? LossyMethod::kPaper : LossyMethod::kRateDistortion;
  const bool paper = lo.method == LossyMethod::kPaper;
  for (const char* flag : {"--inflation", "--strict"}) {
    if (!paper && app.count(flag))
      return usage(std::string(flag) + " applies with --method paper only");
  }
  if (paper && app.count("--transforms") && o.transformsName != "none" &&
      o.transformsName != "auto")
    return usage("--transforms " + o.transformsName +
                 " applies with --method rd (the default) only");
  for (const char* flag : {"--min-gain", "--loose-topology", "--max-bytes"}) {
    if (paper && app.count(flag))
      return usage(std::string(flag) + " applies with --method rd (the default) only");
  }
  if (app.count("--diff-factor")) lo.diffFactor = o.diffFactor;
  if (app.count("--max-refcount")) lo.maxRefCount = o.maxRefCount;
  if (o.lossy && !(lo.inflation > 1.0 && std::isfinite(lo.inflation)))
    return usage("--inflation must be a number > 1");
  if (o.lossy && !(lo.minGain > 0 && std::isfinite(lo.minGain)))
    return usage("--min-gain must be a number > 0");
  if (app.count("--max-error") && !parseFraction(o.maxError, lo.maxError)) {
    return usage("--max-error '" + o.maxError +
                 "' is not a fraction (0.02) or a percentage (2%) >= 0");
  }
  if (app.count("--max-bytes")) {
    if (app.count("--max-error")) return usage("give --max-error or --max-bytes, not both");
    if (o.outFormat != SceneFormat::kLsvdag && o.outFormat != SceneFormat::kSvdag)
      return usage("--max-bytes applies to .lsvdag and .svdag output only");
    if (!app::parseSize(o.maxBytes, lo.maxBytes)) {
      return usage("--max-bytes '" + o.maxBytes +
                   "' is not a size > 0 such as 12M, 800K or a number of bytes");
    }
    lo.bytesEncoding = o.outFormat == SceneFormat::kSvdag ? NodeEncoding::kSvdag : o.encoding;
  }
  // auto: merges up to a symmetry where the output stores them.
  const bool symmetricOut =
      o.outFormat == SceneFormat::kLsvdag &&
      (o.encoding == NodeEncoding::kSymmetric || o.encoding == NodeEncoding::kSymmetricCross);
  if (o.transformsName == "all" || (o.transformsName == "auto" && !paper && symmetricOut)) {
    lo.transforms = LossyTransforms::kAll;
  } else if (o.transformsName == "reflections" ||
             (o.transformsName == "auto" && !paper && o.outFormat == SceneFormat::kSsvdag)) {
    lo.transforms = LossyTransforms::kReflections;
  } else {
    lo.transforms = LossyTransforms::kNone;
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
      "Converts between voxel scene formats. Inputs: triangle meshes (.obj .ply .stl .drc),\n"
      "glTF 2.0 scenes (.gltf .glb: every mesh instance placed by its node transforms), OpenVDB\n"
      "grids (.vdb), the paper tool's .svdag, .esvdag and .ssvdag files, and .lsvdag. Outputs: "
      ".lsvdag\n"
      "(lossless sparse voxel DAG), .vdb (a BoolGrid, or --vdb-type mask), .nvdb (a NanoVDB\n"
      "float fog volume, or --nvdb-type mask; uncompressed), .svdag, .esvdag and .ssvdag.\n"
      "Meshes are voxelized conservatively: a voxel is set iff the closed triangle overlaps the\n"
      "closed voxel box. By default the scene cube is centred on the mesh's bounding box with\n"
      "side equal to its longest extent; --bbox places it explicitly. A .vdb grid keeps its\n"
      "transform; L is the smallest with 2^L >= the grid's extent (--levels may raise it).",
      kProgram};
  app.add_option("input", o.input,
                 "Input: .obj .ply .stl .drc .gltf .glb .vdb .svdag .esvdag .ssvdag .lsvdag")
      ->required();
  app.add_option("output", o.output, "Output: .lsvdag .vdb .nvdb .svdag .esvdag .ssvdag")
      ->required();
  app::addInputOptions(app, o.in);
  app.add_option("-j,--threads", o.threads,
                 "Worker threads (default: all cores); output is identical for any count")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--vdb-type", o.vdbType,
                 ".vdb output: bool (BoolGrid, default; every OpenVDB reader opens it) or mask "
                 "(MaskGrid: about half the memory and file, but Debian's pyopenvdb and other "
                 "readers built without it cannot open it). The grid's class is fog volume "
                 "(1 inside, 0 outside)")
      ->check(CLI::IsMember({"mask", "bool"}));
  app.add_option("--nvdb-type", o.nvdbType,
                 ".nvdb output: float (default: a fog volume, active voxels 1.0 and background "
                 "0, what NanoVDB's samplers and ray marchers read) or mask (a ValueMask grid, "
                 "the active states only: about a tenth of the size)")
      ->check(CLI::IsMember({"float", "mask"}));
  app.add_option("--lod", o.lod,
                 "Coarsen to level of detail H before writing: each 2^H cube becomes one voxel "
                 "(.vdb and .nvdb output keep the scene's place: voxels 2^H times larger)")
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
  app.add_flag("-f,--force", o.force,
               "Overwrite an existing output (and --stats-json file). Without it an existing "
               "file is kept and nothing is done (exit 2). The new file replaces the old "
               "atomically and keeps its permissions; a symbolic link is followed (the file it "
               "names is replaced, the link stays)");
  app.add_option("--stats-json", o.statsPath,
                 "Write statistics (counts, sizes, timings) as JSON to this file");
  app.add_flag("--lossy", o.lossy,
               "Run the lossy pass: merge similar rare subtrees (after van der Laan et al. "
               "2020), by default choosing merges by bytes saved per voxel changed. The exact "
               "error is measured and stored in the file's metadata");
  app.add_option("--method", o.methodName,
                 "--lossy: how merges are chosen. rd (default): each rare subtree's nearest "
                 "subtrees, taken from the top height down while they save at least --min-gain "
                 "bytes per voxel changed, or as --max-error / --max-bytes allow. paper: the "
                 "paper's Markov clustering per height, bottom up")
      ->check(CLI::IsMember({"rd", "paper"}));
  app.add_option("--diff-factor", o.diffFactor,
                 "--lossy: difference factor p; subtrees of height h are similar when they differ "
                 "in at most round(h^2 p) voxels (default 2 for rd, 1 for paper)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--max-refcount", o.maxRefCount,
                 "--lossy: merge only subtrees that appear at most N times in the scene "
                 "(default 16 for rd, 1 for paper)")
      ->check(CLI::PositiveNumber);
  app.add_option("--min-gain", o.lossyOptions.minGain,
                 "--lossy, rd without a budget: take the merges that save at least G bytes (the "
                 "paper's accounting) per voxel changed (default 2.5); larger G: fewer merges, "
                 "less error");
  app.add_option("--loose-topology", o.lossyOptions.looseTopology,
                 "--lossy, rd: how far merged subtrees' structure may differ at the bottom. 0: "
                 "not at all (no 2x2x2 block empties or fills, as in the paper); 1 (default): "
                 "2x2x2 blocks may; 2: 4x4x4 leaves may too (slower)")
      ->check(CLI::Range(0, 2));
  app.add_option("--transforms", o.transformsName,
                 "--lossy, rd: merges up to a symmetry of the cube. all: subtrees equal up to "
                 "an axis permutation or reflection count as one, and a subtree may merge into a "
                 "turned copy of its target (smaller in the symmetric encodings); reflections: "
                 "the 8 reflections only; none: as they are. auto (default): all for "
                 "--encoding symmetric and symmetric-cross, reflections for .ssvdag output, "
                 "none otherwise")
      ->check(CLI::IsMember({"auto", "none", "all", "reflections"}));
  app.add_option("--max-error", o.maxError,
                 "--lossy: error budget, a fraction (0.02) or a percentage (2%) of the voxels; "
                 "the exact error never exceeds it. rd: the most bytes saved that fit; paper: the "
                 "merges with the most bytes saved per voxel changed are applied first");
  app.add_option("--max-bytes", o.maxBytes,
                 "--lossy, rd: byte budget (12M, 800K or bytes) for the node data in the output "
                 "encoding (--encoding; svdag for .svdag output): the least error that fits, "
                 "within 1% below the budget; an error when even every merge does not fit");
  app.add_option("--inflation", o.lossyOptions.inflation,
                 "--lossy --method paper: Markov clustering inflation r > 1; larger makes "
                 "smaller clusters (default 2)");
  app.add_flag("--strict", o.lossyOptions.strict,
               "--lossy --method paper: replace only cluster members within the threshold of "
               "their representative");
  app.add_flag("-q,--quiet", o.quiet, "No progress bar and no summary");
  app.set_version_flag("--version", app::versionLine(kProgram));
  if (int rc = app::parseCommandLine(app, argc, argv); rc >= 0) return rc;
  return check(app, o);
}

}  // namespace lsvdag::convert
