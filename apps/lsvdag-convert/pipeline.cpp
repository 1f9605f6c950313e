#include "pipeline.h"

#include "core/text.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <utility>

#include "lsvdag/io/nanovdb_io.h"
#include "lsvdag/io/paper_compact_io.h"
#include "lsvdag/io/svdag_io.h"
#include "lsvdag/io/vdb_io.h"

namespace lsvdag::convert {
namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

std::string baseName(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

Status withPath(const std::string& path, const Status& s) {
  if (s.message().rfind(path, 0) == 0) return s;  // already names the file
  return Status(s.code(), path + ": " + s.message());
}

// The lossy pass's options and measured error, in the file's metadata. The
// paper's method writes the keys it always wrote (a file without
// lossy.method was made by it); the rate-distortion method says so.
void recordLossy(const LossyOptions& lo, const LossyStats& stats, Metadata& meta) {
  const bool paper = lo.method == LossyMethod::kPaper;
  const double p = effectiveDiffFactor(lo);
  const uint64_t r = effectiveMaxRefCount(lo);
  for (const char* key :
       {kMetaLossyMethod, kMetaLossyInflation, kMetaLossyStrict, kMetaLossyMaxError, kMetaLossyGain,
        kMetaLossyMinGain, kMetaLossyLooseTopology, kMetaLossyMaxBytes, kMetaLossyBytesEncoding,
        kMetaLossyTransforms})
    meta.erase(key);
  meta[kMetaError] = detail::formatNumber(stats.error());
  meta[kMetaLossyDiffFactor] = detail::formatNumber(p);
  meta[kMetaLossyMaxRefCount] = std::to_string(r);
  std::string line;
  if (paper) {
    meta[kMetaLossyInflation] = detail::formatNumber(lo.inflation);
    meta[kMetaLossyStrict] = lo.strict ? "true" : "false";
    line = "lossy=p:" + detail::formatNumber(p) + ",r:" + detail::formatNumber(lo.inflation) +
           ",R:" + std::to_string(r) + (lo.strict ? ",strict" : "");
  } else {
    meta[kMetaLossyMethod] = "rate-distortion";
    meta[kMetaLossyGain] = detail::formatNumber(stats.gain);
    meta[kMetaLossyLooseTopology] = std::to_string(lo.looseTopology);
    line = "lossy=rd,p:" + detail::formatNumber(p) + ",R:" + std::to_string(r) +
           ",loose:" + std::to_string(lo.looseTopology);
    if (lo.transforms != LossyTransforms::kNone) {
      const char* t = lo.transforms == LossyTransforms::kAll ? "all" : "reflections";
      meta[kMetaLossyTransforms] = t;
      line += std::string(",transforms:") + t;
    }
    if (lo.maxError < 0 && lo.maxBytes == 0) {
      meta[kMetaLossyMinGain] = detail::formatNumber(lo.minGain);
      line += ",min-gain:" + detail::formatNumber(lo.minGain);
    }
  }
  if (lo.maxError >= 0) {
    meta[kMetaLossyMaxError] = detail::formatNumber(lo.maxError);
    line += ",max-error:" + detail::formatNumber(lo.maxError);
  }
  if (lo.maxBytes > 0) {
    meta[kMetaLossyMaxBytes] = std::to_string(lo.maxBytes);
    meta[kMetaLossyBytesEncoding] = encodingName(lo.bytesEncoding);
    line += ",max-bytes:" + std::to_string(lo.maxBytes) + ":" + encodingName(lo.bytesEncoding);
  }
  meta[kMetaLossyVoxelsChanged] = std::to_string(stats.voxelsChanged);
  meta[kMetaLossyVoxelsInput] = std::to_string(stats.voxels);
  std::string& options = meta[kMetaOptions];
  options += std::string(options.empty() ? "" : " ") + line;
}

// Writes `dag` (taken over: a compact encoding frees it while encoding).
Status save(const Options& o, Dag&& dag, const Metadata& meta, app::ProgressBar& bar) {
  switch (o.outFormat) {
    case io::SceneFormat::kLsvdag: {
      WriteOptions w;
      if (o.zstd) w.nodeCompression = SectionCompression::kZstd;
      w.encoding = o.encoding;
      w.threads = o.threads;
      return writeFile(o.output, std::move(dag), meta, w);
    }
    case io::SceneFormat::kVdb: {
      io::VdbExportOptions v;
      v.type = o.vdbType == "bool" ? io::VdbGridType::kBool : io::VdbGridType::kMask;
      v.lod = o.lod;
      v.metadata = meta;
      v.memoryLimit = app::remainingBudget(o.in.memoryLimitBytes);
      v.progress = bar.callback();
      return io::writeVdb(o.output, dag, v);
    }
    case io::SceneFormat::kNvdb: {
      io::NanoVdbExportOptions n;
      n.type = o.nvdbType == "mask" ? io::NanoVdbGridType::kMask : io::NanoVdbGridType::kFloat;
      n.lod = o.lod;
      n.metadata = meta;
      n.memoryLimit = app::remainingBudget(o.in.memoryLimitBytes);
      n.progress = bar.callback();
      return io::writeNanoVdb(o.output, dag, n);
    }
    case io::SceneFormat::kSvdag:
      return io::writeSvdag(o.output, dag);
    case io::SceneFormat::kEsvdag:
      return io::writePaperCompact(o.output, dag, false);
    case io::SceneFormat::kSsvdag:
      return io::writePaperCompact(o.output, dag, true);
    default:
      return internalError("unknown output kind");
  }
}

// The folder `path` will be written into exists and can be written: checked
// before the work, so that a typo in it is not found after a whole conversion.
Status checkWritableFolder(const std::string& path, const char* what) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  const std::string folder = parent.empty() ? std::string(".") : parent.string();
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec))
    return ioError(std::string(what) + " '" + path + "': folder '" + folder + "' does not exist");
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    return ioError(std::string(what) + " '" + path + "': folder '" + folder + "' is not writable");
  return Status::ok();
}

// Every rank learns whether rank 0 read the scene (the others' status is
// theirs): a failure on rank 0 is reported there, the others fail quietly.
Status agreeOnScene(Communicator& comm, const Status& loaded) {
  std::vector<uint8_t> mine{static_cast<uint8_t>(loaded.isOk() ? 1 : 0)}, all;
  std::vector<uint64_t> counts;
  LSVDAG_RETURN_IF_ERROR(comm.allGather(mine, all, counts));
  if (all.empty() || all[0] == 1) return Status::ok();
  if (comm.rank() == 0) return loaded;
  return ioError("rank 0 could not read the input");
}

}  // namespace

Result<Run> run(Options& o, app::ProgressBar& bar, std::string* usage) {
  LSVDAG_RETURN_IF_ERROR(checkWritableFolder(o.output, "output"));
  if (!o.statsPath.empty())
    LSVDAG_RETURN_IF_ERROR(checkWritableFolder(o.statsPath, "--stats-json"));
  const auto t0 = Clock::now();
  // Under mpirun, ranks other than 0 take part in the build of a mesh or
  // .vdb input and in the lossy pass, and stop there; rank 0 goes on alone
  // (and reads alone what is not built).
  Communicator* comm = o.in.communicator;
  const bool helper = comm != nullptr && comm->rank() != 0;
  const bool lossyAcross = o.lossy && comm != nullptr && comm->size() > 1;
  const bool built = io::builtFromVoxels(o.inFormat);
  if (helper && !built && !lossyAcross) return Run{};
  Result<io::Scene> loaded = helper && !built ? Result<io::Scene>(io::Scene{})
                                              : app::readInput(o.input, o.in, o.threads, bar);
  bar.finish();
  if (lossyAcross) {
    // The ranks go on to the pass together only if rank 0 has the scene.
    LSVDAG_RETURN_IF_ERROR(agreeOnScene(*comm, loaded.status()));
  }
  if (!loaded) return loaded.status();
  if (helper && !lossyAcross) return Run{};
  const auto t1 = Clock::now();
  if (!o.quiet) {
    for (const std::string& note : loaded->notes)
      std::cerr << "lsvdag-convert: note: " << note << "\n";
  }

  Run r;
  r.input = loaded->stats;
  Dag dag = std::move(loaded->dag);
  r.meta = std::move(loaded->metadata);
  r.meta[kMetaProducer] = "lsvdag-convert " LSVDAG_VERSION_STRING;
  r.meta[kMetaSource] = baseName(o.input);
  if (o.lossy) {
    const auto l0 = Clock::now();
    o.lossyOptions.progress = bar.callback();
    // The pass allocates and frees large per-height arrays; the build runs
    // faster with glibc's default.
    app::returnLargeFreesPromptly();
    o.lossyOptions.memoryLimit = app::remainingBudget(o.in.memoryLimitBytes) / 8;
    if (lossyAcross) o.lossyOptions.communicator = comm;
    Result<LossyResult> lossy = compressLossy(std::move(dag), o.lossyOptions);
    bar.finish();
    if (!lossy) return lossy.status();
    if (helper) return Run{};  // its share is searched; rank 0 writes
    dag = std::move(lossy->dag);
    r.lossy = std::move(lossy->stats);
    recordLossy(o.lossyOptions, *r.lossy, r.meta);
    r.lossySeconds = seconds(l0, Clock::now());
  }
  const auto t1b = Clock::now();
  if (o.lod > dag.levels) {
    *usage = app::lodExceeds(o.lod, dag.levels, o.input);
    return invalidArgument(*usage);
  }
  // The .vdb and .nvdb exports apply the level of detail themselves,
  // keeping their transform.
  if (o.lod > 0 && !exportsLod(o.outFormat)) {
    Result<Dag> coarse = coarsen(dag, o.lod);
    if (!coarse) return coarse.status();
    dag = std::move(coarse).value();
    r.meta[kMetaOptions] += " lod=" + std::to_string(o.lod);
  }
  r.written.levels = dag.levels;
  r.written.voxels = voxelCount(dag);
  r.written.nodes = dag.totalNodes();
  for (int h = 0; h <= dag.levels; ++h) r.written.nodesPerHeight.push_back(dag.nodeCount(h));
  r.written.sizes = dagSizes(dag);
  bar.update(Progress{"write", 0, 0});
  Status written = save(o, std::move(dag), r.meta, bar);
  bar.finish();
  if (!written.isOk()) return withPath(o.output, written);
  const auto t2 = Clock::now();
  r.loadSeconds = seconds(t0, t1);
  r.writeSeconds = seconds(t1b, t2);
  r.totalSeconds = seconds(t0, t2);
  return r;
}

}  // namespace lsvdag::convert
