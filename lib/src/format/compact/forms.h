// The forms that the symmetry search (symmetry.cpp) and the cross-level
// merge (cross_level.cpp) compare: a node's smallest image under the
// symmetries of the cube, the transforms that give it, and the reference a
// member holds to its class (format-spec/lsvdag-format.md §12.1, rule 1).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "core/bits.h"
#include "core/node_transform.h"
#include "format/compact/symmetry.h"

namespace lsvdag::detail::compact::forms {

using Transform = NodeTransform;
constexpr int kTransforms = NodeTransform::kCount;
constexpr uint64_t kIdentityOnly = 1;

inline int lowestBit(uint64_t v) { return __builtin_ctzll(v); }

// The smallest transform index that gives the same subtree as `t` applied to
// a stored node with stabiliser `stab`: min over s in stab of t ∘ s.
inline uint8_t normalise(uint8_t t, uint64_t stab) {
  if (stab == kIdentityOnly) return t;
  uint8_t best = t;
  const Transform tt = Transform::fromIndex(t);
  for (uint64_t s = stab & (stab - 1); s != 0; s &= s - 1) {
    best = std::min(best,
                    static_cast<uint8_t>(tt.compose(Transform::fromIndex(lowestBit(s))).index()));
  }
  return best;
}

// A class's stored node S and the smallest image C of its members: `align`
// maps S onto C (the identity when C itself is stored) and `stab` holds the
// transforms that map S to itself.
struct Stored {
  uint8_t align = 0;
  uint64_t stab = kIdentityOnly;
};

// The stored node of a new class whose first member the transforms
// `minimisers` map onto C: C itself, or with `firstMember` the member.
inline Stored storedOf(uint64_t minimisers, bool firstMember) {
  const Transform t = Transform::fromIndex(lowestBit(minimisers));
  uint64_t stab = 0;
  for (uint64_t m = minimisers; m != 0; m &= m - 1) {
    const Transform u = Transform::fromIndex(lowestBit(m));
    // C's stabiliser {u ∘ t⁻¹}, or the member's {t⁻¹ ∘ u}.
    stab |= uint64_t{1} << (firstMember ? t.inverse().compose(u) : u.compose(t.inverse())).index();
  }
  return Stored{static_cast<uint8_t>(firstMember ? t.index() : 0), stab};
}

// The reference to class `id` of a member that the transforms `minimisers`
// map onto C: t⁻¹ ∘ align, t one of them, normalised.
inline Ref referenceTo(uint32_t id, uint64_t minimisers, uint8_t align, uint64_t stab) {
  const Transform back = Transform::fromIndex(lowestBit(minimisers)).inverse();
  return Ref{
      id, normalise(static_cast<uint8_t>(back.compose(Transform::fromIndex(align)).index()), stab)};
}

struct LeafForm {
  uint64_t word;
  uint64_t minimisers;
};

inline LeafForm canonicalLeaf(uint64_t w, int transforms) {
  LeafForm f{UINT64_MAX, 0};
  for (int t = 0; t < transforms; ++t) {
    const uint64_t v = Transform::fromIndex(t).leaf(w);
    if (v < f.word) {
      f.word = v;
      f.minimisers = uint64_t{1} << t;
    } else if (v == f.word) {
      f.minimisers |= uint64_t{1} << t;
    }
  }
  return f;
}

// An interior node's form: the mask and the references in octant order.
struct NodeForm {
  uint8_t mask = 0;
  uint8_t count = 0;
  std::array<Ref, 8> kids{};
  uint64_t minimisers = 0;
};

// Compares (mask, kids...) of two forms: the order that picks representatives.
inline int compareForms(const NodeForm& a, const NodeForm& b) {
  if (a.mask != b.mask) return a.mask < b.mask ? -1 : 1;
  for (int i = 0; i < a.count; ++i) {
    if (a.kids[i].id != b.kids[i].id) return a.kids[i].id < b.kids[i].id ? -1 : 1;
    if (a.kids[i].transform != b.kids[i].transform) {
      return a.kids[i].transform < b.kids[i].transform ? -1 : 1;
    }
  }
  return 0;
}

// `kids` in octant order of `mask`, each mapped to its class below; the form
// of the node under transform t.
// `stabBelow[id]` is the stabiliser of class id of the height below (a
// std::vector<uint64_t>, or anything indexed the same way).
template <class Stabs>
void transformed(uint8_t mask, const Ref* kids, const Stabs& stabBelow, int t, NodeForm& out) {
  const Transform tt = Transform::fromIndex(t);
  std::array<Ref, 8> at{};
  int k = 0;
  for (int o = 0; o < 8; ++o) {
    if (!(mask >> o & 1)) continue;
    const Ref r = kids[k++];
    at[static_cast<size_t>(tt.octant(o))] = Ref{
        r.id, normalise(static_cast<uint8_t>(tt.compose(Transform::fromIndex(r.transform)).index()),
                        stabBelow[r.id])};
  }
  out.mask = tt.mask(mask);
  out.count = static_cast<uint8_t>(k);
  int j = 0;
  for (int o = 0; o < 8; ++o) {
    if (out.mask >> o & 1) out.kids[static_cast<size_t>(j++)] = at[static_cast<size_t>(o)];
  }
}

template <class Stabs>
NodeForm canonicalNode(uint8_t mask, const Ref* kids, const Stabs& stabBelow, int transforms) {
  uint8_t best = 0xFF;
  uint64_t candidates = 0;
  for (int t = 0; t < transforms; ++t) {
    const uint8_t m = Transform::fromIndex(t).mask(mask);
    if (m < best) {
      best = m;
      candidates = uint64_t{1} << t;
    } else if (m == best) {
      candidates |= uint64_t{1} << t;
    }
  }
  NodeForm bestForm;
  NodeForm f;
  bool first = true;
  for (uint64_t c = candidates; c != 0; c &= c - 1) {
    const int t = lowestBit(c);
    transformed(mask, kids, stabBelow, t, f);
    const int cmp = first ? -1 : compareForms(f, bestForm);
    if (cmp < 0) {
      bestForm = f;
      bestForm.minimisers = uint64_t{1} << t;
      first = false;
    } else if (cmp == 0) {
      bestForm.minimisers |= uint64_t{1} << t;
    }
  }
  return bestForm;
}

inline uint64_t hashForm(const NodeForm& f) {
  uint64_t h = mix64(f.mask);
  for (int i = 0; i < f.count; ++i) {
    h = mix64(h ^ (uint64_t{f.kids[static_cast<size_t>(i)].id} << 8 |
                   f.kids[static_cast<size_t>(i)].transform));
  }
  return h;
}

}  // namespace lsvdag::detail::compact::forms
