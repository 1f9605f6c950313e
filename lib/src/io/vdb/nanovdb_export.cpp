// NanoVDB export (lsvdag/io/nanovdb_io.h): the grid the .vdb export builds
// (same voxels, index coordinates, transform and level of detail), as a
// FloatGrid (1 inside, background 0) or a MaskGrid, converted by NanoVDB's
// openToNanoVDB() and written uncompressed through a stream buffer over the
// temporary file that sees every failed write.
#include <nanovdb/NanoVDB.h>
#include <nanovdb/util/GridChecksum.h>
#include <nanovdb/util/GridStats.h>
#include <nanovdb/util/IO.h>
#include <nanovdb/util/OpenToNanoVDB.h>
#include <openvdb/openvdb.h>
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <memory>
#include <new>
#include <ostream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/file_io.h"
#include "core/memory.h"
#include "io/vdb/export_grid.h"
#include "io/vdb/export_size.h"
#include "io/vdb/fd_write_buffer.h"
#include "io/vdb/vdb_util.h"
#include "lsvdag/io/nanovdb_io.h"
#include "lsvdag/io/vdb_grid.h"
#include "lsvdag/io/vdb_io.h"

namespace lsvdag::io {
namespace {

using Handle = nanovdb::GridHandle<nanovdb::HostBuffer>;

// Bytes of a NanoVDB grid of `n` nodes (one root tile per upper node).
template <typename BuildT>
double nanoGridBytes(const detail::VdbTreeNodes& n) {
  const double rootTile = double(nanovdb::NanoRoot<BuildT>::memUsage(1)) -
                          double(nanovdb::NanoRoot<BuildT>::memUsage(0));
  return double(nanovdb::NanoGrid<BuildT>::memUsage()) +
         double(nanovdb::NanoTree<BuildT>::memUsage()) +
         double(nanovdb::NanoRoot<BuildT>::memUsage(0)) + n.upper * rootTile +
         n.upper * double(nanovdb::NanoUpper<BuildT>::memUsage()) +
         n.lower * double(nanovdb::NanoLower<BuildT>::memUsage()) +
         n.leaves * double(sizeof(nanovdb::NanoLeaf<BuildT>));
}

double nanoBytesOf(NanoVdbGridType type, const detail::VdbTreeNodes& n) {
  return type == NanoVdbGridType::kFloat ? nanoGridBytes<float>(n)
                                         : nanoGridBytes<nanovdb::ValueMask>(n);
}

// The most the export holds at once: the OpenVDB grid (a FloatGrid or a
// MaskGrid) and the NanoVDB grid made from it. openToNanoVDB() also keeps a
// 16-byte entry per node.
double exportBytesOf(NanoVdbGridType type, const std::vector<double>& occurrences, int lod) {
  const int levels = static_cast<int>(occurrences.size()) - 1;
  if (levels - lod < 0) return 0;
  const detail::VdbTreeNodes n = detail::vdbTreeNodes(occurrences, lod);
  const double nano = nanoBytesOf(type, n) + 16.0 * (n.leaves + n.lower + n.upper);
  return nano + detail::vdbTreeBytes(type == NanoVdbGridType::kFloat ? detail::VdbTreeKind::kFloat
                                                                     : detail::VdbTreeKind::kMask,
                                     n);
}

bool hasExtension(const std::string& path, const std::string& ext) {
  if (path.size() < ext.size()) return false;
  for (size_t i = 0; i < ext.size(); ++i) {
    const char c = path[path.size() - ext.size() + i];
    if (std::tolower(static_cast<unsigned char>(c)) != ext[i]) return false;
  }
  return true;
}

Status withPath(const std::string& path, const Status& s) {
  return Status(s.code(), path + ": " + s.message());
}

// The refusal of an export past the memory limit, with the level of detail
// that would fit.
Status checkMemory(const Dag& dag, const NanoVdbExportOptions& options) {
  if (dag.empty() || options.lod < 0 || options.lod > dag.levels) return Status::ok();
  const uint64_t limit =
      options.memoryLimit != 0 ? options.memoryLimit : detail::halfPhysicalMemory();
  if (limit == 0) return Status::ok();
  const std::vector<double> occurrences = detail::occurrencesPerHeight(dag);
  const double need = exportBytesOf(options.type, occurrences, options.lod);
  if (need <= double(limit)) return Status::ok();
  int fits = -1;
  for (int lod = options.lod + 1; lod <= dag.levels && fits < 0; ++lod) {
    if (exportBytesOf(options.type, occurrences, lod) <= double(limit)) fits = lod;
  }
  const double leaves = occurrences[static_cast<size_t>(std::min(dag.levels, 3 + options.lod))];
  char count[32];
  std::snprintf(count, sizeof(count), "%.4g", leaves);
  return outOfRange(
      "cannot export: the NanoVDB export would take about " + detail::approxSizeText(need) +
      " (the OpenVDB grid it is made from and the NanoVDB grid, " + count +
      " leaves of 8^3 voxels), more than the memory limit leaves for it, " +
      detail::approxSizeText(double(limit)) +
      (fits >= 0 ? "; a coarser level of detail fits (--lod " + std::to_string(fits) + ")"
                 : std::string()));
}

// Bounding boxes, minimum and maximum (StatsMode::MinMax) leave the average
// and standard deviation of the internal nodes and the root as the
// allocation had them (their flags say they are not computed); they are
// zeroed, so that the file is a function of the scene. (StatsMode::All
// computes them, but its standard deviations of 1.0s come out as 1e-16
// noise that depends on the order of a parallel reduction.)
void zeroUncomputedStats(nanovdb::NanoGrid<float>& grid) {
  auto& tree = grid.tree();
  auto* root = tree.root().data();
  root->setAvg(0.0f);
  root->setDev(0.0f);
  auto* upper = tree.getFirstUpper();
  for (uint32_t i = 0; i < tree.nodeCount(2); ++i) {
    upper[i].data()->setAvg(0.0f);
    upper[i].data()->setDev(0.0f);
  }
  auto* lower = tree.getFirstLower();
  for (uint32_t i = 0; i < tree.nodeCount(1); ++i) {
    lower[i].data()->setAvg(0.0f);
    lower[i].data()->setDev(0.0f);
  }
}

// The NanoVDB grid of the export's OpenVDB grid (taken over and freed as soon
// as it is converted), with its stats and full checksum.
// openToNanoVDB(), then the OpenVDB grid freed whether it succeeded or threw,
// without the allocations of OpenVDB's own destructor (releaseNodes()).
template <typename GridT>
Handle toNanoVdb(typename GridT::Ptr grid, nanovdb::StatsMode stats,
                 nanovdb::ChecksumMode checksum) {
  Handle handle;
  try {
    handle = nanovdb::openToNanoVDB(*grid, stats, checksum);
  } catch (...) {
    detail::releaseNodes(*grid);
    throw;
  }
  detail::releaseNodes(*grid);
  return handle;
}

Handle convertMask(openvdb::MaskGrid::Ptr grid) {
  return toNanoVdb<openvdb::MaskGrid>(std::move(grid), nanovdb::StatsMode::BBox,
                                      nanovdb::ChecksumMode::Full);
}

Handle convertFloat(openvdb::FloatGrid::Ptr grid) {
  Handle handle = toNanoVdb<openvdb::FloatGrid>(std::move(grid), nanovdb::StatsMode::MinMax,
                                                nanovdb::ChecksumMode::Disable);
  nanovdb::NanoGrid<float>* nano = handle.grid<float>();
  if (nano == nullptr) throw std::runtime_error("openToNanoVDB did not make a float grid");
  zeroUncomputedStats(*nano);
  nanovdb::updateChecksum(*nano, nanovdb::ChecksumMode::Full);
  return handle;
}

}  // namespace

const char* nanoVdbGridTypeName(NanoVdbGridType type) {
  return type == NanoVdbGridType::kMask ? "mask" : "float";
}

Result<NanoVdbGridType> parseNanoVdbGridType(const std::string& name) {
  if (name == "float") return NanoVdbGridType::kFloat;
  if (name == "mask") return NanoVdbGridType::kMask;
  return invalidArgument("unknown NanoVDB grid type '" + name + "' (float, mask)");
}

bool isNanoVdbPath(const std::string& path) { return hasExtension(path, ".nvdb"); }

double nanoVdbExportBytes(const Dag& dag, NanoVdbGridType type, int lod) {
  if (dag.empty() || lod < 0 || lod > dag.levels) return 0;
  return exportBytesOf(type, detail::occurrencesPerHeight(dag), lod);
}

double nanoVdbGridBytes(const Dag& dag, NanoVdbGridType type, int lod) {
  if (dag.empty() || lod < 0 || lod > dag.levels) return 0;
  return nanoBytesOf(type, detail::vdbTreeNodes(detail::occurrencesPerHeight(dag), lod));
}

Status writeNanoVdb(const std::string& path, const Dag& dag, const NanoVdbExportOptions& options) {
  if (path.empty()) return ioError("cannot write a file with an empty path");
  if (options.type != NanoVdbGridType::kFloat && options.type != NanoVdbGridType::kMask) {
    return invalidArgument(path + ": unknown NanoVDB grid type");
  }
  // Both grids are held at once: refuse up front what cannot fit.
  if (Status s = checkMemory(dag, options); !s.isOk()) return withPath(path, s);
  // The grid the .vdb export makes, as a FloatGrid (active voxels 1, the
  // background 0) or a MaskGrid, converted and then freed.
  VdbExportOptions v;
  v.type = VdbGridType::kMask;
  v.gridName = options.gridName;
  v.lod = options.lod;
  v.metadata = options.metadata;
  v.memoryLimit = options.memoryLimit;
  v.progress = options.progress;
  openvdb::FloatGrid::Ptr floats;
  openvdb::MaskGrid::Ptr mask;
  if (options.type == NanoVdbGridType::kFloat) {
    Result<openvdb::FloatGrid::Ptr> grid = detail::exportFloatGrid(dag, v);
    if (!grid.isOk()) return withPath(path, grid.status());
    floats = std::move(grid).value();
  } else {
    Result<openvdb::GridBase::Ptr> grid = exportGrid(dag, v);
    if (!grid.isOk()) return withPath(path, grid.status());
    mask = openvdb::gridPtrCast<openvdb::MaskGrid>(std::move(grid).value());
  }
  if (!floats && !mask) return internalError(path + ": the OpenVDB export made no grid");
  if (options.progress && !options.progress(Progress{"convert", 0, 0, 0}))
    return cancelled(path + ": the NanoVDB export was cancelled");

  Handle handle;
  try {
    handle = floats ? convertFloat(std::move(floats)) : convertMask(std::move(mask));
  } catch (const std::bad_alloc&) {
    return withPath(path, outOfMemory("converting the grid to NanoVDB"));
  } catch (const std::exception& e) {
    // NanoVDB's HostBuffer says "Pool::Pool malloc failed" when its buffer
    // cannot be allocated.
    if (detail::isThreadStartFailure(e) ||
        std::string(e.what()).find("malloc failed") != std::string::npos) {
      return withPath(path,
                      outOfMemory("converting the grid to NanoVDB (" + detail::shortWhat(e) + ")"));
    }
    return internalError(path + ": converting the grid to NanoVDB failed: " + detail::shortWhat(e));
  }
  if (options.progress && !options.progress(Progress{"write", 0, 0, 0}))
    return cancelled(path + ": the NanoVDB export was cancelled");

  return detail::replaceFileAtomically(path, [&](int fd, const std::string&) -> Status {
    detail::FdWriteBuffer buffer(fd, path);
    uint64_t expected = 0;
    try {
      nanovdb::io::Segment segment;
      segment.add(handle);
      expected = segment.memUsage() + handle.size();
      std::ostream os(&buffer);
      nanovdb::io::writeGrid(os, handle, nanovdb::io::Codec::NONE);
    } catch (const std::exception& e) {
      return detail::writerThrew(path, "the NanoVDB file", buffer, e);
    }
    LSVDAG_RETURN_IF_ERROR(buffer.finish());
    // Every write succeeded; the file must also have the size NanoVDB meant.
    struct stat st;
    if (::fstat(fd, &st) != 0) {
      return ioError(path + ": cannot check the written file: " + detail::systemErrorText(errno));
    }
    if (uint64_t(st.st_size) != expected) {
      return ioError(path + ": the written file is incomplete: " + std::to_string(st.st_size) +
                     " of " + std::to_string(expected) + " bytes");
    }
    return Status::ok();
  });
}

}  // namespace lsvdag::io
