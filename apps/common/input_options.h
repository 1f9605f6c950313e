// The input side of the tools that read a scene (lsvdag-convert, lsvdag-info,
// lsvdag-diff, lsvdag-render): the options that say how a mesh or .vdb input
// is built, written once here so that every tool's --help says the same, and
// the read itself through io::readScene().
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "app_support.h"
#include "lsvdag/io/scene_io.h"
#include "lsvdag/status.h"

namespace CLI {
class App;
}

namespace lsvdag::app {

struct InputOptions {
  int levels = 0;
  std::vector<double> bbox;  // minx miny minz maxx maxy maxz, or empty
  int chunkLevels = 0;
  std::string grid, vdbVoxels;
  std::optional<double> vdbThreshold;
  std::string memoryLimit, tmpDir;
  /// --memory-limit in bytes (default half of the physical memory), set by
  /// checkInputOptions().
  uint64_t memoryLimitBytes = 0;
  /// The tool's name for messages, set by addInputOptions().
  std::string program;
  /// The ranks a mesh or .vdb input is built across (lsvdag-convert under
  /// mpirun); null: this process builds alone.
  Communicator* communicator = nullptr;
};

/// Adds --levels (-l), --bbox, --chunk-levels, --grid, --vdb-voxels,
/// --vdb-threshold, --memory-limit and --tmpdir to `app`, under the heading
/// "Input" of its --help.
void addInputOptions(CLI::App& app, InputOptions& o);

/// Whether the tools build the input at `path` in memory: a mesh, a .vdb or
/// a .svdag file (and a .nvdb file, which readScene() refuses, saying that
/// NanoVDB input is not read). lsvdag-info, lsvdag-diff and lsvdag-render
/// read any other file as .lsvdag.
bool builtInMemory(const std::string& path);

/// Checks the input options against the formats of the inputs (each a
/// mesh, .vdb, .svdag or .lsvdag), as a usage error: "" when they fit, else
/// the message (for example "--levels is required for mesh input", "--bbox
/// applies to mesh input only"). An option that needs a kind of input fits
/// when one of the inputs is of that kind. Also parses --memory-limit into
/// memoryLimitBytes.
std::string checkInputOptions(const CLI::App& app, InputOptions& o,
                              const std::vector<io::SceneFormat>& inputs);

/// "4G", "512M", "100K" (binary multiples) or a plain number of bytes, > 0.
bool parseSize(const std::string& text, uint64_t& out);

/// Half of the physical memory (0, no limit, if unknown).
uint64_t defaultMemoryLimit();

/// What is left of the process's memory limit `limit` now (after the input
/// is in memory): the limit less the resident memory, or an eighth of the
/// limit when less than that is left.
uint64_t remainingBudget(uint64_t limit);

/// Reads the scene at `path` with io::readScene(): the input options that
/// apply to its format, `threads` workers, progress on `bar` (which may
/// cancel), and the memory limit counted for the whole run (the build gets
/// what the input left). Errors as readScene().
Result<io::Scene> readInput(const std::string& path, const InputOptions& o, int threads,
                            ProgressBar& bar);

}  // namespace lsvdag::app
