#include "format/compact/cross_level.h"

#include <algorithm>
#include <array>
#include <type_traits>

#include "core/bits.h"
#include "core/id_hash_set.h"
#include "core/parallel.h"
#include "format/compact/forms.h"

namespace lsvdag::detail::compact {

namespace {

using namespace forms;

constexpr size_t kBlock = size_t{1} << 18;
constexpr size_t kGrain = 2048;

// The weights of the rule that decides whether a match is taken (§12.2).
constexpr uint32_t kWeightLeaf = 8;
constexpr uint32_t kWeightHeader = 2;
constexpr uint32_t kWeightChild = 2;
constexpr uint32_t kWeightEntry = 2;

// Node `node` of height a is T(target, a) of the node `target` of `height`,
// up to `transform`: T(target, a) = transform · node.
struct Hit {
  uint32_t node = 0;
  uint32_t target = 0;
  uint8_t height = 0;
  uint8_t transform = 0;
};

// A truncation equal to no node of its height: then neither is any
// truncation it is a child of, since a node's children are nodes.
constexpr uint32_t kNone = UINT32_MAX;

// The stabilisers that occur, each once: subgroups of the 48 symmetries (of
// which there are 98), so a class holds a byte, not a 64-bit set.
class Stabs {
 public:
  Stabs() : sets_{kIdentityOnly} {}
  uint8_t indexOf(uint64_t stab) {
    const auto it = std::find(sets_.begin(), sets_.end(), stab);
    if (it != sets_.end()) return static_cast<uint8_t>(it - sets_.begin());
    sets_.push_back(stab);
    return static_cast<uint8_t>(sets_.size() - 1);
  }
  uint64_t operator[](uint8_t i) const { return sets_[i]; }

 private:
  std::vector<uint64_t> sets_;
};

// The stabilisers of a height's nodes, indexed by node as canonicalNode()
// reads them.
struct StabsOf {
  const std::vector<uint8_t>& index;
  const Stabs& sets;
  uint64_t operator[](uint32_t c) const { return sets[index[c]]; }
};

// With `owned` (which is `dag`), its arrays are moved or freed height by height.
RefDag copyOf(const Dag& dag, Dag* owned) {
  RefDag r;
  r.levels = dag.levels;
  r.leaves = owned != nullptr ? std::move(owned->leaves) : dag.leaves;
  r.interior.resize(dag.interior.size());
  for (int h = kLeafHeight + 1; h <= dag.levels; ++h) {
    const InteriorLevel& in = dag.level(h);
    RefLevel& out = r.level(h);
    out.children.resize(in.children.size());
    for (size_t k = 0; k < in.children.size(); ++k) out.children[k] = Ref{in.children[k], 0};
    if (owned != nullptr) {
      out.masks = std::move(owned->level(h).masks);
      out.firstChild = std::move(owned->level(h).firstChild);
      owned->level(h) = InteriorLevel{};
    } else {
      out.masks = in.masks;
      out.firstChild = in.firstChild;
    }
  }
  return r;
}

// Child k of a level as a reference: a Dag's (an id, the identity) or a
// RefDag's.
Ref refAt(const InteriorLevel& lv, uint32_t k) { return Ref{lv.children[k], 0}; }
Ref refAt(const RefLevel& lv, uint32_t k) { return lv.children[k]; }

// Whether node c of `lv` (a Dag's or a RefDag's level) has form f.
template <class Level>
bool isForm(const Level& lv, uint32_t c, const NodeForm& f) {
  const uint32_t b = lv.firstChild[c];
  if (lv.masks[c] != f.mask || lv.firstChild[c + 1] - b != f.count) return false;
  for (uint32_t k = 0; k < f.count; ++k) {
    if (!(refAt(lv, b + k) == f.kids[k])) return false;
  }
  return true;
}

// The merge over a RefDag, or a Dag whose rewritten cross-level references
// go to `side` (cross_level.h).
template <class D>
void merge(D& r, int tc, int threads, bool everyMatch, std::vector<std::vector<Ref>>* side);

}  // namespace

RefDag refDagOf(const Dag& dag) { return copyOf(dag, nullptr); }

RefDag refDagOf(Dag&& dag) {
  RefDag r = copyOf(dag, &dag);
  dag = Dag{};
  return r;
}

void mergeAcrossLevels(RefDag& r, bool transforms, int threads, bool everyMatch) {
  merge(r, transforms ? kTransforms : 1, threads, everyMatch, nullptr);
}

void mergeAcrossLevels(Dag& dag, std::vector<std::vector<Ref>>& cross, int threads,
                       bool everyMatch) {
  cross.assign(static_cast<size_t>(std::max(dag.levels, 0) + 1), {});
  merge(dag, 1, threads, everyMatch, &cross);
}

namespace {

template <class D>
void merge(D& r, int tc, int threads, bool everyMatch, std::vector<std::vector<Ref>>* side) {
  threads = resolveThreads(threads);
  const int L = r.levels;
  if (r.levels < kMinLevels || r.level(r.levels).nodeCount() == 0) return;
  const size_t H = static_cast<size_t>(L + 1);

  // Stage 1, bottom-up: the truncation of every node of a greater height to
  // each height a, as a reference to the node of a it equals (tr[g][id]; kNone
  // if none), and the hits: those nodes, with the node truncated.
  std::vector<std::vector<Hit>> hits(H);
  // Per height, each node's stabiliser as an index into `stabs` (the
  // subgroups of the 48 symmetries that occur, at most 98). Stage 3 reads
  // them only with transforms; without, each height's goes once used.
  std::vector<std::vector<uint8_t>> stabOf(H);
  Stabs stabs;
  std::vector<std::vector<Ref>> tr(H), trNext(H);
  for (int a = kLeafHeight; a < L; ++a) {
    const uint32_t count = r.nodeCount(a);
    IdHashSet set(count + count / 2 + 16);
    // The nodes: their stabilisers, and each entered in the set.
    std::vector<uint8_t>& stab = stabOf[static_cast<size_t>(a)];
    stab.assign(count, 0);  // index 0: the identity alone
    const StabsOf stabBelow{stabOf[static_cast<size_t>(a - 1)], stabs};
    // A height's stabilisers, block by block: in parallel, then indexed.
    auto stabilisers = [&](auto&& of) {
      std::vector<uint64_t> block;
      for (size_t b = 0; b < count; b += kBlock) {
        const size_t e = std::min<size_t>(count, b + kBlock);
        block.resize(e - b);
        parallelBlocks(e - b, kGrain, threads, [&](size_t i0, size_t i1) {
          for (size_t i = i0; i < i1; ++i) block[i] = of(b + i);
        });
        for (size_t i = b; i < e; ++i) stab[i] = stabs.indexOf(block[i - b]);
      }
    };
    if (a == kLeafHeight) {
      if (tc > 1) stabilisers([&](size_t i) { return canonicalLeaf(r.leaves[i], tc).minimisers; });
      for (uint32_t i = 0; i < count; ++i) {
        const uint64_t w = r.leaves[i];
        set.findOrInsert(mix64(w), i, [&](uint32_t c) { return r.leaves[c] == w; });
      }
    } else {
      const auto& lv = r.level(a);
      // Node i's form as it is stored (its references canonical already).
      auto formOf = [&](uint32_t i) {
        NodeForm f;
        f.mask = lv.masks[i];
        f.count = static_cast<uint8_t>(lv.firstChild[i + 1] - lv.firstChild[i]);
        for (uint32_t k = 0; k < f.count; ++k) f.kids[k] = refAt(lv, lv.firstChild[i] + k);
        return f;
      };
      if (tc > 1) {
        stabilisers([&](size_t i) {
          const NodeForm f = formOf(static_cast<uint32_t>(i));
          return canonicalNode(f.mask, f.kids.data(), stabBelow, tc).minimisers;
        });
      }
      for (uint32_t i = 0; i < count; ++i) {
        const NodeForm f = formOf(i);
        set.findOrInsert(hashForm(f), i, [&](uint32_t c) { return isForm(r.level(a), c, f); });
      }
    }
    // Whether removing node i of height a pays: its weight (a leaf's 8
    // bytes, or a header and two bytes per child) against a byte more per
    // reference (a cross-level pointer is long; all references from height
    // a + 1 count, kept or not) and two for its entry. Only those get hits.
    std::vector<uint8_t> worthy(count, 1);
    if (!everyMatch) {
      std::vector<uint32_t> uses(count, 0);
      const auto& up = r.level(a + 1);
      for (uint32_t k = 0; k < up.children.size(); ++k) ++uses[refAt(up, k).id];
      for (uint32_t i = 0; i < count; ++i) {
        const uint64_t w =
            a == kLeafHeight
                ? uint64_t{kWeightLeaf}
                : kWeightHeader + uint64_t{kWeightChild} *
                                      (r.level(a).firstChild[i + 1] - r.level(a).firstChild[i]);
        worthy[i] = uint64_t{uses[i]} + kWeightEntry < w;
      }
    }

    for (int g = a + 1; g <= L; ++g) {
      const auto& lv = r.level(g);
      const uint32_t n = lv.nodeCount();
      std::vector<Ref>& out = trNext[static_cast<size_t>(g)];
      out.assign(n, Ref{kNone, 0});
      // The children of node i of height g as references to classes of
      // a - 1; false when one is no class.
      auto kidsOf = [&](uint32_t i, std::array<Ref, 8>& kids) {
        const uint32_t b = lv.firstChild[i];
        for (uint32_t k = b; k < lv.firstChild[i + 1]; ++k) {
          const Ref c = refAt(lv, k);
          if (g - 1 == a - 1) {
            kids[k - b] = c;
            continue;
          }
          const Ref u = tr[static_cast<size_t>(g - 1)][c.id];
          if (u.id == kNone) return false;
          kids[k - b] = Ref{
              u.id, normalise(static_cast<uint8_t>(Transform::fromIndex(c.transform)
                                                       .compose(Transform::fromIndex(u.transform))
                                                       .index()),
                              stabBelow[u.id])};
        }
        return true;
      };
      for (size_t b = 0; b < n; b += kBlock) {
        const size_t e = std::min<size_t>(n, b + kBlock);
        if (a == kLeafHeight) {
          std::vector<LeafForm> forms(e - b);
          parallelBlocks(e - b, kGrain, threads, [&](size_t i0, size_t i1) {
            for (size_t i = i0; i < i1; ++i) {
              const uint32_t id = static_cast<uint32_t>(b + i);
              uint64_t w = 0;
              int o = 0;
              const uint8_t m = lv.masks[id];
              for (uint32_t k = lv.firstChild[id]; k < lv.firstChild[id + 1]; ++k, ++o) {
                while (!(m >> o & 1)) ++o;
                const Ref c = refAt(lv, k);
                const uint8_t occ = g - 1 == kLeafHeight ? leafOccupancy(r.leaves[c.id])
                                                         : r.level(g - 1).masks[c.id];
                w |= uint64_t{Transform::fromIndex(c.transform).mask(occ)} << (8 * o);
              }
              forms[i] = canonicalLeaf(w, tc);
            }
          });
          for (size_t i = b; i < e; ++i) {
            const LeafForm& f = forms[i - b];
            const uint32_t id =
                set.find(mix64(f.word), [&](uint32_t c) { return r.leaves[c] == f.word; });
            if (id != IdHashSet::kEmpty) {
              out[i] = referenceTo(id, f.minimisers, 0, stabs[stab[id]]);
            }
          }
        } else {
          std::vector<NodeForm> forms(e - b);
          parallelBlocks(e - b, kGrain, threads, [&](size_t i0, size_t i1) {
            std::array<Ref, 8> kids{};
            for (size_t i = i0; i < i1; ++i) {
              const uint32_t id = static_cast<uint32_t>(b + i);
              if (kidsOf(id, kids)) {
                forms[i] = canonicalNode(lv.masks[id], kids.data(), stabBelow, tc);
              } else {
                forms[i].mask = 0;  // no class
              }
            }
          });
          for (size_t i = b; i < e; ++i) {
            const NodeForm& f = forms[i - b];
            if (f.mask == 0) continue;
            const uint32_t id =
                set.find(hashForm(f), [&](uint32_t c) { return isForm(r.level(a), c, f); });
            if (id != IdHashSet::kEmpty) {
              out[i] = referenceTo(id, f.minimisers, 0, stabs[stab[id]]);
            }
          }
        }
        for (size_t i = b; i < e; ++i) {
          const Ref t = out[i];
          if (t.id != kNone && worthy[t.id]) {
            hits[static_cast<size_t>(a)].push_back(
                Hit{t.id, static_cast<uint32_t>(i), static_cast<uint8_t>(g), t.transform});
          }
        }
      }
      // Height g - 1's truncations to a - 1 served height g only.
      std::vector<Ref>().swap(tr[static_cast<size_t>(g - 1)]);
    }
    for (int g = a; g <= L; ++g) std::vector<Ref>().swap(tr[static_cast<size_t>(g)]);
    std::swap(tr, trNext);
    if (tc == 1 && a > kLeafHeight) std::vector<uint8_t>().swap(stabOf[static_cast<size_t>(a - 1)]);
  }
  tr.clear();
  trNext.clear();

  // Stage 2, top-down: which nodes are kept, and where the removed ones go.
  std::vector<std::vector<uint8_t>> kept(H);
  // Per height, the removed nodes (ascending) and where their references go.
  std::vector<std::vector<std::pair<uint32_t, Ref>>> redirect(H);
  kept[static_cast<size_t>(L)].assign(1, 1);
  for (int a = L - 1; a >= kLeafHeight; --a) {
    const size_t as = static_cast<size_t>(a);
    const uint32_t n = r.nodeCount(a);
    std::vector<uint8_t> reached(n, 0);
    const auto& up = r.level(a + 1);
    const std::vector<uint8_t>& upKept = kept[as + 1];
    for (uint32_t p = 0; p < up.nodeCount(); ++p) {
      if (!upKept[p]) continue;
      for (uint32_t k = up.firstChild[p]; k < up.firstChild[p + 1]; ++k) {
        reached[refAt(up, k).id] = 1;
      }
    }
    std::vector<Hit>& hs = hits[as];
    std::sort(hs.begin(), hs.end(), [](const Hit& x, const Hit& y) {
      if (x.node != y.node) return x.node < y.node;
      if (x.height != y.height) return x.height < y.height;
      return x.target < y.target;
    });
    kept[as] = std::move(reached);
    for (size_t i = 0; i < hs.size();) {
      size_t j = i;
      while (j < hs.size() && hs[j].node == hs[i].node) ++j;
      const uint32_t node = hs[i].node;
      if (kept[as][node]) {  // hits are recorded only for nodes worth removing
        for (size_t k = i; k < j; ++k) {
          if (kept[hs[k].height][hs[k].target]) {
            redirect[as].emplace_back(node, Ref{hs[k].target, hs[k].transform, hs[k].height});
            kept[as][node] = 0;
            break;
          }
        }
      }
      i = j;
    }
    std::vector<Hit>().swap(hs);
  }

  // Stage 3: the kept nodes renumbered in their order, their references
  // rewritten.
  std::vector<std::vector<uint32_t>> renumber(H);
  for (int h = kLeafHeight; h <= L; ++h) {
    const size_t hs = static_cast<size_t>(h);
    renumber[hs].assign(kept[hs].size(), UINT32_MAX);
    uint32_t next = 0;
    for (size_t i = 0; i < kept[hs].size(); ++i) {
      if (kept[hs][i]) renumber[hs][i] = next++;
    }
  }
  auto rewrite = [&](int h, Ref c) {
    const size_t down = static_cast<size_t>(h - 1);
    if (renumber[down][c.id] != UINT32_MAX) return Ref{renumber[down][c.id], c.transform};
    const auto& removed = redirect[down];
    const Ref to = std::lower_bound(
                       removed.begin(), removed.end(), c.id,
                       [](const std::pair<uint32_t, Ref>& e, uint32_t id) { return e.first < id; })
                       ->second;
    // c = t · A with T(X, h - 1) = u · A: c = (t ∘ s ∘ u⁻¹) · T(X, h - 1)
    // for every s in A's stabiliser; the smallest index is kept.
    const Transform t = Transform::fromIndex(c.transform);
    const Transform ui = Transform::fromIndex(to.transform).inverse();
    uint8_t best = static_cast<uint8_t>(t.compose(ui).index());
    if (tc > 1) {
      const uint64_t stab = stabs[stabOf[down][c.id]];
      for (uint64_t s = stab & (stab - 1); s != 0; s &= s - 1) {
        best =
            std::min(best, static_cast<uint8_t>(
                               t.compose(Transform::fromIndex(lowestBit(s))).compose(ui).index()));
      }
    }
    return Ref{renumber[to.level][to.id], best, to.level};
  };
  // In place: the kept nodes move down over the removed ones.
  {
    size_t w = 0;
    for (size_t i = 0; i < r.leaves.size(); ++i) {
      if (kept[kLeafHeight][i]) r.leaves[w++] = r.leaves[i];
    }
    r.leaves.resize(w);
  }
  for (int h = kLeafHeight + 1; h <= L; ++h) {
    auto& lv = r.level(h);
    const std::vector<uint8_t>& k = kept[static_cast<size_t>(h)];
    const uint32_t n = lv.nodeCount();
    uint32_t w = 0, cw = 0;
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t b = lv.firstChild[i], e = lv.firstChild[i + 1];  // before w + 1 <= i + 1
      if (!k[i]) continue;
      lv.masks[w] = lv.masks[i];
      for (uint32_t c = b; c < e; ++c) {
        const Ref to = rewrite(h, refAt(lv, c));
        if constexpr (std::is_same_v<D, RefDag>) {
          lv.children[cw++] = to;
        } else if (to.level == 0) {
          lv.children[cw++] = to.id;
        } else {
          auto& mine = (*side)[static_cast<size_t>(h)];
          lv.children[cw++] = kCrossBit | static_cast<uint32_t>(mine.size());
          mine.push_back(to);
        }
      }
      lv.firstChild[++w] = cw;
    }
    lv.masks.resize(w);
    lv.firstChild.resize(w + 1);
    lv.children.resize(cw);
  }
}

}  // namespace

}  // namespace lsvdag::detail::compact
