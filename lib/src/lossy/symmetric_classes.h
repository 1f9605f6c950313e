// Merges up to a transform (docs/lossy-pass.md §18): the rate-distortion
// method run over the classes of subtrees equal up to a symmetry of the cube,
// the nodes the symmetric encodings store. A member is a class, its ERC the
// sum over its nodes', its saving counted over the classes; a target is a
// class turned by the transform that brings it nearest.
#pragma once

#include <cstdint>
#include <vector>

#include "dag/reduce.h"
#include "format/compact/symmetry.h"
#include "lsvdag/dag.h"

namespace lsvdag::detail {

/// A canonical Dag's classes up to symmetry.
struct SymmetricClasses {
  compact::RefDag ref;  // the classes, child references with their transforms
  /// The classes as a Dag: class ids, masks and leaf words of the stored
  /// nodes, child references without their transforms. Its structure (who
  /// references whom, how often) is the symmetric DAG's; its voxels are not
  /// the scene's.
  Dag quotient;
  /// The quotient's effective reference counts: a class's is the sum of
  /// its nodes' in the input.
  std::vector<std::vector<uint64_t>> erc;
  /// Per height 2 .. levels, per node of the input: its class and the
  /// transform that turns the stored node into it.
  std::vector<std::vector<compact::Ref>> classOf;
};

/// The classes of `dag` (canonical, not empty) under the 48 symmetries of
/// the cube, or the 8 reflections only.
SymmetricClasses symmetricClasses(const Dag& dag, bool reflectionsOnly, int threads);

/// The scene with every reference to class c of height h (rewire[h] not
/// empty and rewire[h][c] != c) turned into one to class rewire[h][c] with
/// transforms[h][c] applied inside the reference: reduced, canonical.
Dag applyClassRewire(const SymmetricClasses& classes, const Rewire& rewire,
                     const std::vector<std::vector<uint8_t>>& transforms);

}  // namespace lsvdag::detail
