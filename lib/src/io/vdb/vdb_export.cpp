// OpenVDB export (lsvdag/io/vdb_io.h, lsvdag/io/vdb_grid.h): a Dag becomes a
// MaskGrid or BoolGrid whose leaves are built from the Dag's height-3 nodes,
// each distinct node's mask converted once (mask_blocks.h).
#include <openvdb/io/Archive.h>
#include <openvdb/openvdb.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <new>
#include <ostream>
#include <streambuf>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/file_io.h"
#include "core/memory.h"
#include "io/vdb/export_grid.h"
#include "io/vdb/export_size.h"
#include "io/vdb/fd_write_buffer.h"
#include "io/vdb/mask_blocks.h"
#include "io/vdb/preparse.h"
#include "io/vdb/vdb_util.h"
#include "lsvdag/io/vdb_grid.h"
#include "lsvdag/io/vdb_io.h"
#include "lsvdag/version.h"

namespace lsvdag::detail {

// Occurrences in the expanded scene of the nodes of each height h in
// [3, levels] (index h), counted top-down over the Dag's pointers. The sums
// of detail::effectiveRefCounts() per height, without its table of a count
// per node (two heights at a time here: the export runs near the limit).
std::vector<double> occurrencesPerHeight(const Dag& dag) {
  std::vector<double> perHeight(static_cast<size_t>(dag.levels) + 1, 0.0);
  if (dag.empty() || dag.levels < 3) return perHeight;
  std::vector<double> occ(dag.level(dag.levels).nodeCount(), 0.0);
  if (!occ.empty()) occ[0] = 1.0;
  perHeight[static_cast<size_t>(dag.levels)] = 1.0;
  for (int h = dag.levels; h > 3; --h) {
    const InteriorLevel& lv = dag.level(h);
    std::vector<double> next(dag.level(h - 1).nodeCount(), 0.0);
    double sum = 0;
    for (uint32_t n = 0; n < lv.nodeCount(); ++n) {
      const int children = __builtin_popcount(lv.masks[n]);
      for (int c = 0; c < children; ++c)
        next[lv.children[lv.firstChild[n] + uint32_t(c)]] += occ[n];
      sum += occ[n] * children;
    }
    perHeight[static_cast<size_t>(h - 1)] = sum;
    occ = std::move(next);
  }
  return perHeight;
}

VdbTreeNodes vdbTreeNodes(const std::vector<double>& occurrences, int lod) {
  const int levels = static_cast<int>(occurrences.size()) - 1;
  // Nodes of height h of the scene at this level of detail (at least one).
  auto at = [&](int h) {
    const int k = h + lod;
    return k > levels ? 1.0 : std::max(1.0, occurrences[static_cast<size_t>(k)]);
  };
  VdbTreeNodes n;
  if (levels - lod < 0) return n;
  n.leaves = at(3);
  n.lower = at(7);
  n.upper = at(12);
  return n;
}

namespace {

template <typename GridT>
double treeBytes(const VdbTreeNodes& n) {
  using TreeT = typename GridT::TreeType;
  using Internal5 = typename TreeT::RootNodeType::ChildNodeType;  // 4096^3 voxels
  using Internal4 = typename Internal5::ChildNodeType;            // 128^3
  using LeafT = typename TreeT::LeafNodeType;                     // 8^3
  using ValueT = typename GridT::ValueType;
  constexpr double kAllocation = 16;  // the allocator's bookkeeping per allocation
  // A leaf of bools or of the mask holds its bits; others allocate their values.
  constexpr bool kBits = std::is_same_v<ValueT, bool> || std::is_same_v<ValueT, openvdb::ValueMask>;
  const double leaf = sizeof(LeafT) + kAllocation +
                      (kBits ? 0.0 : double(LeafT::SIZE * sizeof(ValueT)) + kAllocation);
  return n.leaves * leaf + n.lower * (sizeof(Internal4) + kAllocation) +
         n.upper * (sizeof(Internal5) + kAllocation);
}

}  // namespace

double vdbTreeBytes(VdbTreeKind kind, const VdbTreeNodes& n) {
  switch (kind) {
    case VdbTreeKind::kBool:
      return treeBytes<openvdb::BoolGrid>(n);
    case VdbTreeKind::kFloat:
      return treeBytes<openvdb::FloatGrid>(n);
    case VdbTreeKind::kMask:
      break;
  }
  return treeBytes<openvdb::MaskGrid>(n);
}

std::string approxSizeText(double bytes) {
  char text[64];
  if (bytes < double(1 << 30)) {
    std::snprintf(text, sizeof(text), "%.0f MiB", bytes / double(1 << 20));
  } else {
    std::snprintf(text, sizeof(text), bytes < 1e3 * (1 << 30) ? "%.1f GiB" : "%.3g GiB",
                  bytes / double(1 << 30));
  }
  return text;
}

}  // namespace lsvdag::detail

namespace lsvdag::io {
namespace {

using detail::BlockWords;
using detail::bricksToVdb;
using detail::fitsInt32;
using openvdb::Coord;

// Parses exactly three whitespace-separated numbers.
bool parseTriple(const std::string& text, double out[3]) {
  const char* p = text.c_str();
  for (int i = 0; i < 3; ++i) {
    char* end = nullptr;
    errno = 0;
    out[i] = std::strtod(p, &end);
    if (end == p || errno == ERANGE || !std::isfinite(out[i])) return false;
    p = end;
  }
  while (*p != '\0' && std::isspace(static_cast<unsigned char>(*p))) ++p;
  return *p == '\0';
}

bool parseNumber(const std::string& text, double& out) {
  const char* p = text.c_str();
  char* end = nullptr;
  errno = 0;
  out = std::strtod(p, &end);
  if (end == p || errno == ERANGE || !std::isfinite(out)) return false;
  while (*end != '\0' && std::isspace(static_cast<unsigned char>(*end))) ++end;
  return *end == '\0';
}

struct ExportPlacement {
  int64_t indexOrigin[3] = {0, 0, 0};
  double translation[3] = {0, 0, 0};
};

// The index origin and translation that put `t`'s voxels where they belong,
// from the import's metadata when it is present and consistent.
ExportPlacement exportPlacement(const GridTransform& t, const Metadata& meta, bool useMeta) {
  ExportPlacement p;
  for (int a = 0; a < 3; ++a) p.translation[a] = t.origin[a] + 0.5 * t.voxelSize;
  if (!useMeta) return p;
  const auto o = meta.find(kVdbMetaIndexOrigin);
  const auto tr = meta.find(kVdbMetaTranslation);
  if (o == meta.end() || tr == meta.end()) return p;
  double origin[3], translation[3];
  if (!parseTriple(o->second, origin) || !parseTriple(tr->second, translation)) return p;
  for (int a = 0; a < 3; ++a) {
    if (origin[a] != std::floor(origin[a]) || !fitsInt32(static_cast<int64_t>(origin[a]))) {
      return p;
    }
    const double expected = translation[a] + t.voxelSize * (origin[a] - 0.5);
    const double scale =
        std::fabs(translation[a]) + t.voxelSize * (std::fabs(origin[a]) + 1.0) + 1.0;
    if (!(std::fabs(expected - t.origin[a]) <= 1e-9 * scale)) return p;
  }
  for (int a = 0; a < 3; ++a) {
    p.indexOrigin[a] = static_cast<int64_t>(origin[a]);
    p.translation[a] = translation[a];
  }
  return p;
}

detail::VdbTreeKind kindOf(VdbGridType type) {
  return type == VdbGridType::kBool ? detail::VdbTreeKind::kBool : detail::VdbTreeKind::kMask;
}

double gridBytesOf(detail::VdbTreeKind kind, const std::vector<double>& occurrences, int lod) {
  const int levels = static_cast<int>(occurrences.size()) - 1;
  if (levels - lod < 0) return 0;
  return detail::vdbTreeBytes(kind, detail::vdbTreeNodes(occurrences, lod));
}

template <typename GridT>
typename GridT::Ptr buildGrid(const Dag& dag, const int64_t indexOrigin[3], uint64_t total,
                              const ProgressCallback& progress, bool* cancelled) {
  using TreeT = typename GridT::TreeType;
  using LeafT = typename TreeT::LeafNodeType;
  using MaskT = typename LeafT::NodeMaskType;
  typename GridT::Ptr grid = GridT::create();
  if (dag.empty()) return grid;
  openvdb::tree::ValueAccessor<TreeT, false> acc(grid->tree());

  // Each distinct height-3 node's mask, computed on first use.
  const InteriorLevel& h3 = dag.level(3);
  std::vector<uint32_t> slot(h3.nodeCount(), UINT32_MAX);
  std::vector<MaskT> masks;
  auto maskOf = [&](uint32_t node) -> const MaskT& {
    if (slot[node] == UINT32_MAX) {
      BlockWords bricks{};
      const uint8_t m = h3.masks[node];
      uint32_t k = h3.firstChild[node];
      for (int o = 0; o < 8; ++o) {
        if (m >> o & 1) bricks[static_cast<size_t>(o)] = dag.leaves[h3.children[k++]];
      }
      const BlockWords w = bricksToVdb(bricks);
      MaskT mask;
      for (size_t i = 0; i < 8; ++i)
        mask.template getWord<uint64_t>(static_cast<openvdb::Index>(i)) = w[i];
      slot[node] = static_cast<uint32_t>(masks.size());
      masks.push_back(mask);
    }
    return masks[slot[node]];
  };

  // Depth-first over the Dag down to height 3, never below. When memory runs
  // out, the nodes made so far are freed without allocating (see
  // releaseNodes()) before the exception goes on.
  uint64_t done = 0;
  try {
    forEachNodeAt(dag, 3, [&](uint32_t node, uint32_t x, uint32_t y, uint32_t z) {
      if (*cancelled) return;  // the walk cannot stop; what is left is skipped
      if (progress && ++done % 4096 == 0 && !progress(Progress{"export", done, total, 0})) {
        *cancelled = true;
        return;
      }
      const Coord origin(static_cast<int32_t>(indexOrigin[0] + x),
                         static_cast<int32_t>(indexOrigin[1] + y),
                         static_cast<int32_t>(indexOrigin[2] + z));
      auto leaf = std::make_unique<LeafT>(origin);
      const MaskT& mask = maskOf(node);
      leaf->setValueMask(mask);
      if constexpr (std::is_same_v<typename GridT::ValueType, bool>) {
        leaf->buffer() = typename LeafT::Buffer(mask);
      } else if constexpr (std::is_same_v<typename GridT::ValueType, float>) {
        float* values = leaf->buffer().data();  // 0 (the background) where inactive
        for (auto on = mask.beginOn(); on; ++on) values[on.pos()] = 1.0f;
      }
      acc.addLeaf(leaf.release());
    });
  } catch (...) {
    acc.clear();
    detail::releaseNodes(*grid);
    throw;
  }
  return grid;
}

// exportGrid() for a grid of `kind` (options.type is not read).
Result<openvdb::GridBase::Ptr> exportGridOf(const Dag& dag, const VdbExportOptions& options,
                                            detail::VdbTreeKind kind) {
  openvdb::initialize();
  if (Status s = checkStructure(dag); !s.isOk()) {
    return invalidArgument("cannot export a malformed scene: " + s.message());
  }
  const GridTransform& t = dag.transform;
  if (!(std::isfinite(t.voxelSize) && t.voxelSize > 0) || !std::isfinite(t.origin[0]) ||
      !std::isfinite(t.origin[1]) || !std::isfinite(t.origin[2])) {
    return invalidArgument(
        "cannot export: the scene's transform is not finite with a positive "
        "voxel size");
  }
  if (options.lod < 0 || (!dag.empty() && options.lod > dag.levels)) {
    return invalidArgument("level of detail " + std::to_string(options.lod) + " outside [0, " +
                           std::to_string(dag.levels) + "]");
  }
  Dag coarse;
  const Dag* src = &dag;
  GridTransform transform = t;
  if (options.lod > 0) {
    if (dag.empty()) {
      transform.voxelSize = std::ldexp(t.voxelSize, options.lod);
    } else {
      LSVDAG_ASSIGN_OR_RETURN(coarse, coarsen(dag, options.lod));
      src = &coarse;
      transform = coarse.transform;
    }
  }
  const ExportPlacement place = exportPlacement(transform, options.metadata, options.lod == 0);
  const int64_t side = src->empty() ? 0 : int64_t{1} << src->levels;
  for (int a = 0; a < 3; ++a) {
    if (!fitsInt32(place.indexOrigin[a]) || !fitsInt32(place.indexOrigin[a] + side)) {
      return outOfRange("cannot export: index coordinates from " +
                        std::to_string(place.indexOrigin[a]) + " over " + std::to_string(side) +
                        " voxels leave OpenVDB's 32-bit index space");
    }
  }

  // OpenVDB holds the whole grid: refuse up front what cannot fit.
  const uint64_t limit =
      options.memoryLimit != 0 ? options.memoryLimit : detail::halfPhysicalMemory();
  // Counted once: the estimate, the levels of detail that would fit, the
  // leaves of the message and of the progress all come from it.
  const std::vector<double> occurrences = detail::occurrencesPerHeight(dag);
  const double leaves =
      occurrences.empty() ? 0.0
                          : occurrences[static_cast<size_t>(std::min(dag.levels, 3 + options.lod))];
  const double need = dag.empty() ? 0.0 : gridBytesOf(kind, occurrences, options.lod);
  if (limit != 0 && need > double(limit)) {
    int fits = -1;
    for (int lod = options.lod + 1; lod <= dag.levels && fits < 0; ++lod) {
      if (gridBytesOf(kind, occurrences, lod) <= double(limit)) fits = lod;
    }
    char count[32];
    std::snprintf(count, sizeof(count), "%.4g", leaves);
    return outOfRange(
        "cannot export: the OpenVDB grid would take about " + detail::approxSizeText(need) + " (" +
        count + " leaves of 8^3 voxels), more than the memory limit leaves for it, " +
        detail::approxSizeText(double(limit)) +
        (fits >= 0 ? "; a coarser level of detail fits (--lod " + std::to_string(fits) + ")"
                   : std::string()));
  }
  openvdb::GridBase::Ptr grid;
  bool cancelled = false;
  try {
    if (kind == detail::VdbTreeKind::kBool) {
      grid = buildGrid<openvdb::BoolGrid>(*src, place.indexOrigin, uint64_t(leaves),
                                          options.progress, &cancelled);
    } else if (kind == detail::VdbTreeKind::kFloat) {
      grid = buildGrid<openvdb::FloatGrid>(*src, place.indexOrigin, uint64_t(leaves),
                                           options.progress, &cancelled);
    } else {
      grid = buildGrid<openvdb::MaskGrid>(*src, place.indexOrigin, uint64_t(leaves),
                                          options.progress, &cancelled);
    }
    if (cancelled) return lsvdag::cancelled("the OpenVDB export was cancelled");
    // Occupancy: 1 (true, active) inside, 0 (the background) outside, as a
    // fog volume's densities are.
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    openvdb::math::Transform::Ptr xf =
        openvdb::math::Transform::createLinearTransform(transform.voxelSize);
    xf->postTranslate(
        openvdb::Vec3d(place.translation[0], place.translation[1], place.translation[2]));
    grid->setTransform(xf);
    grid->setName(options.gridName);
    grid->setCreator(std::string("liblsvdag ") + libraryVersion());
    if (options.lod > 0) grid->insertMeta("lsvdag_lod", openvdb::Int32Metadata(options.lod));
    for (const auto& [key, value] : options.metadata) {
      double number = 0;
      if (key == kMetaError && parseNumber(value, number)) {
        grid->insertMeta("lsvdag_error", openvdb::FloatMetadata(static_cast<float>(number)));
      } else {
        grid->insertMeta("lsvdag_" + key, openvdb::StringMetadata(value));
      }
    }
  } catch (const std::bad_alloc&) {
    return outOfMemory("building the OpenVDB grid");
  } catch (const std::exception& e) {
    if (detail::isThreadStartFailure(e)) {
      return outOfMemory("building the OpenVDB grid (" + detail::shortWhat(e) + ")");
    }
    return internalError(std::string("building the OpenVDB grid failed: ") + detail::shortWhat(e));
  }
  return grid;
}

}  // namespace

Result<openvdb::GridBase::Ptr> exportGrid(const Dag& dag, const VdbExportOptions& options) {
  return exportGridOf(dag, options, kindOf(options.type));
}

// Writes a seekable OpenVDB file (with its table of grids, for delayed
// loading: what io::File writes) to a stream of ours.
class StreamArchive : public openvdb::io::Archive {
 public:
  void writeSeekable(std::ostream& os, const openvdb::GridCPtrVec& grids,
                     const openvdb::MetaMap& meta) const {
    Archive::write(os, grids, /*seekable=*/true, meta);
  }
};

// Why OpenVDB's writes to `fd` stopped, which it does not say: one more byte
// written at the end fails the same way (a full disk, a file-size limit, an
// I/O error) and is cut off again.
static std::string writeFailureReason(int fd) {
  struct stat st;
  if (::fstat(fd, &st) != 0) return "is the disk full?";
  const uint8_t zero = 0;
  if (::pwrite(fd, &zero, 1, st.st_size) == 1) {
    (void)::ftruncate(fd, st.st_size);
    return "is the disk full?";
  }
  return detail::systemErrorText(errno);
}

double vdbExportBytes(const Dag& dag, VdbGridType type, int lod) {
  if (dag.empty() || lod < 0 || lod > dag.levels) return 0;
  return gridBytesOf(kindOf(type), detail::occurrencesPerHeight(dag), lod);
}

Status writeVdb(const std::string& path, const Dag& dag, const VdbExportOptions& options) {
  if (path.empty()) return ioError("cannot write a file with an empty path");
  auto grid = exportGrid(dag, options);
  if (!grid.isOk()) return Status(grid.status().code(), path + ": " + grid.status().message());
  if (options.progress && !options.progress(Progress{"write", 0, 0, 0}))
    return cancelled(path + ": the OpenVDB export was cancelled");

  return detail::replaceFileAtomically(path, [&](int fd, const std::string& temp) -> Status {
    detail::FdWriteBuffer buffer(fd, path);
    try {
      openvdb::MetaMap fileMeta;
      fileMeta.insertMeta("creator",
                          openvdb::StringMetadata(std::string("liblsvdag ") + libraryVersion()));
      openvdb::GridCPtrVec grids{*grid};
      std::ostream os(&buffer);
      StreamArchive().writeSeekable(os, grids, fileMeta);
    } catch (const std::exception& e) {
      return detail::writerThrew(path, "the OpenVDB file", buffer, e);
    }
    LSVDAG_RETURN_IF_ERROR(buffer.finish());
    // Every write succeeded; the structural check still guards against an
    // OpenVDB that wrote less than it meant to.
    if (Status s = detail::checkVdbFile(temp); s.code() == StatusCode::kIoError) {
      return ioError(path + ": cannot check the written file: " + s.message());
    } else if (!s.isOk()) {
      return ioError(path + ": the written file is incomplete (" + writeFailureReason(fd) +
                     "): " + s.message());
    }
    return Status::ok();
  });
}

}  // namespace lsvdag::io

namespace lsvdag::detail {

Result<openvdb::FloatGrid::Ptr> exportFloatGrid(const Dag& dag,
                                                const io::VdbExportOptions& options) {
  LSVDAG_ASSIGN_OR_RETURN(openvdb::GridBase::Ptr grid,
                          io::exportGridOf(dag, options, VdbTreeKind::kFloat));
  return openvdb::gridPtrCast<openvdb::FloatGrid>(grid);
}

}  // namespace lsvdag::detail
