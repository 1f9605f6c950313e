#include "builder/distributed.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>

#include "builder/merge_records.h"
#include "core/bits.h"
#include "core/checksum.h"
#include "core/collectives.h"
#include "core/spill_file.h"

namespace lsvdag::detail {
namespace {

constexpr uint32_t kUnset = std::numeric_limits<uint32_t>::max();

// Sends out[j] to rank j; `in` receives what the ranks sent to this one, rank
// by rank. `sent` grows by the bytes that leave this rank.
template <typename T>
Status exchangeRecords(Communicator& comm, std::vector<std::vector<T>>& out, std::vector<T>& in,
                       uint64_t& sent) {
  static_assert(std::is_trivially_copyable_v<T>);
  const size_t n = static_cast<size_t>(comm.size());
  std::vector<uint64_t> counts(n);
  size_t total = 0;
  for (size_t j = 0; j < n; ++j) {
    counts[j] = out[j].size() * sizeof(T);
    total += counts[j];
    if (j != static_cast<size_t>(comm.rank())) sent += counts[j];
  }
  std::vector<uint8_t> send(total);
  size_t at = 0;
  for (size_t j = 0; j < n; ++j) {
    if (counts[j] != 0) std::memcpy(send.data() + at, out[j].data(), counts[j]);
    at += counts[j];
    std::vector<T>().swap(out[j]);
  }
  std::vector<uint8_t> recv;
  std::vector<uint64_t> recvCounts;
  LSVDAG_RETURN_IF_ERROR(comm.exchange(send, counts, recv, recvCounts));
  std::vector<uint8_t>().swap(send);
  uint64_t sum = 0;
  for (uint64_t c : recvCounts) {
    if (c % sizeof(T) != 0) return internalError("a rank sent a partial record");
    sum += c;
  }
  if (recvCounts.size() != n || sum != recv.size()) {
    return internalError("the communicator's exchange returned " + std::to_string(recv.size()) +
                         " bytes in " + std::to_string(recvCounts.size()) + " blocks");
  }
  in.resize(recv.size() / sizeof(T));
  if (!recv.empty()) std::memcpy(in.data(), recv.data(), recv.size());
  return Status::ok();
}

// The owner of an occurrence's key: the rank that finds its first.
uint32_t ownerOf(const LeafRec& r, uint32_t ranks) {
  return static_cast<uint32_t>(xxh64(&r.word, sizeof r.word) % ranks);
}
uint32_t ownerOf(const NodeRec& r, uint32_t ranks) {
  return static_cast<uint32_t>(xxh64(r.kids, sizeof r.kids, r.mask) % ranks);
}

// Sent by an owner to the rank of a first occurrence, once for each
// occurrence of its key: (dupRank, dupLocal) equals firstLocal. The first
// itself comes as its own duplicate.
struct FirstRec {
  uint32_t firstLocal;
  uint32_t dupRank;
  uint32_t dupLocal;
};
// Sent by the rank of a first to the rank of another occurrence: its global id.
struct IdRec {
  uint32_t local;
  uint32_t id;
};
struct ChunkRec {
  uint64_t code;
  uint32_t root;
  uint32_t pad;
};

class RankMerger {
 public:
  RankMerger(Communicator& comm, MergedLevels& local, const RankMergeOptions& options,
             RankMerge& out)
      : comm_(comm),
        local_(local.dag.dag()),
        options_(options),
        out_(out),
        ranks_(static_cast<uint32_t>(comm.size())),
        self_(static_cast<uint32_t>(comm.rank())) {}

  // Merges height h; on entry map_ holds this rank's local -> global ids of
  // height h-1, on return those of height h.
  template <typename Rec, typename Less>
  Status height(int h) {
    const uint32_t count = localCount(h);
    // 1. Each occurrence to the owner of its key.
    std::vector<std::vector<Rec>> occurrences(ranks_);
    std::vector<uint32_t> owner(count);
    std::vector<size_t> owned(ranks_, 0);
    Status s = forEachLocal<Rec>(h, [&](const Rec& r) {
      owner[r.local] = ownerOf(r, ranks_);
      ++owned[owner[r.local]];
      return Status::ok();
    });
    for (uint32_t j = 0; j < ranks_; ++j) occurrences[j].reserve(owned[j]);
    if (s.isOk()) {
      s = forEachLocal<Rec>(h, [&](const Rec& r) {
        occurrences[owner[r.local]].push_back(r);
        return Status::ok();
      });
    }
    std::vector<uint32_t>().swap(owner);
    LSVDAG_RETURN_IF_ERROR(agree(comm_, s));
    std::vector<Rec> received;
    LSVDAG_RETURN_IF_ERROR(exchangeRecords(comm_, occurrences, received, out_.sentBytes));

    // 2. The owner sorts them by key; the first of each key is its first
    // occurrence, which the owner tells its rank about, with the others.
    std::vector<std::vector<FirstRec>> firsts(ranks_);
    s = [&]() -> Status {
      Rec first{};
      bool any = false;
      auto take = [&](const Rec& cur) -> Status {
        if (!any || !sameKey(cur, first)) {
          first = cur;
          any = true;
        }
        if (first.run >= ranks_) return internalError("an occurrence from an unknown rank");
        firsts[first.run].push_back(FirstRec{first.local, cur.run, cur.local});
        return Status::ok();
      };
      const uint64_t bytes = received.size() * sizeof(Rec);
      if (options_.sortBytes == 0 || bytes <= options_.sortBytes) {
        std::sort(received.begin(), received.end(), Less{});
        for (const Rec& r : received) LSVDAG_RETURN_IF_ERROR(take(r));
        return Status::ok();
      }
      // Past its share of the memory limit the sort goes through disk.
      ExternalSorter<Rec, Less> byKey(options_.tmpDir, options_.sortBytes, options_.mergeFanIn,
                                      options_.counters);
      for (const Rec& r : received) LSVDAG_RETURN_IF_ERROR(byKey.add(r));
      std::vector<Rec>().swap(received);
      LSVDAG_RETURN_IF_ERROR(byKey.finish());
      Rec cur{};
      bool have = false;
      while (true) {
        LSVDAG_RETURN_IF_ERROR(byKey.next(cur, have));
        if (!have) return Status::ok();
        LSVDAG_RETURN_IF_ERROR(take(cur));
      }
    }();
    std::vector<Rec>().swap(received);
    LSVDAG_RETURN_IF_ERROR(agree(comm_, s));
    std::vector<FirstRec> mine;
    LSVDAG_RETURN_IF_ERROR(exchangeRecords(comm_, firsts, mine, out_.sentBytes));

    // 3. Global ids: the firsts in (rank, local) order.
    std::vector<uint32_t> ids(count, kUnset);
    std::vector<uint64_t> isFirst((count + 63u) / 64u, 0);
    uint64_t firstCount = 0;
    s = [&]() -> Status {
      for (const FirstRec& f : mine) {
        if (f.firstLocal >= count) return internalError("a first occurrence out of range");
        uint64_t& word = isFirst[f.firstLocal >> 6];
        const uint64_t bit = uint64_t{1} << (f.firstLocal & 63);
        if ((word & bit) == 0) ++firstCount;
        word |= bit;
      }
      return Status::ok();
    }();
    LSVDAG_RETURN_IF_ERROR(agree(comm_, s));
    LSVDAG_ASSIGN_OR_RETURN(const std::vector<uint64_t> counts, gatherValues(comm_, {firstCount}));
    uint64_t base = 0, total = 0;
    for (uint32_t j = 0; j < ranks_; ++j) {
      if (j < self_) base += counts[j];
      total += counts[j];
    }
    if (total > UINT32_MAX - 1) {
      return outOfRange("more than 2^32 nodes of height " + std::to_string(h));
    }
    uint64_t next = base;
    for (uint32_t l = 0; l < count; ++l) {
      if ((isFirst[l >> 6] >> (l & 63)) & 1) ids[l] = static_cast<uint32_t>(next++);
    }
    std::vector<std::vector<IdRec>> tell(ranks_);
    s = [&]() -> Status {
      for (const FirstRec& f : mine) {
        if (f.dupRank == self_ && f.dupLocal == f.firstLocal) continue;
        if (f.dupRank >= ranks_ || f.dupRank <= self_) {
          return internalError("a node's first occurrence is not in the lowest rank holding it");
        }
        tell[f.dupRank].push_back(IdRec{f.dupLocal, ids[f.firstLocal]});
      }
      std::vector<FirstRec>().swap(mine);
      return Status::ok();
    }();
    LSVDAG_RETURN_IF_ERROR(agree(comm_, s));
    std::vector<IdRec> told;
    LSVDAG_RETURN_IF_ERROR(exchangeRecords(comm_, tell, told, out_.sentBytes));
    s = [&]() -> Status {
      for (const IdRec& r : told) {
        if (r.local >= count || ids[r.local] != kUnset)
          return internalError("a global id for an unknown or numbered node");
        ids[r.local] = r.id;
      }
      for (uint32_t id : ids) {
        if (id == kUnset) return internalError("a node of height " + std::to_string(h) + " lost");
      }
      return Status::ok();
    }();
    LSVDAG_RETURN_IF_ERROR(agree(comm_, s));

    // 4. The firsts, in local order, to rank 0, which appends them rank by rank.
    std::vector<uint8_t> data, all;
    std::vector<uint64_t> sizes;
    data.reserve(firstCount * (h == kLeafHeight ? sizeof(uint64_t) : 1 + 8 * sizeof(uint32_t)));
    s = forEachLocal<Rec>(h, [&](const Rec& r) {
      if (((isFirst[r.local >> 6] >> (r.local & 63)) & 1) == 0) return Status::ok();
      if constexpr (std::is_same_v<Rec, LeafRec>) {
        append(data, &r.word, sizeof r.word);
      } else {
        const uint8_t mask = static_cast<uint8_t>(r.mask);
        append(data, &mask, 1);
        append(data, r.kids,
               sizeof(uint32_t) * static_cast<size_t>(popcount8(static_cast<uint8_t>(r.mask))));
      }
      return Status::ok();
    });
    LSVDAG_RETURN_IF_ERROR(agree(comm_, s));
    const auto gatherStart = std::chrono::steady_clock::now();
    if (self_ != 0) out_.sentBytes += data.size();
    LSVDAG_RETURN_IF_ERROR(comm_.gather(0, data, all, sizes));
    std::vector<uint8_t>().swap(data);
    s = self_ == 0 ? appendFirsts(h, all, total) : Status::ok();
    out_.gatherSeconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - gatherStart).count();
    map_.swap(ids);
    freeLocal(h);
    return agree(comm_, s);
  }

  // The chunk roots, mapped to global ids, with their Morton codes, to rank 0.
  Status roots(const std::vector<uint32_t>& chunkRoots, const std::vector<uint64_t>& chunks) {
    std::vector<uint8_t> data, all;
    std::vector<uint64_t> sizes;
    Status s = chunkRoots.size() == chunks.size()
                   ? Status::ok()
                   : internalError("chunk roots and chunk codes differ in number");
    for (size_t i = 0; s.isOk() && i < chunks.size(); ++i) {
      if (chunkRoots[i] >= map_.size()) {
        s = internalError("a chunk root out of range");
        break;
      }
      const ChunkRec c{chunks[i], map_[chunkRoots[i]], 0};
      append(data, &c, sizeof c);
    }
    LSVDAG_RETURN_IF_ERROR(agree(comm_, s));
    if (self_ != 0) out_.sentBytes += data.size();
    LSVDAG_RETURN_IF_ERROR(comm_.gather(0, data, all, sizes));
    if (self_ != 0) return agree(comm_, Status::ok());
    s = Status::ok();
    if (all.size() % sizeof(ChunkRec) != 0) s = internalError("a partial chunk record");
    for (size_t at = 0; s.isOk() && at < all.size(); at += sizeof(ChunkRec)) {
      ChunkRec c;
      std::memcpy(&c, all.data() + at, sizeof c);
      if (!out_.chunks.empty() && c.code <= out_.chunks.back()) {
        s = internalError("ranks' chunks out of Morton order");
        break;
      }
      out_.chunks.push_back(c.code);
      out_.merged.chunkRoots.push_back(c.root);
    }
    return agree(comm_, s);
  }

 private:
  static void append(std::vector<uint8_t>& v, const void* p, size_t n) {
    const size_t at = v.size();
    v.resize(at + n);
    std::memcpy(v.data() + at, p, n);
  }

  uint32_t localCount(int h) const {
    return h == kLeafHeight ? static_cast<uint32_t>(local_.leaves.size())
                            : local_.level(h).nodeCount();
  }

  // fn(record) for each local node of height h, children mapped to global ids.
  template <typename Rec, typename Fn>
  Status forEachLocal(int h, Fn&& fn) const {
    Rec rec{};
    rec.run = self_;
    if constexpr (std::is_same_v<Rec, LeafRec>) {
      for (uint32_t l = 0; l < local_.leaves.size(); ++l) {
        rec.word = local_.leaves[l];
        rec.local = l;
        LSVDAG_RETURN_IF_ERROR(fn(rec));
      }
    } else {
      const InteriorLevel& level = local_.level(h);
      for (uint32_t l = 0; l < level.nodeCount(); ++l) {
        const uint32_t first = level.firstChild[l];
        const uint32_t k = level.firstChild[l + 1] - first;
        rec.mask = level.masks[l];
        for (uint32_t c = 0; c < 8; ++c) {
          if (c >= k) {
            rec.kids[c] = 0;
            continue;
          }
          const uint32_t child = level.children[first + c];
          if (child >= map_.size()) return internalError("a child id out of range");
          rec.kids[c] = map_[child];
        }
        rec.local = l;
        LSVDAG_RETURN_IF_ERROR(fn(rec));
      }
    }
    return Status::ok();
  }

  Status appendFirsts(int h, const std::vector<uint8_t>& all, uint64_t total) {
    Dag& dag = out_.merged.dag.dag();
    size_t at = 0;
    if (h == kLeafHeight) {
      if (all.size() != total * sizeof(uint64_t)) return internalError("leaves lost in the gather");
      dag.leaves.resize(total);
      if (total != 0) std::memcpy(dag.leaves.data(), all.data(), all.size());
      return Status::ok();
    }
    InteriorLevel& level = dag.level(h);
    level.masks.reserve(total);
    level.firstChild.reserve(total + 1);
    level.children.reserve((all.size() - total) / sizeof(uint32_t));
    uint32_t kids[8];
    while (at < all.size()) {
      const uint8_t mask = all[at++];
      const size_t k = static_cast<size_t>(popcount8(mask));
      if (k == 0 || at + k * sizeof(uint32_t) > all.size())
        return internalError("a node cut in the gather");
      std::memcpy(kids, all.data() + at, k * sizeof(uint32_t));
      at += k * sizeof(uint32_t);
      level.append(mask, kids);
    }
    if (level.nodeCount() != total) return internalError("nodes lost in the gather");
    return Status::ok();
  }

  // Height h of the local tables is no longer needed.
  void freeLocal(int h) {
    if (h == kLeafHeight) {
      std::vector<uint64_t>().swap(local_.leaves);
    } else {
      local_.level(h) = InteriorLevel{};
    }
  }

  Communicator& comm_;
  Dag& local_;
  const RankMergeOptions& options_;
  RankMerge& out_;
  uint32_t ranks_, self_;
  std::vector<uint32_t> map_;
};

}  // namespace

Result<RankMerge> mergeAcrossRanks(Communicator& comm, MergedLevels local,
                                   const std::vector<uint64_t>& chunks, int levels, int chunkLevels,
                                   const RankMergeOptions& options) {
  RankMerge out;
  if (comm.rank() == 0) out.merged.dag.reset(levels);
  RankMerger merger(comm, local, options, out);
  LSVDAG_RETURN_IF_ERROR((merger.height<LeafRec, LeafLess>(kLeafHeight)));
  for (int h = kLeafHeight + 1; h <= chunkLevels; ++h) {
    LSVDAG_RETURN_IF_ERROR((merger.height<NodeRec, NodeLess>(h)));
  }
  LSVDAG_RETURN_IF_ERROR(merger.roots(local.chunkRoots, chunks));
  return out;
}

}  // namespace lsvdag::detail
