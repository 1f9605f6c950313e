// DagView: point, box and ray queries over a node cursor, dispatched once per
// query to the traversals of view/traversal.h: the svdag cursor over a file's
// node words (mapped or owned, view/file_nodes.h), or the Dag cursor over an
// owned Dag (fromDag).
#include "lsvdag/view.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <new>
#include <optional>
#include <type_traits>
#include <utility>

#include "core/file_io.h"
#include "core/parallel.h"
#include "dag/cursor.h"
#include "lsvdag/encoding.h"
#include "view/cast_options.h"
#include "view/file_nodes.h"
#include "view/traversal.h"

namespace lsvdag {

struct DagView::Impl {
  int levels = 0;
  int finestLod = 0;
  uint64_t voxels = 0;
  GridTransform transform;
  uint64_t nodeBytes = 0;
  bool mapped = false;     // the node words are in the file's mapping
  detail::FileNodes file;  // openFile(), fromEncoded()
  std::optional<Dag> dag;  // fromDag()

  int clampLod(int lod) const { return detail::servedLod(lod, finestLod, levels); }
  detail::SceneShape shape() const { return {levels, voxels}; }

  // Calls f(cursor) with the cursor the view serves from: once per query.
  template <class F>
  decltype(auto) withCursor(F&& f) const {
    if (dag) return f(detail::DagCursor(*dag));
    if (file.encoding != NodeEncoding::kSvdag) return f(file.compactCursor());
    return f(file.cursor());
  }

  void fromFile() {
    levels = file.levels;
    finestLod = file.finestLod;
    voxels = file.voxels;
    transform = file.transform;
    nodeBytes = file.wordCount * 4;
  }
};

DagView::DagView(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DagView::DagView(DagView&&) noexcept = default;
DagView& DagView::operator=(DagView&&) noexcept = default;
DagView::~DagView() = default;

Result<DagView> DagView::openFile(const std::string& path, const ViewOptions& options) {
  if (options.lod < 0 || options.lod > kMaxLevels) {
    return invalidArgument(path + ": level of detail " + std::to_string(options.lod) +
                           " outside [0, " + std::to_string(kMaxLevels) + "]");
  }
  uint64_t fileSize = 0;
  LSVDAG_ASSIGN_OR_RETURN(const int fd, detail::openRegularFile(path, &fileSize));
  auto impl = std::make_unique<Impl>();
  const size_t size = static_cast<size_t>(fileSize);
  if (size > 0) {
    void* p = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
    if (p == MAP_FAILED) {
      const int err = errno;
      ::close(fd);
      return ioError(path + ": cannot map: " + detail::systemErrorText(err));
    }
    // Traversals jump between heights and subtrees: read only the pages
    // touched, without the read-ahead meant for sequential access.
    ::madvise(p, size, MADV_RANDOM);
    impl->file.map = p;
    impl->file.mapSize = size;
  }
  ::close(fd);  // the mapping stays valid
  LSVDAG_RETURN_IF_ERROR(
      impl->file.init(static_cast<const uint8_t*>(impl->file.map), size, path, options.lod));
  impl->fromFile();
  impl->mapped = impl->file.rawNodes;
  return DagView(std::move(impl));
}

Result<DagView> DagView::fromEncoded(std::vector<uint8_t> bytes, const ViewOptions& options,
                                     const std::string& name) {
  auto impl = std::make_unique<Impl>();
  impl->file.file = std::move(bytes);
  LSVDAG_RETURN_IF_ERROR(
      impl->file.init(impl->file.file.data(), impl->file.file.size(), name, options.lod));
  impl->fromFile();
  return DagView(std::move(impl));
}

Result<DagView> DagView::fromDag(const Dag& dag) {
  if (dag.empty()) return invalidArgument("DagView::fromDag: the Dag is empty");
  if (Status st = checkStructure(dag); !st.isOk()) {
    return invalidArgument("DagView::fromDag: malformed Dag: " + st.message());
  }
  const GridTransform& t = dag.transform;
  if (!std::isfinite(t.origin[0]) || !std::isfinite(t.origin[1]) || !std::isfinite(t.origin[2]) ||
      !std::isfinite(t.voxelSize) || !(t.voxelSize > 0.0)) {
    return invalidArgument("DagView::fromDag: the grid transform is not finite and positive");
  }
  auto impl = std::make_unique<Impl>();
  // What a file of the Dag would hold: its canonical form.
  impl->dag = isCanonical(dag) ? dag : reduce(dag);
  impl->levels = dag.levels;
  impl->voxels = lsvdag::voxelCount(*impl->dag);
  impl->transform = dag.transform;
  impl->nodeBytes = svdagEncodingSize(*impl->dag).bytes();
  return DagView(std::move(impl));
}

int DagView::levels() const { return impl_->levels; }
int DagView::finestLod() const { return impl_->finestLod; }
uint64_t DagView::voxelCount() const { return impl_->voxels; }
const GridTransform& DagView::transform() const { return impl_->transform; }
uint64_t DagView::nodeBytes() const { return impl_->nodeBytes; }
bool DagView::mapped() const { return impl_->mapped; }

std::array<double, 3> DagView::voxelToWorld(const std::array<double, 3>& voxel) const {
  const GridTransform& t = impl_->transform;
  return {t.origin[0] + voxel[0] * t.voxelSize, t.origin[1] + voxel[1] * t.voxelSize,
          t.origin[2] + voxel[2] * t.voxelSize};
}

std::array<double, 3> DagView::worldToVoxel(const std::array<double, 3>& world) const {
  const GridTransform& t = impl_->transform;
  return {(world[0] - t.origin[0]) / t.voxelSize, (world[1] - t.origin[1]) / t.voxelSize,
          (world[2] - t.origin[2]) / t.voxelSize};
}

bool DagView::contains(uint32_t x, uint32_t y, uint32_t z, int lod) const {
  const Impl& v = *impl_;
  const int L = v.levels;
  if ((x >> L) != 0 || (y >> L) != 0 || (z >> L) != 0) return false;
  const int H = v.clampLod(lod);
  if (H >= L) return v.voxels > 0;
  return v.withCursor(
      [&](const auto& cursor) { return detail::containsCell(cursor, L, x, y, z, H); });
}

uint64_t DagView::countInBox(const std::array<uint32_t, 3>& lo, const std::array<uint32_t, 3>& hi,
                             int lod) const {
  const Impl& v = *impl_;
  return v.withCursor([&](const auto& cursor) {
    detail::BoxWalk walk(cursor, v.shape(), v.clampLod(lod), lo, hi, nullptr);
    walk.run();
    return walk.count();
  });
}

void DagView::forEachInBox(const std::array<uint32_t, 3>& lo, const std::array<uint32_t, 3>& hi,
                           const std::function<void(const std::array<uint32_t, 3>&)>& visit,
                           int lod) const {
  const Impl& v = *impl_;
  v.withCursor([&](const auto& cursor) {
    detail::BoxWalk walk(cursor, v.shape(), v.clampLod(lod), lo, hi, &visit);
    walk.run();
  });
}

VoxelBox DagView::occupiedBox(int lod) const {
  const Impl& v = *impl_;
  VoxelBox box;
  if (v.voxels == 0) return box;
  const int H = v.clampLod(lod);
  const uint32_t side = 1u << v.levels;
  if (H >= v.levels) {
    box.hi = {side, side, side};
    return box;
  }
  v.withCursor([&](const auto& cursor) {
    using Walk = detail::BoundsWalk<std::decay_t<decltype(cursor)>>;
    Walk walk(cursor, v.levels, H);
    const typename Walk::Box b = walk.run();
    if (b.lo[0] > b.hi[0]) return;  // a malformed file: no solid cell reached
    box.lo = b.lo;
    box.hi = b.hi;
  });
  return box;
}

uint64_t DagView::nodeAt(uint32_t x, uint32_t y, uint32_t z, int height) const {
  const Impl& v = *impl_;
  const int L = v.levels;
  if (v.voxels == 0 || height < detail::lowestNodeHeight(v.finestLod) || height > L) return kNoNode;
  if ((x >> L) != 0 || (y >> L) != 0 || (z >> L) != 0) return kNoNode;
  return v.withCursor(
      [&](const auto& cursor) { return detail::nodeAtHeight(cursor, L, x, y, z, height); });
}

Result<std::vector<NodeCount>> DagView::referenceCounts(int height) const {
  const Impl& v = *impl_;
  const int lowest = detail::lowestNodeHeight(v.finestLod);
  if (height < lowest || height > v.levels) {
    return invalidArgument("reference counts of height " + std::to_string(height) +
                           ": the view serves heights " + std::to_string(lowest) + " to " +
                           std::to_string(v.levels));
  }
  if (v.voxels == 0) return std::vector<NodeCount>{};
  try {
    return v.withCursor(
        [&](const auto& cursor) { return detail::referenceCountsAt(cursor, v.levels, height); });
  } catch (const std::bad_alloc&) {
    return outOfRange("reference counts of height " + std::to_string(height) + ": out of memory");
  }
}

RayHit DagView::castRay(const Ray& ray, int lod) const {
  const Impl& v = *impl_;
  return v.withCursor(
      [&](const auto& cursor) { return detail::castRay(cursor, v.shape(), ray, v.clampLod(lod)); });
}

Result<NodeSection> DagView::nodeSection() const {
  const Impl& v = *impl_;
  if (v.dag) {
    return invalidArgument(
        "DagView::nodeSection: a view of a Dag holds no encoded node words; encode the Dag "
        "(encodeFile) and open it with DagView::fromEncoded");
  }
  NodeSection s;
  s.encoding = v.file.encoding;
  s.levels = v.levels;
  s.finestLod = v.finestLod;
  s.voxels = v.voxels;
  s.bytes = v.file.nodes.words;
  s.size = v.file.wordCount * 4;
  s.rows = v.file.rows;
  s.cross = v.file.crossBytes;
  s.crossSize = v.file.crossSize;
  return s;
}

Ray shadowRay(const Ray& ray, const RayHit& hit, const std::array<double, 3>& toLight) {
  Ray s;
  // 2^(lod - 8) voxels off the face: exact in binary, the same on every device.
  const double offset = std::ldexp(1.0, hit.lod - 8);
  for (size_t a = 0; a < 3; ++a) {
    const double along = hit.t * ray.direction[a];
    s.origin[a] = ray.origin[a] + along;
    if (hit.normal[a] != 0) s.origin[a] += hit.normal[a] > 0 ? offset : -offset;
  }
  s.direction = toLight;
  s.tMin = 0.0;
  s.tMax = 1e300;
  return s;
}

void DagView::castRays(const Ray* rays, size_t count, RayHit* hits,
                       const RayCastOptions& options) const {
  const Impl& v = *impl_;
  const int H = v.clampLod(options.lod);
  // The node of options.nodeHeight holding a hit cell: from the cell's first voxel.
  const int g = options.nodeHeight;
  const bool nodes = detail::namesNodesOf(g, H, v.finestLod, v.levels);
  auto nodeOf = [&](const auto& cursor, const RayHit& hit) {
    return detail::nodeAtHeight(cursor, v.levels, hit.cell[0] << hit.lod, hit.cell[1] << hit.lod,
                                hit.cell[2] << hit.lod, g);
  };
  v.withCursor([&](const auto& cursor) {
    detail::parallelBlocks(
        count, 256, detail::resolveThreads(options.threads), [&](size_t b, size_t e) {
          for (size_t i = b; i < e; ++i) {
            RayHit& hit = hits[i];
            hit = detail::castRay(cursor, v.shape(), rays[i], H);
            if (!hit.hit) continue;
            if (nodes && g >= hit.lod) hit.node = nodeOf(cursor, hit);
            if (options.shadows && hit.normal != std::array<int, 3>{0, 0, 0}) {
              const RayHit shadow = detail::castRay(
                  cursor, v.shape(), shadowRay(rays[i], hit, options.toLight), hit.lod);
              if (shadow.corrupt) {
                hit = RayHit{};
                hit.corrupt = true;
                continue;
              }
              hit.shadowed = shadow.hit;
            }
          }
        });
  });
}

}  // namespace lsvdag
