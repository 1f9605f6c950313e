// The lossy pass across ranks (LossyOptions::communicator,
// docs/distributed.md): rank 0's Dag on every rank, and the split of a
// height's work into contiguous shares, one per rank, of about equal cost.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "lsvdag/communicator.h"
#include "lsvdag/dag.h"
#include "lsvdag/status.h"

namespace lsvdag::detail {

/// This rank's part of a height's work: one share of `ranks`.
struct Share {
  int rank = 0;
  int ranks = 1;
  bool whole() const { return ranks <= 1; }
};

/// The items [begin, end) of share `s` when items 0..n-1 are split in order
/// into s.ranks runs of equal count (to one item).
inline std::pair<size_t, size_t> equalShare(size_t n, Share s) {
  if (s.whole()) return {0, n};
  auto at = [&](int j) {
    return static_cast<size_t>(static_cast<uint64_t>(n) * static_cast<uint64_t>(j) /
                               static_cast<uint64_t>(s.ranks));
  };
  return {at(s.rank), at(s.rank + 1)};
}

/// The items [begin, end) of share `s` when items 0..n-1, of cost
/// `cost(i)`, are split in order into s.ranks runs of about equal cost
/// (by count where every cost is 0). The runs cover 0..n-1 and depend
/// only on (the costs, s.ranks).
template <typename Cost>
std::pair<size_t, size_t> shareOfItems(size_t n, Share s, const Cost& cost) {
  if (s.whole()) return {0, n};
  __extension__ typedef unsigned __int128 Uint128;
  Uint128 total = 0;
  for (size_t i = 0; i < n; ++i) total += cost(i);
  if (total == 0) return equalShare(n, s);
  const uint64_t ranks = static_cast<uint64_t>(s.ranks), me = static_cast<uint64_t>(s.rank);
  // Item i goes to the share its cost so far falls in.
  auto owner = [&](Uint128 before) -> uint64_t {
    const Uint128 o = before * ranks / total;
    return static_cast<uint64_t>(o < ranks ? o : ranks - 1);
  };
  size_t begin = n, end = n;
  Uint128 before = 0;
  for (size_t i = 0; i < n; ++i) {
    const uint64_t o = owner(before);
    if (o == me && begin == n) begin = i;
    if (o > me) {
      end = i;
      break;
    }
    before += cost(i);
  }
  return {begin == n ? end : begin, end};
}

/// Rank 0's `dag` on every rank: rank 0 keeps it where it is, the others
/// receive it in `copy` (their `dag` is not read). Array by array, so
/// beside the Dag a rank holds the bytes of one array at a time (rank 0
/// twice: packed, and as the broadcast returns them). `sent` grows by what
/// leaves this rank.
Status shareDag(Communicator& comm, const Dag& dag, Dag& copy, uint64_t& sent);

}  // namespace lsvdag::detail
