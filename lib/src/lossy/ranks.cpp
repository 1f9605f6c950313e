#include "lossy/ranks.h"

#include <array>
#include <cstring>

#include "core/collectives.h"

namespace lsvdag::detail {

Status shareDag(Communicator& comm, const Dag& dag, Dag& copy, uint64_t& sent) {
  const bool root = comm.rank() == 0;
  // The shape first: levels, transform, then the leaf count and each
  // interior height's node and child counts.
  std::vector<uint64_t> shape;
  if (root) {
    shape.push_back(static_cast<uint64_t>(dag.levels));
    const std::array<double, 4> t{dag.transform.origin[0], dag.transform.origin[1],
                                  dag.transform.origin[2], dag.transform.voxelSize};
    for (double v : t) {
      uint64_t bits = 0;
      std::memcpy(&bits, &v, sizeof bits);
      shape.push_back(bits);
    }
    shape.push_back(dag.leaves.size());
    shape.push_back(dag.interior.size());
    for (const InteriorLevel& l : dag.interior) {
      shape.push_back(l.masks.size());
      shape.push_back(l.children.size());
    }
  }
  std::vector<uint8_t> bytes;
  appendArray(bytes, shape);
  LSVDAG_RETURN_IF_ERROR(broadcastFromRoot(comm, bytes, sent));
  if (!root) {
    if (bytes.size() % sizeof(uint64_t) != 0 || bytes.size() < 7 * sizeof(uint64_t))
      return internalError("rank 0 sent a partial Dag shape");
    shape.resize(bytes.size() / sizeof(uint64_t));
    std::memcpy(shape.data(), bytes.data(), bytes.size());
    if (shape.size() != 7 + 2 * shape[6]) return internalError("rank 0 sent a partial Dag shape");
    copy = Dag{};
    copy.levels = static_cast<int>(shape[0]);
    double t[4];
    for (int i = 0; i < 4; ++i) std::memcpy(&t[i], &shape[1 + static_cast<size_t>(i)], sizeof t[i]);
    copy.transform.origin = {t[0], t[1], t[2]};
    copy.transform.voxelSize = t[3];
    copy.interior.resize(shape[6]);
  }
  // One array at a time, each checked against the shape.
  auto share = [&](const auto& mine, auto& theirs, uint64_t count) -> Status {
    std::vector<uint8_t> b;
    if (root) appendArray(b, mine);
    LSVDAG_RETURN_IF_ERROR(broadcastFromRoot(comm, b, sent));
    if (root) return Status::ok();
    ArrayReader r(b.data(), b.size());
    if (!r.read(theirs, count) || !r.done())
      return internalError("rank 0 sent a Dag array of the wrong size");
    return Status::ok();
  };
  LSVDAG_RETURN_IF_ERROR(share(dag.leaves, copy.leaves, root ? 0 : shape[5]));
  const size_t heights = root ? dag.interior.size() : copy.interior.size();
  for (size_t k = 0; k < heights; ++k) {
    // Each side reads or writes only its own: `scratch` stands in for the other.
    InteriorLevel scratch;
    const InteriorLevel& from = root ? dag.interior[k] : scratch;
    InteriorLevel& to = root ? scratch : copy.interior[k];
    const uint64_t nodes = root ? 0 : shape[7 + 2 * k], kids = root ? 0 : shape[8 + 2 * k];
    LSVDAG_RETURN_IF_ERROR(share(from.masks, to.masks, nodes));
    LSVDAG_RETURN_IF_ERROR(share(from.firstChild, to.firstChild, nodes + 1));
    LSVDAG_RETURN_IF_ERROR(share(from.children, to.children, kids));
  }
  return Status::ok();
}

}  // namespace lsvdag::detail
