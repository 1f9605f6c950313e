// What an export to OpenVDB's tree (and from it to NanoVDB) holds, counted on
// the Dag before anything is built: the .vdb and .nvdb exports refuse up
// front a grid past the memory limit (vdb_export.cpp, nanovdb_export.cpp).
#pragma once

#include <string>
#include <vector>

#include "lsvdag/dag.h"

namespace lsvdag::detail {

/// Occurrences in the expanded scene of the nodes of each height h in
/// [3, levels] (index h, of levels + 1; the others 0), counted top-down over
/// the Dag's pointers without expanding it. All 0 for an empty Dag.
std::vector<double> occurrencesPerHeight(const Dag& dag);

/// The nodes of OpenVDB's (and NanoVDB's) 5-4-3 tree holding the scene at
/// level of detail `lod`, from occurrencesPerHeight(): leaves of 8^3 voxels,
/// lower internal nodes of 128^3 and upper of 4096^3, each at least 1 (an
/// index origin that is not a multiple of 128 or 4096 may need more internal
/// nodes: an estimate).
struct VdbTreeNodes {
  double leaves = 0, lower = 0, upper = 0;
};
VdbTreeNodes vdbTreeNodes(const std::vector<double>& occurrences, int lod);

/// The grids whose trees vdbTreeBytes() sizes.
enum class VdbTreeKind { kMask, kBool, kFloat };

/// About the bytes OpenVDB takes for a tree of `n` nodes of that kind: the
/// nodes, a FloatGrid leaf's separately allocated values, and the
/// allocator's bookkeeping.
double vdbTreeBytes(VdbTreeKind kind, const VdbTreeNodes& n);

/// A size for a message: "12 MiB", "1.5 GiB".
std::string approxSizeText(double bytes);

}  // namespace lsvdag::detail
