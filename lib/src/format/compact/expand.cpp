// RefDag -> Dag: every (node, transform) pair a scene reaches, materialised
// (format/compact/symmetry.h). Read side: the decoder of the compact
// encodings uses it.
#include <array>
#include <unordered_map>

#include "format/compact/cross_level.h"
#include "format/compact/symmetry.h"

namespace lsvdag::detail::compact {

namespace {
using Transform = NodeTransform;
constexpr int kTransforms = NodeTransform::kCount;
}  // namespace

Dag expand(const RefDag& ref) {
  Dag dag;
  dag.levels = ref.levels;
  dag.interior.resize(ref.interior.size());
  // Merged across levels, the heights below the root may be empty.
  if (ref.levels < kMinLevels || ref.level(ref.levels).nodeCount() == 0) return dag;
  // Top-down: the (stored height, node, transform) triples each height
  // needs, numbered. A triple of a greater stored height than the height it
  // is needed at is that node truncated (cross-level references).
  const int L = ref.levels;
  std::vector<std::vector<uint64_t>> needed(static_cast<size_t>(L + 1));
  std::vector<std::unordered_map<uint64_t, uint32_t>> index(static_cast<size_t>(L + 1));
  auto key = [](int g, uint32_t id, int t) {
    return ((uint64_t(g) << 32) | id) * kTransforms + static_cast<uint64_t>(t);
  };
  auto heightOf = [](uint64_t k) { return static_cast<int>(k / kTransforms >> 32); };
  auto idOf = [](uint64_t k) { return static_cast<uint32_t>(k / kTransforms & UINT32_MAX); };
  auto transformOf = [](uint64_t k) {
    return Transform::fromIndex(static_cast<int>(k % kTransforms));
  };
  // The stored height of reference `r` held by a node of stored height g.
  auto childHeight = [](int g, Ref r) { return r.level != 0 ? int{r.level} : g - 1; };
  needed[static_cast<size_t>(L)].push_back(key(L, 0, 0));
  index[static_cast<size_t>(L)].emplace(key(L, 0, 0), 0);
  for (int h = L; h > kLeafHeight; --h) {
    auto& below = needed[static_cast<size_t>(h - 1)];
    auto& belowIndex = index[static_cast<size_t>(h - 1)];
    for (uint64_t k : needed[static_cast<size_t>(h)]) {
      const int g = heightOf(k);
      const RefLevel& lvl = ref.level(g);
      const uint32_t id = idOf(k);
      const Transform t = transformOf(k);
      for (uint32_t c = lvl.firstChild[id]; c < lvl.firstChild[id + 1]; ++c) {
        const Ref r = lvl.children[c];
        const uint64_t kk =
            key(childHeight(g, r), r.id, t.compose(Transform::fromIndex(r.transform)).index());
        if (belowIndex.emplace(kk, static_cast<uint32_t>(below.size())).second) below.push_back(kk);
      }
    }
  }
  for (uint64_t k : needed[kLeafHeight]) {
    const int g = heightOf(k);
    uint64_t word = 0;
    if (g == kLeafHeight) {
      word = ref.leaves[idOf(k)];
    } else {
      // The truncation of an interior node to a brick: byte o is the
      // occupancy of its child o.
      const RefLevel& lvl = ref.level(g);
      const uint32_t id = idOf(k);
      uint32_t c = lvl.firstChild[id];
      const uint8_t m = lvl.masks[id];
      for (int o = 0; o < 8; ++o) {
        if (!(m >> o & 1)) continue;
        const Ref r = lvl.children[c++];
        const int cg = childHeight(g, r);
        const uint8_t occ =
            cg == kLeafHeight ? leafOccupancy(ref.leaves[r.id]) : ref.level(cg).masks[r.id];
        word |= uint64_t{Transform::fromIndex(r.transform).mask(occ)} << (8 * o);
      }
    }
    dag.leaves.push_back(transformOf(k).leaf(word));
  }
  for (int h = kLeafHeight + 1; h <= L; ++h) {
    InteriorLevel& out = dag.level(h);
    const auto& belowIndex = index[static_cast<size_t>(h - 1)];
    for (uint64_t k : needed[static_cast<size_t>(h)]) {
      const int g = heightOf(k);
      const RefLevel& lvl = ref.level(g);
      const uint32_t id = idOf(k);
      const Transform t = transformOf(k);
      std::array<uint32_t, 8> at{};
      uint32_t c = lvl.firstChild[id];
      const uint8_t m = lvl.masks[id];
      for (int o = 0; o < 8; ++o) {
        if (!(m >> o & 1)) continue;
        const Ref r = lvl.children[c++];
        at[static_cast<size_t>(t.octant(o))] = belowIndex.at(
            key(childHeight(g, r), r.id, t.compose(Transform::fromIndex(r.transform)).index()));
      }
      const uint8_t tm = t.mask(m);
      std::array<uint32_t, 8> kids{};
      int j = 0;
      for (int o = 0; o < 8; ++o) {
        if (tm >> o & 1) kids[static_cast<size_t>(j++)] = at[static_cast<size_t>(o)];
      }
      out.append(tm, kids.data());
    }
  }
  return reduce(dag);
}

}  // namespace lsvdag::detail::compact
