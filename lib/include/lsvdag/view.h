// A read-only view of a scene for engines: point and box queries, levels of
// detail and ray casting, straight over the svdag node words of a .lsvdag
// file (memory-mapped, not copied) or over an in-memory Dag.
//
//   auto view = lsvdag::DagView::openFile("scene.lsvdag");   // maps, reads no nodes
//   if (!view) { ... view.status().message() ... }
//   bool solid = view->contains(x, y, z);
//   lsvdag::RayHit hit = view->castRay(ray);
//
// Every word the view follows is checked against the level table first, so a
// hostile file can give wrong answers but never an out-of-bounds read; use
// validateFile() (lsvdag-validate) to check a file completely.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "lsvdag/api.h"
#include "lsvdag/dag.h"
#include "lsvdag/encoding.h"
#include "lsvdag/status.h"

namespace lsvdag {

/// A ray in voxel coordinates: the points origin + t * direction, t in
/// [tMin, tMax]. Voxel (i, j, k) is the unit cube [i, i+1) x [j, j+1) x
/// [k, k+1); the scene is [0, 2^levels)^3. The direction need not be unit
/// length but must not be zero.
///
/// A ray may also carry a cone, for a level of detail per ray (the footprint
/// of a pixel grows with distance): the walk takes a cube of side s voxels
/// that the ray enters at t (t >= tMin) as a solid cell, and does not descend
/// into it, when s <= coneWidth + coneSpread * t; never finer than the cast's
/// lod. RayHit::lod says where it stopped. Both 0 (the default): the cast's
/// lod everywhere. For a pinhole camera coneSpread is the pixel's angle times
/// |direction| and coneWidth 0; for parallel rays coneWidth is the pixel's
/// width in voxels.
///
/// The layout (ten doubles, 80 bytes) is the one the GPU traversal reads
/// (docs/gpu.md): arrays of Ray can be uploaded as they are.
struct Ray {
  std::array<double, 3> origin{0, 0, 0};
  std::array<double, 3> direction{0, 0, 1};
  double tMin = 0.0;
  double tMax = 1e300;
  double coneWidth = 0.0;
  double coneSpread = 0.0;
};

/// No node: what RayHit::node and DagView::nodeAt() say when there is none.
constexpr uint64_t kNoNode = UINT64_MAX;

/// The first solid cell a ray meets.
struct RayHit {
  bool hit = false;
  /// Ray parameter where the ray enters the cell (tMin when it starts inside).
  double t = 0.0;
  /// The level of detail of the cell: the cast's, or a coarser one where the
  /// ray's cone (Ray::coneWidth, Ray::coneSpread) stopped the walk.
  int lod = 0;
  /// The cell, in cells of its level of detail `lod` (voxels at lod 0): the
  /// cell covers voxels [cell * 2^lod, (cell + 1) * 2^lod) on each axis.
  std::array<uint32_t, 3> cell{0, 0, 0};
  /// Outward normal of the face the ray entered through: one axis, +1 or -1;
  /// all zero when the ray starts inside the cell.
  std::array<int, 3> normal{0, 0, 0};
  /// With RayCastOptions::nodeHeight = g (g >= the cast's lod): the stored
  /// node of height g whose cube holds the hit cell, as DagView::nodeAt()
  /// names it; kNoNode without a hit, without the option or for a g the view
  /// does not serve.
  uint64_t node = kNoNode;
  /// With RayCastOptions::shadows: the shadow ray of this hit (shadowRay())
  /// met a solid cell, so the hit point does not see the light. False
  /// without a hit, without the option, or for a hit without a normal.
  bool shadowed = false;
  /// The ray met a node that no valid file holds (an interior node without
  /// children, a leaf without voxels, a reference out of range) and stopped
  /// there: `hit` is false and the scene's node data is damaged
  /// (validateFile() says where). Never set for a view of a valid file or a
  /// well-formed Dag.
  bool corrupt = false;
};

/// A stored node of one height and its effective reference count: the
/// number of times its subtree occurs in the expanded scene (ERC(root) = 1;
/// each reference from a parent p adds ERC(p), once per octant in which p
/// references the node).
struct NodeCount {
  uint64_t node = 0;
  uint64_t count = 0;
};

/// The smallest box of voxels [lo, hi) (hi exclusive) holding every solid
/// cell of a level of detail, in voxel coordinates; lo = hi = (0, 0, 0) for
/// an empty scene.
struct VoxelBox {
  std::array<uint32_t, 3> lo{0, 0, 0};
  std::array<uint32_t, 3> hi{0, 0, 0};
};

/// Options of DagView::openFile().
struct ViewOptions {
  /// The finest level of detail the view will serve (see DagView), in
  /// [0, levels]: with lod > 0 only the NODE words of heights levels down to
  /// max(lod + 1, 2) are mapped and read (a prefix of the section, whatever
  /// the file's size), and queries asking for a finer level are answered at
  /// this one.
  int lod = 0;
};

/// Options of DagView::castRays().
struct RayCastOptions {
  /// The level of detail, as castRay()'s `lod`.
  int lod = 0;
  /// Threads to cast on; 0 (or less): all cores.
  int threads = 0;
  /// Height g of the node each hit names in RayHit::node (see there); -1
  /// (or any value below lod): none. Costs one descent from the root per hit
  /// (none for a hit whose cell is coarser than height g: a cone stopped it).
  int nodeHeight = -1;
  /// Casts one shadow ray per hit, shadowRay(ray, hit, toLight), at the hit's
  /// lod, and sets RayHit::shadowed when it meets a solid cell.
  bool shadows = false;
  /// The direction towards the light (a directional light), in voxel
  /// coordinates (the same as in world coordinates: the grid transform is a
  /// scale and a shift); need not be unit length, must not be zero.
  std::array<double, 3> toLight{0, 1, 0};
};

/// The shadow ray of `hit` (a hit of `ray` with a non-zero normal): from the
/// hit point p = origin + t * direction, moved off the entered face by
/// 2^(lod - 8) voxels along the normal (outside the hit cell, in the empty
/// cell the ray came through), towards `toLight`, t in [0, 1e300], no cone.
/// The GPU traversal computes the same ray with the same operations.
LSVDAG_API Ray shadowRay(const Ray& ray, const RayHit& hit, const std::array<double, 3>& toLight);

/// The node words a view of a file serves from, as an engine uploads them
/// to a GPU unchanged (docs/gpu.md): the NODE section (the svdag encoding)
/// or the XNOD section (the compact ones) from its first byte, with the rows
/// of its level table (LVLS or XLVL) for the heights served, and for the
/// cross-level encodings the XCRL section. Valid while the view lives.
struct NodeSection {
  NodeEncoding encoding = NodeEncoding::kSvdag;
  int levels = 0;
  /// The finest lod the view serves: heights below max(finestLod + 1, 2)
  /// are not in `bytes`.
  int finestLod = 0;
  uint64_t voxels = 0;
  /// The section's bytes (mapped, decoded from zstd or owned), `size` of them:
  /// the heights levels down to max(finestLod + 1, 2).
  const uint8_t* bytes = nullptr;
  uint64_t size = 0;
  /// Rows of the heights served, top-down (rows[0] is the root's); word
  /// offsets and counts in 32-bit words from the start of `bytes`.
  std::vector<LevelInfo> rows;
  /// The XCRL section (kCompactCross, kSymmetricCross), else null and 0.
  const uint8_t* cross = nullptr;
  uint64_t crossSize = 0;
};

/// A read-only scene. Levels of detail: at lod H (0 <= H <= levels) the
/// scene is made of cells of 2^H voxels per side, and a cell is solid when
/// any voxel inside it is set (the max-pooled scene; lod 0 is the voxels
/// themselves). Coordinates of queries are voxel coordinates at every lod.
/// Thread-safe for concurrent queries. Movable, not copyable.
class LSVDAG_API DagView {
 public:
  /// Maps the .lsvdag file at `path` and checks its header, table of
  /// contents, GRID and LVLS (with their checksums) without reading the
  /// NODE section. A zstd-compressed NODE section cannot be mapped: it is
  /// decoded into memory instead (the words of the heights needed only).
  /// Fails with kIoError (unreadable), kUnsupportedFormat or kCorruptFile as
  /// readFileInfo() does, and kInvalidArgument for options out of range.
  /// The file must not be truncated while it is mapped (as for any mapping).
  static Result<DagView> openFile(const std::string& path, const ViewOptions& options = {});

  /// A view of `dag`: the view owns a copy of it (reduced to canonical form
  /// when it is not, as a file would hold it) and traverses it in memory,
  /// without encoding it; nodeBytes() is its svdag size. Fails with
  /// kInvalidArgument for an empty or malformed Dag (see checkStructure()) or
  /// a grid transform that is not finite with a positive voxel size.
  static Result<DagView> fromDag(const Dag& dag);

  /// A view of a complete encoded .lsvdag file held in memory (owned by the
  /// view), checked as openFile() checks a file; `name` is used in messages.
  static Result<DagView> fromEncoded(std::vector<uint8_t> bytes, const ViewOptions& options = {},
                                     const std::string& name = "<memory>");

  /// A moved-from view may only be assigned to or destroyed.
  DagView(DagView&&) noexcept;
  DagView& operator=(DagView&&) noexcept;
  ~DagView();

  int levels() const;
  /// The finest level of detail this view serves (ViewOptions::lod).
  int finestLod() const;
  /// Voxel count stated by the file (or of the Dag).
  uint64_t voxelCount() const;
  const GridTransform& transform() const;
  /// World position of a point in voxel coordinates, and back.
  std::array<double, 3> voxelToWorld(const std::array<double, 3>& voxel) const;
  std::array<double, 3> worldToVoxel(const std::array<double, 3>& world) const;
  /// Bytes of node words the view serves from (mapped or owned); for a view
  /// of a Dag, the bytes of its svdag encoding.
  uint64_t nodeBytes() const;
  /// Whether the node words are mapped from the file rather than copied.
  bool mapped() const;
  /// The node section the view serves from (see NodeSection). Fails with
  /// kInvalidArgument for a view of a Dag (fromDag()), which holds no
  /// encoded words: encode it (encodeFile()) and use fromEncoded().
  Result<NodeSection> nodeSection() const;

  /// Whether the cell at `lod` holding voxel (x, y, z) is solid; false
  /// outside the scene. In every query a lod below finestLod() counts as
  /// finestLod() and one above levels() as levels().
  bool contains(uint32_t x, uint32_t y, uint32_t z, int lod = 0) const;

  /// Solid cells at `lod` inside the voxel box [lo, hi) (hi exclusive; a
  /// cell counts when any of its voxels is in the box), counted without
  /// expanding whole subtrees that lie inside the box.
  uint64_t countInBox(const std::array<uint32_t, 3>& lo, const std::array<uint32_t, 3>& hi,
                      int lod = 0) const;
  /// Calls visit(cell) for each solid cell at `lod` inside [lo, hi) (as in
  /// countInBox()), in Morton order; cells are in cell coordinates (voxels
  /// at lod 0).
  void forEachInBox(const std::array<uint32_t, 3>& lo, const std::array<uint32_t, 3>& hi,
                    const std::function<void(const std::array<uint32_t, 3>&)>& visit,
                    int lod = 0) const;

  /// The smallest voxel box holding every solid cell at `lod` (cells whole),
  /// found by descending only through existing children; the box of each
  /// shared subtree is computed once per call (a memo of at most one entry
  /// per reference of height lod + 4 and up, freed on return).
  VoxelBox occupiedBox(int lod = 0) const;

  /// The stored node of height `height` whose cube (2^height voxels a side)
  /// holds voxel (x, y, z): a handle that is equal for two cubes exactly when
  /// they are the same stored node (in the symmetry-merged encodings the
  /// mirror images of a subtree can be one node). kNoNode when the cube is
  /// empty, (x, y, z) is outside the scene, or `height` is outside the heights
  /// the view serves, [max(2, finestLod() + 1), levels()].
  uint64_t nodeAt(uint32_t x, uint32_t y, uint32_t z, int height) const;

  /// The effective reference count (see NodeCount) of every stored node of
  /// height `height` reached from the root, sorted by node; node handles as
  /// nodeAt() gives them. One walk down from the root over the distinct nodes
  /// of each height; it holds 16 bytes per reference from the height being
  /// counted to the one below at a time. Fails with kInvalidArgument for a
  /// height outside [max(2, finestLod() + 1), levels()] and kOutOfRange when
  /// memory runs out. Empty for an empty scene.
  Result<std::vector<NodeCount>> referenceCounts(int height) const;

  /// The first solid cell at `lod` along `ray` within [tMin, tMax]: a
  /// stack-based front-to-back octree traversal of the DAG. A damaged node
  /// on the way ends the walk with RayHit::corrupt.
  RayHit castRay(const Ray& ray, int lod = 0) const;
  /// castRay() at options.lod for each of `count` rays, on options.threads
  /// threads; hits[i] is the hit of rays[i] (`hits` holds `count` entries).
  /// Cannot fail; count 0 does nothing.
  void castRays(const Ray* rays, size_t count, RayHit* hits,
                const RayCastOptions& options = {}) const;

 private:
  struct Impl;
  explicit DagView(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace lsvdag
