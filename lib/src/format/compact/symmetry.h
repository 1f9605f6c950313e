// The symmetry pass of the compact encodings (format-spec/lsvdag-format.md
// §12.3): a Dag reduced up to the 48 symmetries of the cube, so that subtrees
// equal up to an axis permutation and reflections are stored once and
// referenced through a pointer that carries the transform.
//
// Invariance is exact: each stored node's stabiliser (the transforms that map
// it to itself) is known, and a reference's transform is the smallest index
// among the transforms that give the same subtree, so two subtrees are merged
// exactly when they are equal up to a symmetry, at every height.
#pragma once

#include <cstdint>
#include <vector>

#include "core/node_transform.h"
#include "lsvdag/dag.h"

namespace lsvdag::detail::compact {

/// A reference to a stored node: the subtree it stands for is the stored
/// node `id` with `transform` (a NodeTransform index) applied. With `level`
/// 0 the node is one height down; otherwise (a cross-level reference,
/// cross_level.h) it is the node `id` of height `level`, at least the
/// referring node's own height, truncated to the height one down.
struct Ref {
  uint32_t id = 0;
  uint8_t transform = 0;
  uint8_t level = 0;
  friend bool operator==(Ref a, Ref b) {
    return a.id == b.id && a.transform == b.transform && a.level == b.level;
  }
};

/// One interior height: node i has mask masks[i] and the references
/// children[firstChild[i] .. firstChild[i + 1]), one per set bit, in
/// increasing octant order.
struct RefLevel {
  std::vector<uint8_t> masks;
  std::vector<uint32_t> firstChild{0};
  std::vector<Ref> children;
  uint32_t nodeCount() const { return static_cast<uint32_t>(masks.size()); }
};

/// A Dag whose child pointers carry transforms. The root (the one node of
/// height `levels`) is stored as it is; every other node is the
/// representative of its class.
struct RefDag {
  int levels = 0;
  std::vector<uint64_t> leaves;    // height 2
  std::vector<RefLevel> interior;  // interior[h - 3] holds height h
  RefLevel& level(int h) { return interior[static_cast<size_t>(h - 3)]; }
  const RefLevel& level(int h) const { return interior[static_cast<size_t>(h - 3)]; }
  uint32_t nodeCount(int h) const {
    return h == kLeafHeight ? static_cast<uint32_t>(leaves.size()) : level(h).nodeCount();
  }
};

/// What reduceSymmetric() searches and stores.
struct SymmetryOptions {
  /// Only the 8 reflections (transform indices 0-7, a subgroup), as the paper
  /// tool's .ssvdag files have them; by default all 48 symmetries.
  bool reflectionsOnly = false;
  /// Store each class's first member as it is (the paper tool's choice)
  /// instead of its smallest image.
  bool storeFirstMember = false;
};

/// `dag` (well formed, non-empty) reduced up to the symmetries of `options`.
/// By default the stored representative of a class is its smallest image in
/// the order of compareForms() (symmetry.cpp); classes are numbered per
/// height in the order their first member appears in `dag`, and the result
/// does not depend on the thread count.
RefDag reduceSymmetric(const Dag& dag, int threads = 0, const SymmetryOptions& options = {});
/// The same, also giving each input node's class: (*classOf)[h][i] is the
/// reference (class id, transform) whose subtree node i of height h is, for
/// h in [2, levels] (entries below 2 are left empty).
RefDag reduceSymmetric(const Dag& dag, int threads, const SymmetryOptions& options,
                       std::vector<std::vector<Ref>>* classOf);
/// The same, taking `dag` over: each of its heights is freed once searched,
/// so the input and the result are not both held whole; `dag` is left empty.
RefDag reduceSymmetric(Dag&& dag, int threads = 0, const SymmetryOptions& options = {});

/// The voxel set of a RefDag, expanded into a plain Dag (reduced, canonical).
Dag expand(const RefDag& ref);

}  // namespace lsvdag::detail::compact
