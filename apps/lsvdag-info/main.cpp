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
#include "input_options.h"
#include "lsvdag/dag.h"
#include "lsvdag/format.h"
#include "lsvdag/io/scene_io.h"
#include "lsvdag/view.h"

namespace {

using namespace lsvdag;

const char* compressionName(uint8_t c) {
  switch (c) {
    case 0:
      return "raw";
    case 1:
      return "zstd";
    default:
      return "unknown";
  }
}

// Metadata text as a JSON number when it is one (lossy figures are stored as text).
bool asNumber(const Metadata& meta, const char* key, double& out) {
  const auto it = meta.find(key);
  if (it == meta.end() || it->second.empty()) return false;
  char* end = nullptr;
  out = std::strtod(it->second.c_str(), &end);
  return end == it->second.c_str() + it->second.size() && std::isfinite(out);
}

// The lossy pass's record, when the file has one.
void lossyJson(app::JsonWriter& j, const Metadata& meta) {
  double error = 0;
  if (!asNumber(meta, kMetaError, error)) return;
  j.key("lossy").beginObject();
  j.key("error").value(error);
  // Files without lossy.method were made by the paper's method.
  const auto method = meta.find(kMetaLossyMethod);
  j.key("method").value(method == meta.end() ? std::string("paper") : method->second);
  for (const char* key : {kMetaLossyVoxelsChanged, kMetaLossyVoxelsInput, kMetaLossyMaxRefCount,
                          kMetaLossyLooseTopology, kMetaLossyMaxBytes}) {
    double v = 0;
    if (asNumber(meta, key, v) && v >= 0 && v < 1.8e19)
      j.key(std::string(key).substr(6)).value(static_cast<uint64_t>(v));
  }
  for (const char* key : {kMetaLossyDiffFactor, kMetaLossyInflation, kMetaLossyMaxError,
                          kMetaLossyGain, kMetaLossyMinGain}) {
    double v = 0;
    if (asNumber(meta, key, v)) j.key(std::string(key).substr(6)).value(v);
  }
  if (const auto it = meta.find(kMetaLossyBytesEncoding); it != meta.end())
    j.key("bytes_encoding").value(it->second);
  if (const auto it = meta.find(kMetaLossyTransforms); it != meta.end())
    j.key("transforms").value(it->second);
  if (const auto it = meta.find(kMetaLossyStrict); it != meta.end())
    j.key("strict").value(it->second == "true");
  j.endObject();
}

// Each encoding's node section plus level table, as encodedBytes() computes
// it without writing a file (an encoding that cannot address the Dag is left out).
std::vector<std::pair<NodeEncoding, uint64_t>> encodingSizes(const Dag& dag) {
  std::vector<std::pair<NodeEncoding, uint64_t>> sizes;
  for (const NodeEncoding e : kNodeEncodings) {
    if (const Result<uint64_t> bytes = encodedBytes(dag, e)) sizes.emplace_back(e, *bytes);
  }
  return sizes;
}

void encodingSizesJson(app::JsonWriter& j, const Dag& dag) {
  j.key("bytes_by_encoding").beginObject();
  for (const auto& [e, bytes] : encodingSizes(dag)) j.key(encodingName(e)).value(bytes);
  j.endObject();
  // The symmetry pass without pointer compression: an accounting figure.
  if (const Result<uint64_t> alone = symmetryAloneBytes(dag)) {
    j.key("bytes_symmetry_alone").value(*alone);
  }
  // The cross-level pass alone, every match taken, in svdag words.
  if (const Result<uint64_t> alone = crossLevelAloneBytes(dag)) {
    j.key("bytes_cross_level_alone").value(*alone);
  }
}

void encodingSizesText(const Dag& dag) {
  std::cout << "  encodings  ";
  for (const auto& [e, bytes] : encodingSizes(dag))
    std::cout << " " << encodingName(e) << " " << bytes;
  std::cout << " (bytes of node section and level table, and XCRL for the -cross ones)\n";
}

std::string toJson(const std::string& path, const FileContents& file, const DagSizes& sizes) {
  const FileInfo& info = file.info;
  app::JsonWriter j;
  j.beginObject();
  j.key("file").value(path);
  j.key("format_version").value(formatVersionString(info.version));
  j.key("encoding").value(encodingName(info.encoding));
  j.key("file_bytes").value(info.fileBytes);
  j.key("levels").value(info.levels);
  j.key("voxels").value(info.voxelCount);
  j.key("nodes").value(info.totalNodes());
  j.key("nodes_per_height").beginArray();
  for (int h = 0; h <= info.levels; ++h) j.value(info.nodeCount(h));
  j.endArray();
  j.key("bytes_svdag").value(sizes.svdagBytes());
  j.key("bytes_paper").value(sizes.paperBytes);
  encodingSizesJson(j, file.dag);
  j.key("grid").beginObject();
  j.key("origin").beginArray();
  for (double o : info.transform.origin) j.value(o);
  j.endArray();
  j.key("voxel_size").value(info.transform.voxelSize);
  j.endObject();
  j.key("sections").beginArray();
  for (const SectionInfo& s : info.sections) {
    char checksum[24];
    std::snprintf(checksum, sizeof checksum, "%016llx",
                  static_cast<unsigned long long>(s.checksum));
    j.beginObject();
    j.key("tag").value(s.tag);
    j.key("required").value(s.required);
    j.key("known").value(s.known);
    j.key("compression").value(compressionName(s.compression));
    j.key("offset").value(s.offset);
    j.key("stored_bytes").value(s.storedLength);
    j.key("raw_bytes").value(s.rawLength);
    j.key("xxh64").value(std::string(checksum));
    j.endObject();
  }
  j.endArray();
  lossyJson(j, file.info.metadata);
  j.key("metadata").beginObject();
  for (const auto& [k, v] : file.info.metadata) j.key(k).value(v);
  j.endObject();
  j.endObject();
  return j.str();
}

void printText(const std::string& path, const FileContents& file, const DagSizes& sizes) {
  const FileInfo& info = file.info;
  std::cout << path << "\n";
  std::cout << "  format      " << formatVersionString(info.version) << ", " << info.fileBytes
            << " bytes, " << encodingName(info.encoding) << " encoding\n";
  std::cout << "  levels      " << info.levels << " (" << (1u << info.levels) << "^3 voxels)\n";
  std::cout << "  voxels      " << info.voxelCount << "\n";
  std::cout << "  grid        origin (" << detail::formatNumber(info.transform.origin[0]) << ", "
            << detail::formatNumber(info.transform.origin[1]) << ", "
            << detail::formatNumber(info.transform.origin[2]) << "), voxel size "
            << detail::formatNumber(info.transform.voxelSize) << "\n";
  std::cout << "  nodes       " << info.totalNodes() << "\n";
  for (const LevelInfo& lv : info.heights) {
    std::cout << "    height " << (lv.height < 10 ? " " : "") << lv.height << "  " << lv.nodeCount
              << (lv.height == kLeafHeight ? " leaves" : "") << "\n";
  }
  std::cout << "  size        " << sizes.svdagBytes() << " bytes svdag (" << sizes.svdagWords
            << " words), " << sizes.paperBytes << " bytes in the paper's accounting\n";
  encodingSizesText(file.dag);
  if (double error = 0; asNumber(file.info.metadata, kMetaError, error)) {
    std::cout << "  lossy       exact error " << detail::formatNumber(100.0 * error) << "%";
    const auto changed = file.info.metadata.find(kMetaLossyVoxelsChanged);
    const auto input = file.info.metadata.find(kMetaLossyVoxelsInput);
    if (changed != file.info.metadata.end() && input != file.info.metadata.end())
      std::cout << " (" << changed->second << " of " << input->second << " voxels changed)";
    const auto method = file.info.metadata.find(kMetaLossyMethod);
    std::cout << ", " << (method == file.info.metadata.end() ? "paper" : method->second)
              << " method";
    const auto transforms = file.info.metadata.find(kMetaLossyTransforms);
    if (transforms != file.info.metadata.end())
      std::cout << ", merges up to "
                << (transforms->second == "all" ? "a symmetry" : "a reflection");
    std::cout << "\n";
  }
  std::cout << "  sections\n";
  for (const SectionInfo& s : info.sections) {
    std::cout << "    " << s.tag << "  " << (s.required ? "required" : "optional") << "  "
              << compressionName(s.compression) << "  at " << s.offset << ", " << s.storedLength
              << " bytes";
    if (s.storedLength != s.rawLength) std::cout << " (" << s.rawLength << " decoded)";
    if (!s.known) std::cout << "  (unknown to this reader, skipped)";
    std::cout << "\n";
  }
  if (!file.info.metadata.empty()) {
    std::cout << "  metadata\n";
    for (const auto& [k, v] : file.info.metadata) std::cout << "    " << k << " = " << v << "\n";
  }
}

// A scene built in memory from a mesh, .vdb or .svdag input: what a file of it
// would say, without the file's own parts (format, sections).
std::string builtJson(const std::string& path, const io::Scene& scene, const DagSizes& sizes) {
  const Dag& dag = scene.dag;
  app::JsonWriter j;
  j.beginObject();
  j.key("file").value(path);
  j.key("input").value(io::sceneFormatName(scene.format));
  j.key("built_in_memory").value(true);
  j.key("levels").value(dag.levels);
  j.key("voxels").value(voxelCount(dag));
  j.key("nodes").value(dag.totalNodes());
  j.key("nodes_per_height").beginArray();
  for (int h = 0; h <= dag.levels; ++h) j.value(dag.nodeCount(h));
  j.endArray();
  j.key("bytes_svdag").value(sizes.svdagBytes());
  j.key("bytes_paper").value(sizes.paperBytes);
  encodingSizesJson(j, dag);
  j.key("grid").beginObject();
  j.key("origin").beginArray();
  for (double o : dag.transform.origin) j.value(o);
  j.endArray();
  j.key("voxel_size").value(dag.transform.voxelSize);
  j.endObject();
  j.key("metadata").beginObject();
  for (const auto& [k, v] : scene.metadata) j.key(k).value(v);
  j.endObject();
  j.endObject();
  return j.str();
}

void printBuilt(const std::string& path, const io::Scene& scene, const DagSizes& sizes) {
  const Dag& dag = scene.dag;
  std::cout << path << "\n";
  std::cout << "  input       " << io::sceneFormatName(scene.format)
            << ", built in memory (not a .lsvdag file)\n";
  std::cout << "  levels      " << dag.levels << " (" << (1u << dag.levels) << "^3 voxels)\n";
  std::cout << "  voxels      " << voxelCount(dag) << "\n";
  std::cout << "  grid        origin (" << detail::formatNumber(dag.transform.origin[0]) << ", "
            << detail::formatNumber(dag.transform.origin[1]) << ", "
            << detail::formatNumber(dag.transform.origin[2]) << "), voxel size "
            << detail::formatNumber(dag.transform.voxelSize) << "\n";
  std::cout << "  nodes       " << dag.totalNodes() << "\n";
  for (int h = dag.levels; h >= kLeafHeight; --h) {
    std::cout << "    height " << (h < 10 ? " " : "") << h << "  " << dag.nodeCount(h)
              << (h == kLeafHeight ? " leaves" : "") << "\n";
  }
  std::cout << "  size        " << sizes.svdagBytes() << " bytes svdag (" << sizes.svdagWords
            << " words), " << sizes.paperBytes << " bytes in the paper's accounting\n";
  encodingSizesText(dag);
  if (!scene.metadata.empty()) {
    std::cout << "  metadata\n";
    for (const auto& [k, v] : scene.metadata) std::cout << "    " << k << " = " << v << "\n";
  }
}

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
      "A mesh (.obj .ply .stl .drc), a .vdb, or the paper tool's .svdag, .esvdag or .ssvdag\n"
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
