// The compact encodings' decoder (format/compact/layout.h): XNOD bytes,
// untrusted, into a RefDag, checking every field (format-spec §12.1).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "format/compact/layout.h"
#include "format/compact/symmetry.h"
#include "lsvdag/encoding.h"
#include "lsvdag/status.h"

namespace lsvdag::detail::compact {

/// Decodes the node bytes of a scene of `levels` levels whose level table
/// `rows` (top-down, checked against the section's length) places each
/// height. `at(byte)` names a position in the section for messages.
/// `cross`, when not null, holds the entries of the XCRL section
/// (checkCross()) of a file merged across levels; `crossAt` names its
/// positions. Sets `*transforms` to whether the pointers carry transforms
/// (radix 48). Fails with kCorruptFile naming the first defect.
Status decodeNodes(const uint8_t* bytes, int levels, const std::vector<LevelInfo>& rows,
                   const std::function<std::string(uint64_t)>& at, const CrossEntries* cross,
                   const std::function<std::string(uint64_t)>& crossAt, RefDag& out,
                   bool* transforms);

/// Checks the layout of an XCRL section of `size` bytes for a scene of
/// `levels` levels (its head, one count per height from the root down to 3,
/// as many entries as they add up to, each height's ascending) and places
/// its entries; `at` names positions. Fails with kCorruptFile naming the
/// first defect. decodeNodes() checks the entries against the nodes; a view
/// checks each as it follows it.
Status checkCross(const uint8_t* bytes, uint64_t size, int levels,
                  const std::function<std::string(uint64_t)>& at, CrossEntries* out);

}  // namespace lsvdag::detail::compact
