#include "report.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>
#include <thread>

#include "app_support.h"

namespace lsvdag::convert {
namespace {

void writeLossyJson(app::JsonWriter& j, const LossyStats& r) {
  j.key("lossy").beginObject();
  j.key("voxels_input").value(r.voxels).key("voxels_changed").value(r.voxelsChanged);
  j.key("error").value(r.error()).key("merges").value(r.merges);
  j.key("rewiring_seconds").value(r.rewiringSeconds).key("measure_seconds").value(r.measureSeconds);
  if (r.selections > 0) j.key("gain").value(r.gain).key("selections").value(r.selections);
  j.key("ranks").value(r.ranks).key("sent_bytes").value(r.sentBytes);
  j.key("heights").beginArray();
  for (const LossyHeightStats& h : r.heights) {
    j.beginObject();
    j.key("height").value(h.height).key("nodes").value(h.nodes);
    j.key("candidates").value(h.candidates).key("comparisons").value(h.comparisons);
    j.key("edges").value(h.edges);
    j.key("islands").value(h.islands).key("largest_island").value(h.largestIsland);
    j.key("clusters").value(h.clusters).key("replaced").value(h.replaced);
    j.key("voxels_changed").value(h.voxelsChanged).key("nodes_after").value(h.nodesAfter);
    j.key("paper_bytes_before").value(h.paperBytesBefore);
    j.key("paper_bytes_after").value(h.paperBytesAfter);
    j.key("similarity_seconds").value(h.similaritySeconds);
    j.key("clustering_seconds").value(h.clusteringSeconds);
    j.endObject();
  }
  j.endArray();
  j.endObject();
}

}  // namespace

std::string statsJson(const Options& o, const Run& r) {
  const bool built = io::builtFromVoxels(o.inFormat);
  const Run::Written& w = r.written;
  app::JsonWriter j;
  j.beginObject();
  j.key("input").value(o.input).key("output").value(o.output);
  if (o.inFormat == io::SceneFormat::kMesh) j.key("triangles").value(r.input.triangles);
  j.key("levels").value(w.levels);
  if (built) {
    j.key("chunk_levels").value(r.input.build.chunkLevels);
    j.key("threads").value(
        o.threads > 0 ? o.threads
                      : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  }
  j.key("spill_bytes").value(r.input.build.spillBytes);
  j.key("spill_runs").value(r.input.build.spillRuns);
  if (built) {
    j.key("ranks").value(r.input.build.ranks);
    j.key("sent_bytes").value(r.input.build.sentBytes);
    j.key("wait_seconds").value(r.input.build.waitSeconds);
    j.key("merge_seconds").value(r.input.build.mergeSeconds);
    j.key("gather_seconds").value(r.input.build.gatherSeconds);
  }
  j.key("voxels").value(w.voxels).key("nodes").value(w.nodes);
  j.key("nodes_per_height").beginArray();
  for (const uint32_t n : w.nodesPerHeight) j.value(n);
  j.endArray();
  j.key("bytes_svdag").value(w.sizes.svdagBytes()).key("bytes_paper").value(w.sizes.paperBytes);
  if (o.outFormat == io::SceneFormat::kLsvdag) j.key("encoding").value(encodingName(o.encoding));
  j.key("seconds").beginObject();
  j.key("read").value(r.input.readSeconds).key("build").value(r.input.buildSeconds);
  j.key("load").value(r.loadSeconds);
  if (r.lossy) j.key("lossy").value(r.lossySeconds);
  j.key("write").value(r.writeSeconds).key("total").value(r.totalSeconds);
  j.endObject();
  if (r.lossy) writeLossyJson(j, *r.lossy);
  j.endObject();
  return j.str();
}

Status writeStatsJson(const Options& o, const Run& r) {
  return app::writeTextFile(o.statsPath, statsJson(o, r) + "\n");
}

Status writeStatsJsonOrDropOutput(const Options& o, const Run& r) {
  if (o.statsPath.empty()) return Status::ok();
  Status s = writeStatsJson(o, r);
  if (s.isOk()) return s;
  std::error_code ec;
  std::filesystem::remove(o.output, ec);
  return Status(s.code(), s.message() + " (so '" + o.output + "' was not kept either)");
}

void printSummary(const Options& o, const Run& r) {
  const Run::Written& w = r.written;
  const std::string lodNote =
      o.lod > 0 && exportsLod(o.outFormat) ? " (before --lod " + std::to_string(o.lod) + ")" : "";
  // What was written first (the file's own size, in whatever format), then
  // the scene's size in the svdag layout and the paper's accounting.
  std::error_code ec;
  const uintmax_t file = std::filesystem::file_size(o.output, ec);
  std::printf(
      "%s: %llu bytes written, %llu voxels, %llu nodes, %llu bytes in the svdag layout, %llu "
      "bytes (paper accounting), %.2f s%s\n",
      o.output.c_str(), ec ? 0ULL : static_cast<unsigned long long>(file),
      static_cast<unsigned long long>(w.voxels), static_cast<unsigned long long>(w.nodes),
      static_cast<unsigned long long>(w.sizes.svdagBytes()),
      static_cast<unsigned long long>(w.sizes.paperBytes), r.totalSeconds, lodNote.c_str());
  if (r.input.build.ranks > 1) {
    std::printf("built across %d ranks: %.1f MB sent between them, %.2f s\n", r.input.build.ranks,
                static_cast<double>(r.input.build.sentBytes) / 1e6, r.input.buildSeconds);
  }
  if (r.lossy) {
    std::printf(
        "lossy pass: %llu subtrees merged, %llu of %llu voxels changed (exact error "
        "%.4f%%), %.2f s\n",
        static_cast<unsigned long long>(r.lossy->merges),
        static_cast<unsigned long long>(r.lossy->voxelsChanged),
        static_cast<unsigned long long>(r.lossy->voxels), 100.0 * r.lossy->error(), r.lossySeconds);
    if (r.lossy->ranks > 1) {
      std::printf("lossy pass across %d ranks: %.1f MB sent between them\n", r.lossy->ranks,
                  static_cast<double>(r.lossy->sentBytes) / 1e6);
    }
  }
}

}  // namespace lsvdag::convert
