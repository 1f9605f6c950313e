// OpenVDB import (lsvdag/io/vdb_io.h, lsvdag/io/vdb_grid.h): a grid of a .vdb
// file, or one in memory, checked and measured, becomes a voxel source
// (vdb_source.h) over the voxels the selection rules (selection.h) pick.
// Before OpenVDB reads a file, preparse.h checks its structure.
//
// OpenVDB headers are slow to compile: the OpenVDB templates of the library
// are instantiated here and in vdb_export.cpp only.
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/memory.h"
#include "core/text.h"
#include "io/vdb/mask_blocks.h"
#include "io/vdb/preparse.h"
#include "io/vdb/selection.h"
#include "io/vdb/trial_read.h"
#include "io/vdb/vdb_source.h"
#include "io/vdb/vdb_util.h"
#include "lsvdag/io/vdb_grid.h"
#include "lsvdag/io/vdb_io.h"

namespace lsvdag::io {

// The pre-parser's constants are OpenVDB's.
static_assert(detail::kVdbMagic == openvdb::OPENVDB_MAGIC);
static_assert(detail::kVdbFirstCheckedVersion ==
              openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION);
static_assert(detail::kVdbLastCheckedVersion == openvdb::OPENVDB_FILE_VERSION);

namespace {

using namespace lsvdag::detail;

std::string coordText(int64_t x, int64_t y, int64_t z) {
  return "(" + std::to_string(x) + ", " + std::to_string(y) + ", " + std::to_string(z) + ")";
}

struct Placement {
  double voxelSize = 1.0;
  double translation[3] = {0, 0, 0};
};

// Accepts linear transforms that are a positive uniform scale plus a translation.
Result<Placement> checkTransform(const openvdb::math::Transform& xf, const std::string& context) {
  if (!xf.isLinear()) {
    return invalidInput(context + ": the transform (" + xf.mapType() +
                        ") is not linear; only uniform-scale linear transforms are supported");
  }
  const openvdb::Mat4d m = xf.baseMap()->getAffineMap()->getMat4();
  Placement p;
  p.voxelSize = m(0, 0);
  const double s = p.voxelSize;
  bool ok = std::isfinite(s) && s > 0;
  const double tol = 1e-9 * std::fabs(s);
  for (int i = 0; i < 3 && ok; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double expected = i == j ? s : 0.0;
      if (!(std::fabs(m(i, j) - expected) <= tol)) ok = false;
    }
    p.translation[i] = m(3, i);
    if (!std::isfinite(p.translation[i])) ok = false;
  }
  if (!ok) {
    std::string rows;
    for (int i = 0; i < 3; ++i) {
      rows += i ? "; " : "";
      for (int j = 0; j < 3; ++j) rows += (j ? " " : "") + formatNumber(m(i, j));
    }
    return invalidInput(context +
                        ": the transform is not a uniform positive scale with a translation "
                        "(it rotates, shears, mirrors or scales axes differently: index-to-world "
                        "matrix [" +
                        rows + "]); only uniform-scale linear transforms are supported");
  }
  return p;
}

std::string gridTypeText(const openvdb::GridBase& grid) {
  return grid.type() + " (values " + grid.valueType() + ")";
}

template <typename GridT>
Result<VdbImport> importTyped(typename GridT::ConstPtr grid, const VdbImportOptions& options,
                              const std::string& context) {
  using Sel = Selection<GridT>;
  using TreeT = typename GridT::TreeType;
  using LeafT = typename TreeT::LeafNodeType;

  VdbImport result;
  result.gridName = grid->getName();
  result.gridClass = openvdb::GridBase::gridClassToString(grid->getGridClass());
  result.gridType = grid->type();

  if (options.minLevels < 0) {
    return invalidArgument(context + ": minimum levels " + std::to_string(options.minLevels) +
                           " is negative");
  }
  if (options.minLevels > kMaxLevels) {
    return outOfRange(context + ": minimum levels " + std::to_string(options.minLevels) +
                      " exceed the supported maximum of " + std::to_string(kMaxLevels));
  }
  if (options.threshold && !std::isfinite(*options.threshold)) {
    return invalidArgument(context + ": the threshold is not a finite number");
  }
  if (options.threshold && !Sel::kScalar) {
    return invalidArgument(context + ": a threshold needs a scalar (float or double) grid, not " +
                           gridTypeText(*grid));
  }
  SelectionMode mode = SelectionMode::kActive;
  switch (options.voxels) {
    case VdbVoxels::kAuto:
      if (!options.threshold && grid->getGridClass() == openvdb::GRID_LEVEL_SET && Sel::kScalar) {
        mode = SelectionMode::kSurface;
      } else if (options.threshold && grid->getGridClass() == openvdb::GRID_LEVEL_SET) {
        result.notes.push_back("grid " + detail::quoted(result.gridName) +
                               " is a level set, but a threshold was given: selecting its "
                               "active voxels above the threshold");
      }
      break;
    case VdbVoxels::kActive:
      mode = SelectionMode::kActive;
      break;
    case VdbVoxels::kSurface:
      mode = SelectionMode::kSurface;
      break;
    case VdbVoxels::kInterior:
      mode = SelectionMode::kInterior;
      break;
  }
  if (mode != SelectionMode::kActive && !Sel::kScalar) {
    return invalidArgument(
        context + ": " + (mode == SelectionMode::kSurface ? "surface" : "interior") +
        " voxels need a scalar (float or double) grid, not " + gridTypeText(*grid));
  }
  if (options.threshold && mode != SelectionMode::kActive) {
    return invalidArgument(context + ": a threshold applies to active voxels only");
  }
  result.voxels = mode == SelectionMode::kActive    ? VdbVoxels::kActive
                  : mode == SelectionMode::kSurface ? VdbVoxels::kSurface
                                                    : VdbVoxels::kInterior;
  const TreeT& tree = grid->tree();
  if constexpr (Sel::kScalar) {
    if (mode != SelectionMode::kActive && tree.background() < 0) {
      return invalidInput(context + ": the background value " +
                          formatNumber(static_cast<double>(tree.background())) +
                          " is negative, so the inside (value < 0) is unbounded");
    }
  }
  LSVDAG_ASSIGN_OR_RETURN(const Placement place, checkTransform(grid->transform(), context));

  // One pass over the leaves and tiles: which hold selected voxels, their
  // bounding box and count.
  Sel sel(tree, mode, options.threshold);
  typename Sel::Accessor acc(tree);
  std::vector<const LeafT*> leaves;
  std::vector<Tile> tiles;
  Box box;
  uint64_t count = 0;
  for (auto it = tree.cbeginLeaf(); it; ++it) {
    const LeafT& leaf = *it;
    const BlockWords w = sel.leafMask(leaf, acc);
    if (allZero(w)) continue;
    leaves.push_back(&leaf);
    count += blockPopcount(w);
    expandByBlock(box, leaf.origin(), w);
  }
  auto visitTile = [&](const CoordBBox& tileBox, const typename GridT::ValueType& value,
                       bool active) {
    if (!sel.tileSelected(value, active)) return;
    if (mode == SelectionMode::kSurface) {
      uint64_t n = 0;
      Box all;  // the whole tile is the region
      for (int a = 0; a < 3; ++a) {
        all.lo[a] = tileBox.min()[a];
        all.hi[a] = tileBox.max()[a];
      }
      forEachTileBlock(tileBox, all, true, [&](const Coord& o) {
        const BlockWords w = sel.tileSurfaceMask(o, tileBox, acc);
        n += blockPopcount(w);
        expandByBlock(box, o, w);
      });
      if (n == 0) return;
      count += n;
    } else {
      const int64_t a[3] = {tileBox.min().x(), tileBox.min().y(), tileBox.min().z()};
      const int64_t b[3] = {tileBox.max().x(), tileBox.max().y(), tileBox.max().z()};
      box.expand(a, b);
      const uint64_t d = static_cast<uint64_t>(tileBox.dim().x());
      count += d * d * d;
    }
    tiles.push_back({tileBox.min(), tileBox.dim().x()});
  };
  if (mode == SelectionMode::kActive) {
    auto it = tree.cbeginValueOn();
    it.setMaxDepth(it.getLeafDepth() - 1);
    for (; it; ++it) visitTile(it.getBoundingBox(), it.getValue(), true);
  } else {
    auto it = tree.cbeginValueAll();
    it.setMaxDepth(it.getLeafDepth() - 1);
    for (; it; ++it) visitTile(it.getBoundingBox(), it.getValue(), it.isValueOn());
  }
  if (box.empty()) {
    return invalidInput(context + ": no voxel is selected (" + vdbVoxelsName(result.voxels) +
                        " voxels" +
                        (options.threshold ? " above " + formatNumber(*options.threshold) : "") +
                        "): the scene would be empty");
  }

  // Placement: the index origin is the box's minimum rounded down to a multiple of 8.
  std::array<int32_t, 3> origin{};
  int64_t extent = 0;
  for (int a = 0; a < 3; ++a) {
    const int64_t o = box.lo[a] - ((box.lo[a] % 8) + 8) % 8;
    origin[static_cast<size_t>(a)] = static_cast<int32_t>(o);
    extent = std::max(extent, box.hi[a] - o + 1);
  }
  int levels = kMinLevels;
  while (levels <= kMaxLevels && (int64_t{1} << levels) < extent) ++levels;
  if (levels > kMaxLevels) {
    return outOfRange(context + ": the selected voxels span " + std::to_string(extent) +
                      " voxels along an axis (index box " +
                      coordText(box.lo[0], box.lo[1], box.lo[2]) + " -> " +
                      coordText(box.hi[0], box.hi[1], box.hi[2]) + "), more than the 2^" +
                      std::to_string(kMaxLevels) + " a scene supports");
  }
  levels = std::max(levels, options.minLevels);

  GridTransform transform;
  transform.voxelSize = place.voxelSize;
  for (int a = 0; a < 3; ++a) {
    transform.origin[a] =
        place.translation[a] +
        place.voxelSize * (static_cast<double>(origin[static_cast<size_t>(a)]) - 0.5);
  }

  result.indexOrigin = origin;
  result.voxelCount = count;
  result.metadata[kVdbMetaGrid] = result.gridName;
  result.metadata[kVdbMetaClass] = result.gridClass;
  result.metadata[kVdbMetaVoxels] = vdbVoxelsName(result.voxels);
  if (options.threshold) result.metadata[kVdbMetaThreshold] = formatNumber(*options.threshold);
  result.metadata[kVdbMetaIndexOrigin] =
      std::to_string(origin[0]) + " " + std::to_string(origin[1]) + " " + std::to_string(origin[2]);
  result.metadata[kVdbMetaTranslation] = formatNumber(place.translation[0]) + " " +
                                         formatNumber(place.translation[1]) + " " +
                                         formatNumber(place.translation[2]);
  result.source =
      std::make_unique<VdbSource<GridT>>(std::move(grid), mode, options.threshold, origin, levels,
                                         transform, std::move(leaves), std::move(tiles), context);
  return result;
}

Result<VdbImport> importAny(const openvdb::GridBase::ConstPtr& grid,
                            const VdbImportOptions& options, const std::string& context) {
  try {
    if (grid->isType<openvdb::FloatGrid>()) {
      return importTyped<openvdb::FloatGrid>(openvdb::gridConstPtrCast<openvdb::FloatGrid>(grid),
                                             options, context);
    }
    if (grid->isType<openvdb::DoubleGrid>()) {
      return importTyped<openvdb::DoubleGrid>(openvdb::gridConstPtrCast<openvdb::DoubleGrid>(grid),
                                              options, context);
    }
    if (grid->isType<openvdb::BoolGrid>()) {
      return importTyped<openvdb::BoolGrid>(openvdb::gridConstPtrCast<openvdb::BoolGrid>(grid),
                                            options, context);
    }
    if (grid->isType<openvdb::MaskGrid>()) {
      return importTyped<openvdb::MaskGrid>(openvdb::gridConstPtrCast<openvdb::MaskGrid>(grid),
                                            options, context);
    }
  } catch (const std::exception& e) {
    return invalidInput(context + ": reading the grid failed: " + shortWhat(e));
  }
  return invalidInput(context + ": grid type " + gridTypeText(*grid) +
                      " is not supported; supported are float, double, bool and mask grids "
                      "(Tree_float_5_4_3, Tree_double_5_4_3, Tree_bool_5_4_3, Tree_mask_5_4_3)");
}

// An opened file and its grids' names in file order.
struct OpenedFile {
  std::unique_ptr<openvdb::io::File> file;
  std::vector<std::string> names;
};

Result<OpenedFile> openFile(const std::string& path) {
  openvdb::initialize();
  // A missing or unreadable file, or a directory, is a kIoError from here.
  LSVDAG_RETURN_IF_ERROR(checkVdbFile(path));
  OpenedFile opened;
  try {
    opened.file = std::make_unique<openvdb::io::File>(path);
    // No private copy of the file: values are read from the mapped file as needed.
    opened.file->setCopyMaxBytes(0);
    opened.file->open(/*delayLoad=*/true);
    for (auto it = opened.file->beginName(); it != opened.file->endName(); ++it) {
      opened.names.push_back(it.gridName());
    }
  } catch (const std::exception& e) {
    return invalidInput(path + ": not a readable OpenVDB file: " + shortWhat(e));
  }
  return opened;
}

}  // namespace

const char* vdbVoxelsName(VdbVoxels voxels) {
  switch (voxels) {
    case VdbVoxels::kAuto:
      return "auto";
    case VdbVoxels::kActive:
      return "active";
    case VdbVoxels::kSurface:
      return "surface";
    case VdbVoxels::kInterior:
      return "interior";
  }
  return "unknown";
}

Result<VdbVoxels> parseVdbVoxels(const std::string& name) {
  for (VdbVoxels v :
       {VdbVoxels::kAuto, VdbVoxels::kActive, VdbVoxels::kSurface, VdbVoxels::kInterior}) {
    if (name == vdbVoxelsName(v)) return v;
  }
  return invalidArgument("unknown voxel selection " + detail::quoted(name) +
                         "; expected auto, active, surface or interior");
}

bool isVdbPath(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".vdb";
}

Result<std::vector<std::string>> listVdbGrids(const std::string& path) {
  LSVDAG_ASSIGN_OR_RETURN(OpenedFile opened, openFile(path));
  return opened.names;
}

Result<VdbImport> openVdb(const std::string& path, const VdbImportOptions& options) {
  LSVDAG_ASSIGN_OR_RETURN(OpenedFile opened, openFile(path));
  const std::vector<std::string>& names = opened.names;
  if (names.empty()) return invalidInput(path + ": the file holds no grids");
  std::string name;
  std::vector<std::string> notes;
  auto quotedList = [&]() {
    std::string list;
    for (size_t i = 0; i < names.size(); ++i) list += (i ? ", " : "") + detail::quoted(names[i]);
    return list;
  };
  if (options.grid.empty()) {
    name = names.front();
    if (names.size() > 1) {
      notes.push_back(path + " holds " + std::to_string(names.size()) + " grids (" + quotedList() +
                      "); using the first, " + detail::quoted(name));
    }
  } else {
    if (std::find(names.begin(), names.end(), options.grid) == names.end()) {
      return invalidArgument(path + ": no grid named " + detail::quoted(options.grid) +
                             "; the file holds " + quotedList());
    }
    name = options.grid;
  }
  const std::string context = path + ": grid " + detail::quoted(name);
  if (options.checkedRead) {
    detail::TrialReadLimits limits;
    uint64_t memory =
        options.readMemoryLimit != 0 ? options.readMemoryLimit : detail::halfPhysicalMemory();
    struct stat st;
    const double fileBytes = ::stat(path.c_str(), &st) == 0 ? double(st.st_size) : 0.0;
    // A grid takes a few times its file's bytes in memory; a damaged length
    // field asks for gigabytes at once.
    const uint64_t bound = std::max<uint64_t>(uint64_t{256} << 20, uint64_t(fileBytes) * 256);
    if (memory == 0 || memory > bound) memory = bound;
    limits.addressSpace = memory + (uint64_t{1} << 30);
    limits.seconds =
        options.readSeconds > 0 ? options.readSeconds : 60.0 + fileBytes / double(16 << 20);
    limits.progress = options.progress;
    LSVDAG_RETURN_IF_ERROR(detail::trialReadVdbGrid(path, name, limits));
  }
  openvdb::GridBase::Ptr grid;
  try {
    grid = opened.file->readGrid(name);
    opened.file->close();
  } catch (const std::exception& e) {
    return invalidInput(context + ": reading the grid failed: " + detail::shortWhat(e));
  }
  if (!grid) return invalidInput(context + ": reading the grid failed");
  LSVDAG_ASSIGN_OR_RETURN(VdbImport result, importAny(grid, options, context));
  result.notes.insert(result.notes.begin(), notes.begin(), notes.end());
  return result;
}

Result<VdbImport> importGrid(openvdb::GridBase::ConstPtr grid, const VdbImportOptions& options) {
  if (!grid) return invalidArgument("importGrid: the grid is null");
  openvdb::initialize();
  return importAny(grid, options, "grid " + detail::quoted(grid->getName()));
}

}  // namespace lsvdag::io
