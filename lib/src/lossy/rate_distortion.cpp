// The rate-distortion method (docs/lossy-pass.md §16).
//
// A *member* is a node of height 2 .. L-1 with ERC <= R; its *targets* are the
// nodes of its height, of any ERC, whose subtree differs from it in at most
// m(h) voxels and has the same topology (up to the freedom that
// `looseTopology` gives the lowest heights). Each member keeps its nearest
// targets. Replacing a member saves the bytes that become unreachable (the
// member and the descendants all of whose occurrences lie inside it) and
// changes ERC(member) · d voxels; its *gain* is the quotient.
//
// A selection at gain g visits the heights top down and takes, at each, the
// merges of gain >= g, best first, under three rules:
//   - a target is never changed: nothing at or below a target becomes a member;
//   - a member is never a target, and what only a member reaches is gone
//     (neither member nor target);
//   - (implied by top-down order) a merge's region is never changed again
//     from above, since every height above is already done.
// So the changed regions are disjoint and every target is its input subtree:
// the voxels changed are at most the sum of ERC · d (less where a member's
// occurrence lies inside another member's region, which ERC <= 1 rules out),
// and no saving changes while the selection runs, since nothing below the
// current height is a target yet.
#include "lossy/rate_distortion.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <queue>
#include <string>

#include "core/collectives.h"
#include "core/parallel.h"
#include "lossy/exclusive_bytes.h"
#include "lossy/nearest_targets.h"
#include "lossy/topology_hash.h"

namespace lsvdag::detail {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Across ranks (LossyOptions::communicator) rank 0 runs the method and
// the other ranks serve its target searches: before each height's search,
// rank 0 broadcasts what to search (the difference factor, the height, the
// floor of gains), every rank searches its share of the members, and rank 0
// gathers the lists. The last command says that rank 0 is done, and how.
struct Command {
  uint8_t search = 0;  // 0: done (`code` and the message follow)
  int32_t height = 0;
  double diffFactor = 0;
  double floor = 0;
  uint32_t code = 0;
};

Status broadcastCommand(Communicator& comm, Command& c, std::string& message, uint64_t& sent) {
  std::vector<uint8_t> bytes;
  if (comm.rank() == 0) {
    bytes.resize(sizeof c + message.size());
    std::memcpy(bytes.data(), &c, sizeof c);
    if (!message.empty()) std::memcpy(bytes.data() + sizeof c, message.data(), message.size());
  }
  LSVDAG_RETURN_IF_ERROR(broadcastFromRoot(comm, bytes, sent));
  if (bytes.size() < sizeof c) return internalError("rank 0 sent a partial command");
  std::memcpy(&c, bytes.data(), sizeof c);
  message.assign(reinterpret_cast<const char*>(bytes.data() + sizeof c), bytes.size() - sizeof c);
  return Status::ok();
}

// One share's plain lists (and their savings, where the share computed
// them) as bytes, and back onto the end of the lists of the shares before.
std::vector<uint8_t> packLists(const HeightLists& hl) {
  std::vector<uint8_t> out;
  appendArray(out, std::vector<uint64_t>{hl.members.size(), hl.near.size(), hl.saving.size(),
                                         hl.comparisons});
  appendArray(out, hl.members);
  std::vector<uint32_t> node(hl.near.size());
  std::vector<uint16_t> distance(hl.near.size());
  for (size_t k = 0; k < hl.near.size(); ++k) {
    node[k] = hl.near[k].node;
    distance[k] = static_cast<uint16_t>(hl.near[k].distance);
  }
  appendArray(out, hl.first);
  appendArray(out, node);
  appendArray(out, distance);
  appendArray(out, hl.saving);
  return out;
}

Status unpackLists(const uint8_t* data, size_t size, HeightLists& hl) {
  ArrayReader r(data, size);
  std::vector<uint64_t> head;
  std::vector<uint32_t> members, first, node;
  std::vector<uint16_t> distance;
  std::vector<uint64_t> saving;
  if (!r.read(head, 4) || !r.read(members, head[0]) || !r.read(first, head[0] + 1) ||
      !r.read(node, head[1]) || !r.read(distance, head[1]) || !r.read(saving, head[2]) ||
      !r.done() || first.back() != node.size())
    return internalError("a rank sent partial target lists");
  const uint32_t base = hl.first.back();
  hl.members.insert(hl.members.end(), members.begin(), members.end());
  for (size_t i = 1; i < first.size(); ++i) hl.first.push_back(base + first[i]);
  for (size_t k = 0; k < node.size(); ++k) hl.near.push_back({node[k], distance[k]});
  hl.saving.insert(hl.saving.end(), saving.begin(), saving.end());
  hl.comparisons += head[3];
  return Status::ok();
}

// Each rank computed `values` for its range only: every range onto every
// rank (`everyRank`), or onto rank 0 alone.
Status shareRanges(Communicator& comm, std::vector<uint32_t>& values, bool everyRank,
                   uint64_t& sent) {
  const size_t n = values.size();
  const int ranks = comm.size(), me = comm.rank();
  const auto [begin, end] = equalShare(n, {me, ranks});
  std::vector<uint8_t> mine((end - begin) * sizeof(uint32_t)), all;
  if (!mine.empty()) std::memcpy(mine.data(), values.data() + begin, mine.size());
  std::vector<uint64_t> counts;
  if (everyRank) {
    LSVDAG_RETURN_IF_ERROR(comm.allGather(mine, all, counts));
    sent += mine.size() * static_cast<uint64_t>(ranks - 1);
  } else {
    LSVDAG_RETURN_IF_ERROR(comm.gather(0, mine, all, counts));
    if (me != 0) {
      sent += mine.size();
      return Status::ok();
    }
  }
  if (counts.size() != static_cast<size_t>(ranks))
    return internalError("the ranks sent the wrong number of ranges");
  size_t at = 0;
  for (int j = 0; j < ranks; ++j) {
    const auto [b, e] = equalShare(n, {j, ranks});
    const size_t bytes = (e - b) * sizeof(uint32_t);
    if (counts[static_cast<size_t>(j)] != bytes || at + bytes > all.size())
      return internalError("rank " + std::to_string(j) + " sent a partial range");
    if (bytes != 0) std::memcpy(values.data() + b, all.data() + at, bytes);
    at += bytes;
  }
  return Status::ok();
}

enum : uint8_t {
  kNoMember = 1,    // may not be replaced
  kNoTarget = 2,    // may not be a target
  kDownClosed = 4,  // this node and everything below it: kNoMember
  kIsTarget = 8,    // the target of a merge taken
};

}  // namespace

struct RateDistortion::Impl {
  // The target search runs over `plain`; members, savings and the selection
  // over `dag`: the same Dag, or with classes their quotient.
  const Dag& plain;
  const std::vector<std::vector<uint64_t>>& plainErc;
  const SymmetricClasses* classes;
  const Dag& dag;
  const std::vector<std::vector<uint64_t>>& erc;
  const LossyOptions& options;
  double diffFactor;
  uint64_t maxRefCount;
  int threads;
  bool keepLists;
  int freedom;
  std::vector<std::vector<uint32_t>> hashes;  // grouping hash per height >= 3
  std::vector<HeightLists> lists;             // with keepLists, per height
  std::vector<std::vector<uint8_t>> flags;
  bool prepared = false;
  bool release = false;  // releaseAsItGoes()
  std::vector<std::vector<uint64_t>>* releasable = nullptr;
  double maxGain = 0;  // of every height's lists computed so far
  // Across ranks: the communicator (null in one process), the bytes this
  // rank sent, and this rank's share of each search.
  Communicator* comm = nullptr;
  uint64_t* sent = nullptr;
  Share share;
  void acrossRanks(Communicator& c, uint64_t& s) {
    comm = &c;
    sent = &s;
    share = {c.rank(), c.size()};
  }

  Impl(const Dag& d, const std::vector<std::vector<uint64_t>>& e, const LossyOptions& o, double p,
       uint64_t r, int t, bool k, const SymmetricClasses* c)
      : plain(d),
        plainErc(e),
        classes(c),
        dag(c ? c->quotient : d),
        erc(c ? c->erc : e),
        options(o),
        diffFactor(p),
        maxRefCount(r),
        threads(t),
        keepLists(k),
        freedom(std::clamp(o.looseTopology, 0, 2)) {}

  bool progress(uint64_t done, uint64_t total) const {
    return !options.progress || options.progress({"lossy", done, total});
  }
  // Progress once height h (walked from the top down) is done, in nodes:
  // the heights with the most nodes take the longest.
  bool heightDone(int h) const {
    uint64_t done = 0, total = 0;
    for (int k = kLeafHeight; k < dag.levels; ++k) {
      total += dag.nodeCount(k);
      if (k >= h) done += dag.nodeCount(k);
    }
    return progress(done, total);
  }

  // The structure freedom at height h: height 3 is grouped by its exact
  // topology, height 4 at most by structure down to height 3.
  int freedomAt(int h) const { return h <= 3 ? 0 : h == 4 ? std::min(freedom, 1) : freedom; }

  void computeHashes() {
    // Up to three hash chains bottom up: exact topology; blind to 2³ blocks;
    // blind to leaves too. Each height groups by the one its freedom allows,
    // and a chain is followed only as high as some height uses it.
    hashes.assign(static_cast<size_t>(plain.levels) + 1, {});
    const int top = plain.levels - 1;
    const int exactTop = freedom == 0 ? top : 3, blind1Top = freedom == 1 ? top : 4;
    std::vector<uint64_t> exact, blind1, blind2, up;
    exact = topologyHashesAt(plain, kLeafHeight, {});
    if (freedom >= 1) blind1.assign(plain.leaves.size(), 0x9e3779b97f4a7c15ULL);
    for (int h = 3; h <= top; ++h) {
      const int f = freedomAt(h);
      if (h <= exactTop) {
        up = topologyHashesAt(plain, h, exact);
        exact.swap(up);
      }
      if (freedom >= 1 && h <= blind1Top) {
        up = topologyHashesAt(plain, h, blind1);
        blind1.swap(up);
      }
      if (freedom == 2 && h >= 3) {
        if (h == 3) {
          blind2.assign(plain.nodeCount(3), 0x51ed270b27d4eb4fULL);
        } else {
          up = topologyHashesAt(plain, h, blind2);
          blind2.swap(up);
        }
      }
      const std::vector<uint64_t>& use = f == 0 ? exact : f == 1 ? blind1 : blind2;
      std::vector<uint32_t>& out = hashes[static_cast<size_t>(h)];
      out.resize(use.size());
      for (size_t i = 0; i < use.size(); ++i) out[i] = static_cast<uint32_t>(use[i] >> 32);
    }
  }

  // The lists of a search from every node of each member class, over
  // classes: a target is the class of a node found, turned by the transform
  // that makes it that node as seen from the member's stored node; each
  // class keeps its nearest (class, transform) pairs, those in its own class
  // left out.
  void toClasses(int h, HeightLists& hl) const {
    const std::vector<compact::Ref>& of = classes->classOf[static_cast<size_t>(h)];
    struct Entry {
      uint32_t member, distance, target;
      uint8_t transform;
    };
    std::vector<Entry> all;
    all.reserve(hl.near.size());
    for (size_t i = 0; i < hl.members.size(); ++i) {
      const compact::Ref member = of[hl.members[i]];
      const NodeTransform back = NodeTransform::fromIndex(member.transform).inverse();
      for (uint32_t k = hl.first[i]; k < hl.first[i + 1]; ++k) {
        const compact::Ref target = of[hl.near[k].node];
        if (target.id == member.id) continue;
        all.push_back({member.id, hl.near[k].distance, target.id,
                       static_cast<uint8_t>(
                           back.compose(NodeTransform::fromIndex(target.transform)).index())});
      }
    }
    std::sort(all.begin(), all.end(), [](const Entry& a, const Entry& b) {
      if (a.member != b.member) return a.member < b.member;
      if (a.distance != b.distance) return a.distance < b.distance;
      if (a.target != b.target) return a.target < b.target;
      return a.transform < b.transform;
    });
    HeightLists out;
    out.comparisons = hl.comparisons;
    hl = HeightLists{};
    constexpr uint32_t kKeep = 8;
    for (size_t i = 0; i < all.size();) {
      size_t j = i;
      uint32_t kept = 0;
      for (; j < all.size() && all[j].member == all[i].member; ++j) {
        if (kept == kKeep) continue;
        if (j > i && all[j].target == all[j - 1].target && all[j].transform == all[j - 1].transform)
          continue;
        out.near.push_back({all[j].target, all[j].distance});
        out.transform.push_back(all[j].transform);
        ++kept;
      }
      out.members.push_back(all[i].member);
      out.first.push_back(static_cast<uint32_t>(out.near.size()));
      i = j;
    }
    hl = std::move(out);
  }

  // Height h's members and their targets. With `floor` > 0 only the targets
  // of gain >= floor are of use, so a member searches only as far as that
  // allows (and not at all when even distance 1 falls short): the same
  // selections at gains >= floor, for less work.
  // Across ranks rank 0 first says what to search; the other ranks return
  // empty lists once they have sent their share's.
  Result<HeightLists> computeLists(int h, double floor) {
    const auto t0 = Clock::now();
    HeightLists hl;
    if (comm && comm->rank() == 0) {
      Command c{1, h, diffFactor, floor, 0};
      std::string none;
      LSVDAG_RETURN_IF_ERROR(broadcastCommand(*comm, c, none, *sent));
    }
    const std::vector<uint64_t>& e = erc[static_cast<size_t>(h)];
    const uint64_t m = std::min<uint64_t>(similarityThreshold(h, diffFactor), kMaxReach);
    // Savings before any merge: no target lies below this height yet when
    // a selection reaches it, so they hold for every selection. Below height
    // 5 nearly every node is a member and a saving costs a few lookups, so
    // they come first and bound the search; higher up, walking a subtree
    // costs more than searching, and only members with targets need one.
    const uint32_t n = dag.nodeCount(h);
    const bool first = floor > 0 && h <= 4;
    // At heights <= 4 a saving is at most 73 nodes' bytes: 32 bits hold it.
    std::vector<uint32_t> saving(first ? n : 0, 0);
    std::vector<uint32_t> reach(n, 0);
    // Across ranks the savings, most of a low height's work, are split: each
    // rank bounds the reach of its range of nodes, and the ranks exchange them.
    const bool split = comm && first;
    const std::pair<size_t, size_t> range = equalShare(n, split ? share : Share{});
    const size_t from = range.first, to = range.second;
    parallelBlocks(to - from, 1024, threads, [&](size_t b0, size_t b1) {
      ExclusiveWalk w;
      for (size_t x = from + b0; x < from + b1; ++x) {
        if (e[x] > maxRefCount) continue;
        reach[x] = static_cast<uint32_t>(m);
        if (!first) continue;
        saving[x] = static_cast<uint32_t>(
            exclusiveBytes(dag, erc, h, static_cast<uint32_t>(x), w, nullptr));
        // Only d <= saving / (ERC · floor) can be taken; one more for rounding.
        const double most = static_cast<double>(saving[x]) / (static_cast<double>(e[x]) * floor);
        if (most < 1 - 1e-9) {
          reach[x] = 0;
        } else if (most < static_cast<double>(m)) {
          reach[x] = static_cast<uint32_t>(std::min<uint64_t>(static_cast<uint64_t>(most) + 1, m));
        }
      }
    });
    if (split) {
      LSVDAG_RETURN_IF_ERROR(shareRanges(*comm, reach, true, *sent));
      LSVDAG_RETURN_IF_ERROR(shareRanges(*comm, saving, false, *sent));  // rank 0 ranks by them
    }
    if (classes) {
      // A class searches from each of its nodes.
      const std::vector<compact::Ref>& of = classes->classOf[static_cast<size_t>(h)];
      std::vector<uint32_t> fromEach(of.size(), 0);
      for (size_t x = 0; x < of.size(); ++x) fromEach[x] = reach[of[x].id];
      reach.swap(fromEach);
    }
    const std::vector<uint64_t>& pe = plainErc[static_cast<size_t>(h)];
    if (h == kLeafHeight) {
      leafTargets(plain, pe, reach, freedom, threads, hl, share);
    } else {
      interiorTargets(plain, h, hashes[static_cast<size_t>(h)], pe, reach, m, freedomAt(h), threads,
                      hl, share);
    }
    std::vector<uint32_t>().swap(reach);
    // The savings of members found: by the share that found them, unless
    // the members are to become classes first.
    auto walkSavings = [&]() {
      hl.saving.resize(hl.members.size());
      parallelBlocks(hl.members.size(), 256, threads, [&](size_t begin, size_t end) {
        ExclusiveWalk w;
        for (size_t i = begin; i < end; ++i)
          hl.saving[i] = exclusiveBytes(dag, erc, h, hl.members[i], w, nullptr);
      });
    };
    const bool walked = !classes && !first;
    if (walked) walkSavings();
    if (comm) {
      std::vector<uint8_t> mine = packLists(hl), all;
      std::vector<uint64_t> counts;
      LSVDAG_RETURN_IF_ERROR(comm->gather(0, mine, all, counts));
      if (comm->rank() != 0) {
        *sent += mine.size();
        return HeightLists{};
      }
      hl = HeightLists{};
      size_t at = 0;
      for (uint64_t c : counts) {
        if (c > all.size() - at) return internalError("a rank sent partial target lists");
        LSVDAG_RETURN_IF_ERROR(unpackLists(all.data() + at, c, hl));
        at += c;
      }
    }
    if (classes) toClasses(h, hl);
    if (first) {
      hl.saving.resize(hl.members.size());
      for (size_t i = 0; i < hl.members.size(); ++i) hl.saving[i] = saving[hl.members[i]];
    } else if (!walked) {
      walkSavings();
    }
    std::vector<double> gain(hl.members.size());
    for (size_t i = 0; i < hl.members.size(); ++i)
      gain[i] = static_cast<double>(hl.saving[i]) /
                (static_cast<double>(e[hl.members[i]]) * hl.near[hl.first[i]].distance);
    for (double g : gain) maxGain = std::max(maxGain, g);
    // A member below `floor` with its nearest target is never taken (its
    // other targets give less): left out of the order.
    hl.order.clear();
    for (uint32_t i = 0; i < hl.members.size(); ++i) {
      if (gain[i] >= floor) hl.order.push_back(i);
    }
    std::sort(hl.order.begin(), hl.order.end(), [&](uint32_t a, uint32_t b) {
      return gain[a] != gain[b] ? gain[a] > gain[b] : hl.members[a] < hl.members[b];
    });
    hl.seconds = secondsSince(t0);
    return hl;
  }
};

RateDistortion::RateDistortion(const Dag& dag, const std::vector<std::vector<uint64_t>>& erc,
                               const LossyOptions& options, double diffFactor, uint64_t maxRefCount,
                               int threads, bool keepLists, const SymmetricClasses* classes)
    : impl_(std::make_unique<Impl>(dag, erc, options, diffFactor, maxRefCount, threads, keepLists,
                                   classes)) {}

RateDistortion::~RateDistortion() = default;

Status RateDistortion::prepare() {
  Impl& s = *impl_;
  if (s.prepared) return Status::ok();
  s.computeHashes();
  if (s.keepLists) {
    const int top = s.dag.levels - 1;
    s.lists.resize(static_cast<size_t>(s.dag.levels));
    for (int h = top; h >= kLeafHeight; --h) {
      LSVDAG_ASSIGN_OR_RETURN(s.lists[static_cast<size_t>(h)], s.computeLists(h, 0));
      if (!s.heightDone(h)) return cancelled("the lossy pass was cancelled");
    }
  }
  s.prepared = true;
  return Status::ok();
}

double RateDistortion::maxGain() const { return impl_->maxGain; }

void RateDistortion::acrossRanks(Communicator& comm, uint64_t& sent) {
  impl_->acrossRanks(comm, sent);
}

Status RateDistortion::serve(const Dag& dag, const std::vector<std::vector<uint64_t>>& erc,
                             const LossyOptions& options, uint64_t maxRefCount, int threads,
                             const SymmetricClasses* classes, Communicator& comm, uint64_t& sent) {
  // The hashes do not depend on the difference factor: computed once for
  // every search that follows.
  std::unique_ptr<Impl> s;
  for (;;) {
    Command c;
    std::string message;
    LSVDAG_RETURN_IF_ERROR(broadcastCommand(comm, c, message, sent));
    if (!c.search) {
      if (c.code == 0) return Status::ok();
      return Status(static_cast<StatusCode>(c.code), "rank 0: " + message);
    }
    if (!s) {
      s = std::make_unique<Impl>(dag, erc, options, c.diffFactor, maxRefCount, threads, false,
                                 classes);
      s->acrossRanks(comm, sent);
      s->computeHashes();
    }
    s->diffFactor = c.diffFactor;
    LSVDAG_RETURN_IF_ERROR(s->computeLists(c.height, c.floor).status());
  }
}

Status RateDistortion::finish(Communicator& comm, const Status& status, uint64_t& sent) {
  Command c;
  c.code = static_cast<uint32_t>(status.code());
  std::string message = status.message();
  LSVDAG_RETURN_IF_ERROR(broadcastCommand(comm, c, message, sent));
  return status.isOk() ? status : Status(status.code(), "rank 0: " + status.message());
}

void RateDistortion::releaseAsItGoes(std::vector<std::vector<uint64_t>>* erc) {
  impl_->release = true;
  impl_->releasable = erc;
}

Result<RateDistortionSelection> RateDistortion::select(double gain, double tieGain,
                                                       uint64_t tieBudget, uint64_t cap) {
  tieGain = std::min(tieGain, gain);
  uint64_t tieUsed = 0;
  LSVDAG_RETURN_IF_ERROR(prepare());
  Impl& s = *impl_;
  const Dag& dag = s.dag;
  const int top = dag.levels - 1;
  RateDistortionSelection sel;
  sel.rewire.resize(static_cast<size_t>(dag.levels));
  if (s.classes) sel.transforms.resize(static_cast<size_t>(dag.levels));
  sel.heights.resize(static_cast<size_t>(std::max(top - 1, 0)));
  s.flags.resize(static_cast<size_t>(dag.levels) + 1);
  for (int h = kLeafHeight; h <= dag.levels; ++h)
    s.flags[static_cast<size_t>(h)].assign(dag.nodeCount(h), 0);
  ExclusiveWalk walk;
  std::vector<std::pair<int, uint32_t>> stack;
  struct Queued {
    double gain;
    uint32_t node;
    uint32_t index;  // into the height's members
    uint32_t near;   // which of its targets
  };
  // Best first: the larger gain, then the lower node id.
  auto worse = [](const Queued& a, const Queued& b) {
    return a.gain != b.gain ? a.gain < b.gain : a.node > b.node;
  };
  for (int h = top; h >= kLeafHeight; --h) {
    HeightLists computed;
    if (!s.keepLists) {
      LSVDAG_ASSIGN_OR_RETURN(computed, s.computeLists(h, tieGain));
    }
    const HeightLists& hl = s.keepLists ? s.lists[static_cast<size_t>(h)] : computed;
    LossyHeightStats& hr = sel.heights[static_cast<size_t>(h - kLeafHeight)];
    hr.height = h;
    hr.nodes = dag.nodeCount(h);
    hr.candidates = hl.members.size();
    hr.comparisons = hl.comparisons;
    hr.edges = hl.near.size();
    hr.similaritySeconds = hl.seconds;
    const auto t0 = Clock::now();
    const std::vector<uint64_t>& e = s.erc[static_cast<size_t>(h)];
    std::vector<uint8_t>& f = s.flags[static_cast<size_t>(h)];
    auto gainOf = [&](uint32_t i, uint32_t k) {
      return static_cast<double>(hl.saving[i]) /
             (static_cast<double>(e[hl.members[i]]) * hl.near[hl.first[i] + k].distance);
    };
    // Members in the order of their gain with their nearest target; one that
    // finds that target taken goes back into the queue with its next one.
    std::priority_queue<Queued, std::vector<Queued>, decltype(worse)> requeued(worse);
    size_t next = 0;
    for (;;) {
      Queued q;
      const bool haveNext = next < hl.order.size();
      const Queued fresh = haveNext ? Queued{gainOf(hl.order[next], 0), hl.members[hl.order[next]],
                                             hl.order[next], 0}
                                    : Queued{0, 0, 0, 0};
      if (!requeued.empty() && (!haveNext || worse(fresh, requeued.top()))) {
        q = requeued.top();
        requeued.pop();
      } else if (haveNext) {
        q = fresh;
        ++next;
      } else {
        break;
      }
      if (q.gain < tieGain) break;
      const uint32_t x = hl.members[q.index];
      if (f[x] & kNoMember) continue;
      const uint32_t end = hl.first[q.index + 1] - hl.first[q.index];
      uint32_t k = q.near;
      while (k < end && (f[hl.near[hl.first[q.index] + k].node] & kNoTarget)) ++k;
      if (k == end) continue;
      if (k != q.near) {
        const double g = gainOf(q.index, k);
        if (g >= tieGain) requeued.push({g, q.node, q.index, k});
        continue;
      }
      const Near t = hl.near[hl.first[q.index] + k];
      // ERC · d, saturating (ERC < 2^55 and d < 2^32, but their product need not fit).
      const uint64_t cost = e[x] > UINT64_MAX / t.distance ? UINT64_MAX : e[x] * t.distance;
      const bool tie = q.gain < gain;
      if (cost > cap - sel.voxelsBound || (tie && cost > tieBudget - tieUsed)) continue;
      if (tie) tieUsed += cost;
      exclusiveBytes(dag, s.erc, h, x, walk, &s.flags, kIsTarget, kNoMember | kNoTarget);
      f[x] |= kNoMember | kNoTarget;
      f[t.node] |= kIsTarget | kNoMember;
      // Nothing at or below the target may change.
      if (!(f[t.node] & kDownClosed)) {
        f[t.node] |= kDownClosed;
        stack.assign(1, {h, t.node});
        while (!stack.empty()) {
          const auto [k2, id] = stack.back();
          stack.pop_back();
          if (k2 <= kLeafHeight) continue;
          const InteriorLevel& l = dag.level(k2);
          std::vector<uint8_t>& fb = s.flags[static_cast<size_t>(k2 - 1)];
          for (uint32_t c = l.firstChild[id]; c < l.firstChild[id + 1]; ++c) {
            const uint32_t child = l.children[c];
            if (fb[child] & kDownClosed) continue;
            fb[child] |= kDownClosed | kNoMember;
            stack.push_back({k2 - 1, child});
          }
        }
      }
      std::vector<uint32_t>& map = sel.rewire[static_cast<size_t>(h)];
      if (map.empty()) {
        map.resize(dag.nodeCount(h));
        for (uint32_t i = 0; i < map.size(); ++i) map[i] = i;
      }
      map[x] = t.node;
      if (s.classes) {
        std::vector<uint8_t>& turn = sel.transforms[static_cast<size_t>(h)];
        if (turn.empty()) turn.resize(dag.nodeCount(h), 0);
        turn[x] = hl.transform[hl.first[q.index] + k];
      }
      ++hr.replaced;
      hr.voxelsChanged += cost;
      ++sel.merges;
      sel.voxelsBound = cost > UINT64_MAX - sel.voxelsBound ? UINT64_MAX : sel.voxelsBound + cost;
      sel.bytesSaved += hl.saving[q.index];
    }
    hr.clusteringSeconds = secondsSince(t0);
    if (s.release) {
      // Nothing reads this height's hashes, flags or (plain) reference counts
      // again: the heights below look only further down.
      const size_t hh = static_cast<size_t>(h);
      std::vector<uint32_t>().swap(s.hashes[hh]);
      std::vector<uint8_t>().swap(s.flags[hh]);
      if (s.releasable) std::vector<uint64_t>().swap((*s.releasable)[hh]);
    }
    if (!s.heightDone(h)) return cancelled("the lossy pass was cancelled");
  }
  return sel;
}

}  // namespace lsvdag::detail
