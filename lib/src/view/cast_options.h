// What a query's level of detail and a cast's node height mean for a view
// that serves the lods [finestLod, levels]: shared by DagView and the GPU
// host (lib/src/gpu/), so that both answer the same options alike.
#pragma once

#include <algorithm>

#include "lsvdag/dag.h"

namespace lsvdag::detail {

/// The lod a query asks for, as the view answers it: a lod below finestLod
/// counts as finestLod, one above levels as levels.
inline int servedLod(int lod, int finestLod, int levels) {
  return std::clamp(lod, finestLod, levels);
}

/// The lowest height whose nodes a view of finest lod `finestLod` holds.
inline int lowestNodeHeight(int finestLod) { return std::max(kLeafHeight, finestLod + 1); }

/// Whether the hits of a cast at lod H name their node of height g
/// (RayCastOptions::nodeHeight): a height the view holds, at or above H.
inline bool namesNodesOf(int g, int H, int finestLod, int levels) {
  return g >= H && g >= lowestNodeHeight(finestLod) && g <= levels;
}

}  // namespace lsvdag::detail
