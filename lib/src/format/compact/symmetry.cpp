#include "format/compact/symmetry.h"

#include <algorithm>
#include <array>
#include <unordered_map>

#include "core/bits.h"
#include "core/id_hash_set.h"
#include "core/parallel.h"
#include "format/compact/forms.h"

namespace lsvdag::detail::compact {

namespace {

using namespace forms;

// Nodes are searched in blocks: the canonical forms of a block in parallel,
// then its members looked up in order, so that numbering is sequential.
constexpr size_t kBlock = size_t{1} << 18;
constexpr size_t kGrain = 2048;

// The search over `dag`; with kConsume it frees each height of `dag` (a
// Dag&&) once it has been searched.
template <bool kConsume, class D>
RefDag reduce(D& dag, int threads, const SymmetryOptions& options,
              std::vector<std::vector<Ref>>* classOf) {
  threads = resolveThreads(threads);
  const int transforms = options.reflectionsOnly ? 8 : kTransforms;
  const bool firstMember = options.storeFirstMember;
  RefDag r;
  r.levels = dag.levels;
  if (classOf) classOf->assign(static_cast<size_t>(dag.levels) + 1, {});
  r.interior.resize(dag.interior.size());

  // Height 2: leaves by their smallest transformed word.
  std::vector<Ref> map(dag.leaves.size());  // input id -> reference to its class
  std::vector<uint64_t> stab;               // per class of the height below
  {
    std::vector<uint8_t> align;      // per class, with firstMember only (else identity)
    std::vector<uint64_t> smallest;  // per class: C
    IdHashSet classes(dag.leaves.size() / 4 + 16);
    std::vector<LeafForm> forms;
    for (size_t b = 0; b < dag.leaves.size(); b += kBlock) {
      const size_t e = std::min(dag.leaves.size(), b + kBlock);
      forms.resize(e - b);
      parallelBlocks(e - b, kGrain, threads, [&](size_t i0, size_t i1) {
        for (size_t i = i0; i < i1; ++i) forms[i] = canonicalLeaf(dag.leaves[b + i], transforms);
      });
      for (size_t i = b; i < e; ++i) {
        const LeafForm& f = forms[i - b];
        const uint32_t next = static_cast<uint32_t>(r.leaves.size());
        const uint32_t id = classes.findOrInsert(mix64(f.word), next,
                                                 [&](uint32_t c) { return smallest[c] == f.word; });
        if (id == next) {
          r.leaves.push_back(firstMember ? dag.leaves[i] : f.word);
          smallest.push_back(f.word);
          const Stored st = storedOf(f.minimisers, firstMember);
          if (firstMember) align.push_back(st.align);
          stab.push_back(st.stab);
        }
        map[i] = referenceTo(id, f.minimisers, firstMember ? align[id] : 0, stab[id]);
      }
    }
  }
  if constexpr (kConsume) std::vector<uint64_t>().swap(dag.leaves);

  for (int h = kLeafHeight + 1; h <= dag.levels; ++h) {
    const InteriorLevel& in = dag.level(h);
    RefLevel& out = r.level(h);
    const uint32_t n = in.nodeCount();
    // The children of each input node as references to classes below.
    auto kidsOf = [&](uint32_t i, std::array<Ref, 8>& kids) {
      const uint32_t b = in.firstChild[i];
      const uint32_t e = in.firstChild[i + 1];
      for (uint32_t k = b; k < e; ++k) kids[k - b] = map[in.children[k]];
    };
    std::vector<Ref> nextMap(n);
    std::vector<uint64_t> nextStab;
    if (h == dag.levels) {
      // The root is stored as it is.
      std::array<Ref, 8> kids{};
      for (uint32_t i = 0; i < n; ++i) {
        kidsOf(i, kids);
        out.masks.push_back(in.masks[i]);
        for (int k = 0; k < popcount8(in.masks[i]); ++k)
          out.children.push_back(kids[static_cast<size_t>(k)]);
        out.firstChild.push_back(static_cast<uint32_t>(out.children.size()));
        nextMap[i] = Ref{i, 0};
        nextStab.push_back(kIdentityOnly);
      }
    } else {
      std::vector<uint8_t> align;  // per class, with firstMember only (else identity)
      IdHashSet classes(n / 4 + 16);
      std::vector<NodeForm> forms;
      NodeForm image;
      // Whether class c's C is the form f: C is stored, or its stored node
      // turned by align.
      auto isClass = [&](uint32_t c, const NodeForm& f) {
        const Ref* kids = out.children.data() + out.firstChild[c];
        if (firstMember) {
          transformed(out.masks[c], kids, stab, align[c], image);
          return image.mask == f.mask &&
                 std::equal(f.kids.begin(), f.kids.begin() + f.count, image.kids.begin());
        }
        return out.masks[c] == f.mask && std::equal(f.kids.begin(), f.kids.begin() + f.count, kids);
      };
      for (size_t b = 0; b < n; b += kBlock) {
        const size_t e = std::min<size_t>(n, b + kBlock);
        forms.resize(e - b);
        parallelBlocks(e - b, kGrain, threads, [&](size_t i0, size_t i1) {
          std::array<Ref, 8> kids{};
          for (size_t i = i0; i < i1; ++i) {
            kidsOf(static_cast<uint32_t>(b + i), kids);
            forms[i] = canonicalNode(in.masks[b + i], kids.data(), stab, transforms);
          }
        });
        for (size_t i = b; i < e; ++i) {
          const NodeForm& f = forms[i - b];
          const uint32_t next = out.nodeCount();
          const uint32_t id =
              classes.findOrInsert(hashForm(f), next, [&](uint32_t c) { return isClass(c, f); });
          if (id == next) {
            if (firstMember) {
              std::array<Ref, 8> kids{};
              kidsOf(static_cast<uint32_t>(i), kids);
              out.masks.push_back(in.masks[i]);
              out.children.insert(out.children.end(), kids.begin(), kids.begin() + f.count);
            } else {
              out.masks.push_back(f.mask);
              out.children.insert(out.children.end(), f.kids.begin(), f.kids.begin() + f.count);
            }
            out.firstChild.push_back(static_cast<uint32_t>(out.children.size()));
            const Stored st = storedOf(f.minimisers, firstMember);
            if (firstMember) align.push_back(st.align);
            nextStab.push_back(st.stab);
          }
          nextMap[i] = referenceTo(id, f.minimisers, firstMember ? align[id] : 0, nextStab[id]);
        }
      }
    }
    if (classOf) (*classOf)[static_cast<size_t>(h - 1)] = std::move(map);
    map = std::move(nextMap);
    stab = std::move(nextStab);
    if constexpr (kConsume) dag.level(h) = InteriorLevel{};
  }
  if (classOf) (*classOf)[static_cast<size_t>(dag.levels)] = std::move(map);
  return r;
}

}  // namespace

RefDag reduceSymmetric(const Dag& dag, int threads, const SymmetryOptions& options) {
  return reduce<false>(dag, threads, options, nullptr);
}

RefDag reduceSymmetric(const Dag& dag, int threads, const SymmetryOptions& options,
                       std::vector<std::vector<Ref>>* classOf) {
  return reduce<false>(dag, threads, options, classOf);
}

RefDag reduceSymmetric(Dag&& dag, int threads, const SymmetryOptions& options) {
  RefDag r = reduce<true>(dag, threads, options, nullptr);
  dag = Dag{};
  return r;
}

}  // namespace lsvdag::detail::compact
