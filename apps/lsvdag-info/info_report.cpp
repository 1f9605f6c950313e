// What lsvdag-info prints about a scene, as text or as JSON: for a .lsvdag
// file what it holds, for a scene built in memory what it would hold. Used by
// lsvdag-info and by the Python module's info().
#include "info_report.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "app_support.h"
#include "core/text.h"
#include "lsvdag/encoding.h"

namespace lsvdag::info {
namespace {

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

}  // namespace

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

}  // namespace lsvdag::info
