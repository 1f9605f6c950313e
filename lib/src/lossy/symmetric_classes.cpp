#include "lossy/symmetric_classes.h"

#include <algorithm>

#include "lossy/reference_counts.h"

namespace lsvdag::detail {

SymmetricClasses symmetricClasses(const Dag& dag, bool reflectionsOnly, int threads) {
  SymmetricClasses c;
  compact::SymmetryOptions so;
  so.reflectionsOnly = reflectionsOnly;
  c.ref = compact::reduceSymmetric(dag, threads, so, &c.classOf);
  Dag& q = c.quotient;
  q.levels = c.ref.levels;
  q.transform = dag.transform;
  q.leaves = c.ref.leaves;
  q.interior.resize(c.ref.interior.size());
  for (int h = kLeafHeight + 1; h <= q.levels; ++h) {
    const compact::RefLevel& in = c.ref.level(h);
    InteriorLevel& out = q.level(h);
    out.masks = in.masks;
    out.firstChild = in.firstChild;
    out.children.resize(in.children.size());
    for (size_t k = 0; k < in.children.size(); ++k) out.children[k] = in.children[k].id;
  }
  c.erc = effectiveRefCounts(q);
  return c;
}

Dag applyClassRewire(const SymmetricClasses& classes, const Rewire& rewire,
                     const std::vector<std::vector<uint8_t>>& transforms) {
  compact::RefDag r = classes.ref;
  for (int h = kLeafHeight + 1; h <= r.levels; ++h) {
    const size_t below = static_cast<size_t>(h - 1);
    if (below >= rewire.size() || rewire[below].empty()) continue;
    const std::vector<uint32_t>& map = rewire[below];
    const std::vector<uint8_t>& turn = transforms[below];
    for (compact::Ref& ref : r.level(h).children) {
      const uint32_t to = map[ref.id];
      if (to == ref.id) continue;
      ref.transform = static_cast<uint8_t>(NodeTransform::fromIndex(ref.transform)
                                               .compose(NodeTransform::fromIndex(turn[ref.id]))
                                               .index());
      ref.id = to;
    }
  }
  return compact::expand(r);
}

}  // namespace lsvdag::detail
