// lsvdag-convert's command line: the options, parsed and checked.
#pragma once

#include <string>

#include "input_options.h"
#include "lsvdag/io/scene_io.h"
#include "lsvdag/lossy.h"

namespace lsvdag::convert {

struct Options {
  std::string input, output, statsPath;
  io::SceneFormat inFormat = io::SceneFormat::kUnknown;
  io::SceneFormat outFormat = io::SceneFormat::kUnknown;
  app::InputOptions in;  // how a mesh or .vdb input is built
  int threads = 0, lod = 0;
  bool quiet = false, zstd = false;
  bool force = false;  // replace an existing output (and --stats-json)
  std::string vdbType = "bool";
  std::string nvdbType = "float";
  std::string encodingName = "svdag";
  NodeEncoding encoding = NodeEncoding::kSvdag;
  bool lossy = false;
  LossyOptions lossyOptions;
  std::string maxError;  // a fraction or a percentage ("2%")
  std::string maxBytes;  // a size ("12M") or a number of bytes
  std::string methodName = "rd";
  std::string transformsName = "auto";
  double diffFactor = 0;     // --diff-factor, when given
  uint64_t maxRefCount = 0;  // --max-refcount, when given
};

/// Whether output in `format` applies --lod itself (the .vdb and .nvdb
/// exports: the grid keeps the scene's place, its voxels 2^lod times larger).
inline bool exportsLod(io::SceneFormat format) {
  return format == io::SceneFormat::kVdb || format == io::SceneFormat::kNvdb;
}

/// Parses and checks the command line into `o`. Returns -1 to go on, or the
/// exit code after --help or --version (kExitOk) or a usage error (printed,
/// kExitUsage).
int parseCommandLine(int argc, char** argv, Options& o);

}  // namespace lsvdag::convert
