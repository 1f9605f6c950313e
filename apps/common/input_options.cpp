#include "input_options.h"

#include <unistd.h>

#include <cctype>

#include "CLI/CLI.hpp"
#include "core/memory.h"
#include "lsvdag/dag.h"

namespace lsvdag::app {

bool parseSize(const std::string& text, uint64_t& out) {
  if (text.empty()) return false;
  uint64_t scale = 1;
  std::string digits = text;
  switch (std::toupper(static_cast<unsigned char>(text.back()))) {
    case 'K':
      scale = uint64_t{1} << 10;
      break;
    case 'M':
      scale = uint64_t{1} << 20;
      break;
    case 'G':
      scale = uint64_t{1} << 30;
      break;
    case 'T':
      scale = uint64_t{1} << 40;
      break;
    default:
      break;
  }
  if (scale != 1) digits.pop_back();
  if (digits.empty() || digits.size() > 19) return false;
  uint64_t v = 0;
  for (char c : digits) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + static_cast<uint64_t>(c - '0');
  }
  if (v == 0 || v > UINT64_MAX / scale) return false;
  out = v * scale;
  return true;
}

namespace {

bool any(const std::vector<io::SceneFormat>& inputs, io::SceneFormat f) {
  for (io::SceneFormat i : inputs) {
    if (i == f) return true;
  }
  return false;
}

}  // namespace

void addInputOptions(CLI::App& app, InputOptions& o) {
  o.program = app.get_name();
  const std::string group = "Input";
  app.add_option(
         "-l,--levels", o.levels,
         "Levels L: the scene is a cube of 2^L voxels per side (3..20). Required for meshes; "
         "for .vdb input the least L to use")
      ->check(CLI::Range(kMinLevels, kMaxLevels))
      ->group(group);
  app.add_option("--bbox", o.bbox,
                 "Meshes: world box minx miny minz maxx maxy maxz; the scene cube is centred on it "
                 "with side "
                 "equal to its longest extent; geometry outside is clipped")
      ->expected(6)
      ->group(group);
  app.add_option(
         "--chunk-levels", o.chunkLevels,
         "Chunk size C in levels (3..L; default min(L, 9), less under a small --memory-limit); "
         "output is identical for any value")
      ->check(CLI::Range(3, kMaxLevels))
      ->group(group);
  app.add_option("--grid", o.grid,
                 ".vdb input: the grid to read (default: the only grid, or the first)")
      ->group(group);
  app.add_option("--vdb-voxels", o.vdbVoxels,
                 ".vdb input: which voxels: active, surface (inside voxels with a face neighbour "
                 "outside) or "
                 "interior (all inside voxels). Default: surface for level sets, active otherwise")
      ->check(CLI::IsMember({"active", "surface", "interior"}))
      ->group(group);
  app.add_option("--vdb-threshold", o.vdbThreshold,
                 ".vdb input (fog volumes): keep active voxels with value > T")
      ->group(group);
  app.add_option("--memory-limit", o.memoryLimit,
                 "Memory for the whole run, e.g. 4G, 512M, 100K or bytes (default: half of the "
                 "physical memory). Level tables past their share spill to zstd files in "
                 "--tmpdir; the lossy pass works in batches that fit. Output is identical")
      ->group(group);
  app.add_option("--tmpdir", o.tmpDir,
                 "Directory for spill files (default: $TMPDIR or /tmp); they are removed at exit")
      ->group(group);
}

bool builtInMemory(const std::string& path) {
  const io::SceneFormat f = io::sceneFormatOf(path);
  return f == io::SceneFormat::kMesh || f == io::SceneFormat::kVdb ||
         f == io::SceneFormat::kSvdag || f == io::SceneFormat::kEsvdag ||
         f == io::SceneFormat::kSsvdag || f == io::SceneFormat::kNvdb;
}

std::string checkInputOptions(const CLI::App& app, InputOptions& o,
                              const std::vector<io::SceneFormat>& inputs) {
  const bool mesh = any(inputs, io::SceneFormat::kMesh);
  const bool vdb = any(inputs, io::SceneFormat::kVdb);
  if (mesh && o.levels == 0) return "--levels is required for mesh input";
  if (!mesh && !vdb && o.levels != 0 && !inputs.empty()) {
    return "--levels applies to mesh and .vdb input; a " +
           std::string(io::sceneFormatName(inputs.front())) + " file has its own levels";
  }
  if (!o.bbox.empty() && !mesh) return "--bbox applies to mesh input only";
  if (o.levels != 0 && o.chunkLevels > o.levels) {
    return "--chunk-levels " + std::to_string(o.chunkLevels) + " exceeds --levels " +
           std::to_string(o.levels);
  }
  if (!vdb && (!o.grid.empty() || !o.vdbVoxels.empty() || o.vdbThreshold)) {
    return "--grid, --vdb-voxels and --vdb-threshold apply to .vdb input only";
  }
  if (app.count("--memory-limit") && !parseSize(o.memoryLimit, o.memoryLimitBytes)) {
    return "--memory-limit '" + o.memoryLimit +
           "' is not a size > 0 such as 4G, 512M, 100K or a number of bytes";
  }
  if (!app.count("--memory-limit")) o.memoryLimitBytes = defaultMemoryLimit();
  return "";
}

uint64_t defaultMemoryLimit() { return detail::halfPhysicalMemory(); }

uint64_t remainingBudget(uint64_t limit) {
  releaseFreeMemory();
  const uint64_t used = residentBytes();
  // Below an eighth of the limit left, the limit was too small for the input
  // alone; the builder then still works within that eighth.
  return used + limit / 8 < limit ? limit - used : limit / 8;
}

Result<io::Scene> readInput(const std::string& path, const InputOptions& o, int threads,
                            ProgressBar& bar) {
  // Each option goes to the inputs it applies to (checkInputOptions() made
  // sure it applies to one of them).
  const io::SceneFormat format = io::sceneFormatOf(path);
  const bool mesh = format == io::SceneFormat::kMesh, vdb = format == io::SceneFormat::kVdb;
  io::SceneOptions s;
  if (mesh || vdb) s.levels = o.levels;
  if (mesh && !o.bbox.empty()) {
    s.fit.useBox = true;
    for (size_t k = 0; k < 3; ++k) {
      s.fit.boxMin[k] = o.bbox[k];
      s.fit.boxMax[k] = o.bbox[k + 3];
    }
  }
  if (vdb) {
    s.grid = o.grid;
    if (o.vdbVoxels == "active") s.voxels = io::VdbVoxels::kActive;
    if (o.vdbVoxels == "surface") s.voxels = io::VdbVoxels::kSurface;
    if (o.vdbVoxels == "interior") s.voxels = io::VdbVoxels::kInterior;
    s.threshold = o.vdbThreshold;
  }
  s.build.threads = threads;
  s.build.chunkLevels = o.chunkLevels;
  s.build.progress = bar.callback();
  s.build.memoryLimit = o.memoryLimitBytes;
  s.build.tmpDir = o.tmpDir;
  s.build.communicator = o.communicator;
  const uint64_t limit = o.memoryLimitBytes;
  const bool given = !o.memoryLimit.empty();
  const std::string program = o.program.empty() ? std::string("lsvdag") : o.program;
  s.buildMemoryLimit = [limit, given, path, program] {
    const uint64_t left = remainingBudget(limit);
    const uint64_t used = residentBytes();
    // The input and the scene's Dag must fit whatever the limit: say so at
    // the start rather than pretend to hold a limit the input alone passes.
    if (given && used > limit / 2) {
      std::cerr << program << ": warning: --memory-limit " << (limit >> 20)
                << " MiB cannot be held: the process takes " << (used >> 20)
                << " MiB with the input " << path
                << " read, and the scene's Dag comes on top; give at least " << ((2 * used) >> 20)
                << " MiB (the run goes on, spilling what it can)\n";
    }
    return left;
  };
  return io::readScene(path, s);
}

}  // namespace lsvdag::app
