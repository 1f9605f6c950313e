#include "dag/canonical.h"

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "core/bits.h"
#include "core/id_hash_set.h"

namespace lsvdag::detail {

namespace {

std::string num(uint64_t v) { return std::to_string(v); }

Status fail(CanonicalDefect* out, const CanonicalDefect& d, std::string message) {
  if (out != nullptr) *out = d;
  return invalidInput(std::move(message));
}

// The first two equal ids among `keyed` (content hash, id) pairs, by sorting
// on (hash, content, id) so that equal nodes end up adjacent; hashing keeps
// most comparisons cheap and the content tie-break keeps colliding hashes
// from costing more. `less` orders ids by content.
template <class Less>
bool findEqual(std::vector<std::pair<uint64_t, uint32_t>>& keyed, Less&& less, uint32_t& a,
               uint32_t& b) {
  std::sort(keyed.begin(), keyed.end(), [&less](const auto& x, const auto& y) {
    if (x.first != y.first) return x.first < y.first;
    if (less(x.second, y.second)) return true;
    if (less(y.second, x.second)) return false;
    return x.second < y.second;
  });
  bool found = false;
  for (size_t i = 1; i < keyed.size(); ++i) {
    const uint32_t x = keyed[i - 1].second, y = keyed[i].second;
    if (keyed[i - 1].first != keyed[i].first || less(x, y) || less(y, x)) continue;
    // The pair with the lowest second id, so the answer does not depend on hashes.
    if (!found || y < b || (y == b && x < a)) {
      a = x;
      b = y;
      found = true;
    }
  }
  return found;
}

// Whether any two of ids 0 .. n-1 are equal: one pass through a hash set,
// cheaper than findEqual()'s sort, which then runs only to name the pair.
template <class Hash, class Equal>
bool anyEqual(uint32_t n, Hash&& hash, Equal&& equal) {
  IdHashSet set(n);
  for (uint32_t i = 0; i < n; ++i) {
    if (set.findOrInsert(hash(i), i, [&](uint32_t j) { return equal(i, j); }) != i) return true;
  }
  return false;
}

}  // namespace

Status checkCanonical(const Dag& dag, CanonicalDefect* defect) {
  if (Status st = checkStructure(dag); !st.isOk()) {
    return fail(defect, CanonicalDefect{}, st.message());
  }
  if (dag.empty()) return Status::ok();
  const int L = dag.levels;

  // First-visit order, top-down. With the nodes of height h in first-visit
  // order, the walk first reaches height-(h-1) nodes in the order of
  // height h's child lists, node after node: each id there is either one seen
  // before or exactly the next unseen one, and every node is seen.
  for (int h = L; h > kLeafHeight; --h) {
    const InteriorLevel& lvl = dag.level(h);
    const int below = h - 1;
    uint32_t next = 0;
    for (uint32_t p = 0; p < lvl.nodeCount(); ++p) {
      for (uint32_t k = lvl.firstChild[p]; k < lvl.firstChild[p + 1]; ++k) {
        const uint32_t c = lvl.children[k];
        if (c == next) {
          ++next;
        } else if (c > next) {
          CanonicalDefect d;
          d.kind = CanonicalDefect::Kind::kOrder;
          d.height = below;
          d.node = c;
          d.other = next;
          d.parent = p;
          d.reference = k - lvl.firstChild[p];
          return fail(defect, d,
                      "nodes are not in canonical order: reference " + num(d.reference) +
                          " of height-" + num(static_cast<uint64_t>(h)) + " node " + num(p) +
                          " reaches height-" + num(static_cast<uint64_t>(below)) + " node " +
                          num(c) + " before node " + num(next) + " has been reached");
        }
      }
    }
    if (next != dag.nodeCount(below)) {
      CanonicalDefect d;
      d.kind = CanonicalDefect::Kind::kUnreachable;
      d.height = below;
      d.node = next;
      return fail(defect, d,
                  "height-" + num(static_cast<uint64_t>(below)) + " node " + num(next) +
                      " is not reachable from the root");
    }
  }

  // No two equal nodes within a height, bottom-up.
  std::vector<std::pair<uint64_t, uint32_t>> keyed;
  uint32_t a = 0, b = 0;
  int equalAt = 0;
  auto leafHash = [&dag](uint32_t i) { return mix64(dag.leaves[i]); };
  const uint32_t leaves = static_cast<uint32_t>(dag.leaves.size());
  if (anyEqual(leaves, leafHash,
               [&dag](uint32_t x, uint32_t y) { return dag.leaves[x] == dag.leaves[y]; })) {
    keyed.resize(leaves);
    for (uint32_t i = 0; i < leaves; ++i) keyed[i] = {leafHash(i), i};
    if (findEqual(
            keyed, [&dag](uint32_t x, uint32_t y) { return dag.leaves[x] < dag.leaves[y]; }, a,
            b)) {
      equalAt = kLeafHeight;
    }
  }
  for (int h = kLeafHeight + 1; h <= L && equalAt == 0; ++h) {
    const InteriorLevel& lvl = dag.level(h);
    auto hash = [&lvl](uint32_t i) {
      const uint32_t first = lvl.firstChild[i];
      return hashInterior(lvl.masks[i], lvl.children.data() + first,
                          static_cast<int>(lvl.firstChild[i + 1] - first));
    };
    auto equal = [&lvl](uint32_t x, uint32_t y) {
      return lvl.masks[x] == lvl.masks[y] &&
             std::equal(lvl.children.begin() + lvl.firstChild[x],
                        lvl.children.begin() + lvl.firstChild[x + 1],
                        lvl.children.begin() + lvl.firstChild[y],
                        lvl.children.begin() + lvl.firstChild[y + 1]);
    };
    if (!anyEqual(lvl.nodeCount(), hash, equal)) continue;
    keyed.resize(lvl.nodeCount());
    for (uint32_t i = 0; i < lvl.nodeCount(); ++i) keyed[i] = {hash(i), i};
    auto less = [&lvl](uint32_t x, uint32_t y) {
      if (lvl.masks[x] != lvl.masks[y]) return lvl.masks[x] < lvl.masks[y];
      return std::lexicographical_compare(
          lvl.children.begin() + lvl.firstChild[x], lvl.children.begin() + lvl.firstChild[x + 1],
          lvl.children.begin() + lvl.firstChild[y], lvl.children.begin() + lvl.firstChild[y + 1]);
    };
    if (findEqual(keyed, less, a, b)) equalAt = h;
  }
  if (equalAt != 0) {
    CanonicalDefect d;
    d.kind = CanonicalDefect::Kind::kDuplicate;
    d.height = equalAt;
    d.node = a;
    d.other = b;
    return fail(
        defect, d,
        (equalAt == kLeafHeight ? std::string("leaves ")
                                : "height-" + num(static_cast<uint64_t>(equalAt)) + " nodes ") +
            num(a) + " and " + num(b) + " are identical (a canonical Dag stores each " +
            "subtree once)");
  }
  return Status::ok();
}

const Dag& canonicalForm(const Dag& dag, Dag& storage) {
  if (isCanonical(dag)) return dag;
  storage = reduce(dag);
  return storage;
}

}  // namespace lsvdag::detail
