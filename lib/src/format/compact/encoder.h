// The compact encodings' encoder (format/compact/layout.h): a RefDag laid
// out as XNOD bytes with its XLVL rows, in canonical form (format-spec §12.1).
#pragma once

#include <cstdint>
#include <vector>

#include "format/compact/symmetry.h"
#include "lsvdag/encoding.h"
#include "lsvdag/status.h"

namespace lsvdag::detail::compact {

struct EncodedNodes {
  std::vector<LevelInfo> table;  // top-down, in 32-bit words of `bytes`
  std::vector<uint8_t> bytes;    // the node section, a multiple of 4 bytes
  std::vector<uint8_t> cross;    // the XCRL section; empty without cross-level merging
};

/// Whether `encoding` (not kSvdag) carries transforms: symmetric, symmetric-cross.
constexpr bool hasTransforms(NodeEncoding encoding) {
  return encoding == NodeEncoding::kSymmetric || encoding == NodeEncoding::kSymmetricCross;
}
/// Whether `encoding` merges across heights: compact-cross, symmetric-cross.
constexpr bool hasCrossLevel(NodeEncoding encoding) {
  return encoding == NodeEncoding::kCompactCross || encoding == NodeEncoding::kSymmetricCross;
}
/// The compact encoding with these passes.
constexpr NodeEncoding compactEncoding(bool transforms, bool cross) {
  return cross ? (transforms ? NodeEncoding::kSymmetricCross : NodeEncoding::kCompactCross)
               : (transforms ? NodeEncoding::kSymmetric : NodeEncoding::kCompact);
}

/// The canonical XNOD bytes, XLVL rows and (for the cross variants) XCRL
/// bytes of a canonical, non-empty `dag` in `encoding` (not kSvdag): the
/// passes in order, reduceSymmetric() with transforms, mergeAcrossLevels()
/// with cross-level merging, then the pointer compression. Fails with
/// kOutOfRange when a height's nodes take more than 2^32 bytes or the section
/// more than 2^32 words.
Result<EncodedNodes> encodeNodes(const Dag& dag, NodeEncoding encoding, int threads);
/// The same, taking `dag` over: the first pass frees it height by height;
/// `dag` is left empty.
Result<EncodedNodes> encodeNodes(Dag&& dag, NodeEncoding encoding, int threads);

}  // namespace lsvdag::detail::compact
