// The records by which the level tables of runs (level_tables.cpp) and of
// ranks (distributed.cpp) find a node's first occurrence: an occurrence of a
// node of height h, keyed by its content, in the run or rank `run` at local id
// `local`. Sorted by key, then (run, local), the first record of each key is
// the node's first occurrence in chunk order.
#pragma once

#include <cstdint>

namespace lsvdag::detail {

// A leaf (height 2).
struct LeafRec {
  uint64_t word;
  uint32_t run;
  uint32_t local;
};
struct LeafLess {
  bool operator()(const LeafRec& a, const LeafRec& b) const {
    if (a.word != b.word) return a.word < b.word;
    if (a.run != b.run) return a.run < b.run;
    return a.local < b.local;
  }
};
inline bool sameKey(const LeafRec& a, const LeafRec& b) { return a.word == b.word; }

// Children are global ids of the height below; unused slots are zero.
struct NodeRec {
  uint32_t mask;
  uint32_t kids[8];
  uint32_t run;
  uint32_t local;
};
struct NodeLess {
  bool operator()(const NodeRec& a, const NodeRec& b) const {
    if (a.mask != b.mask) return a.mask < b.mask;
    for (int i = 0; i < 8; ++i) {
      if (a.kids[i] != b.kids[i]) return a.kids[i] < b.kids[i];
    }
    if (a.run != b.run) return a.run < b.run;
    return a.local < b.local;
  }
};
inline bool sameKey(const NodeRec& a, const NodeRec& b) {
  if (a.mask != b.mask) return false;
  for (int i = 0; i < 8; ++i) {
    if (a.kids[i] != b.kids[i]) return false;
  }
  return true;
}

}  // namespace lsvdag::detail
