// What replacing a subtree everywhere saves, in the paper tool's accounting
// (docs/lossy-pass.md §13, §16.3): both methods of the lossy pass rank their
// merges by it.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "lsvdag/dag.h"

namespace lsvdag::detail {

/// One node's bytes in the paper tool's accounting (the one-word nodes of its
/// leaves' 2³ blocks, shared by all leaves, aside).
uint64_t nodePaperBytes(const Dag& dag, int h, uint32_t id);

/// Scratch space of exclusiveBytes(), kept from call to call.
struct ExclusiveWalk {
  std::vector<std::pair<uint32_t, uint64_t>> here, below;
};

/// Bytes that become unreachable when every occurrence of `member` (height h)
/// is replaced: the member and each descendant all of whose occurrences lie
/// inside the member's (`erc` are the effective reference counts). With
/// `flags` (per height, per node), a descendant with a bit of `keep` set
/// stays, and so does what lies only below it; each descendant counted gets
/// the bits of `mark`.
uint64_t exclusiveBytes(const Dag& dag, const std::vector<std::vector<uint64_t>>& erc, int h,
                        uint32_t member, ExclusiveWalk& walk,
                        std::vector<std::vector<uint8_t>>* flags = nullptr, uint8_t keep = 0,
                        uint8_t mark = 0);

}  // namespace lsvdag::detail
