// The lossy pass (docs/lossy-pass.md): per height, bottom up, a similarity graph
// of the candidates, its islands, Markov clustering, representatives; then
// one rewiring of the lossless Dag, the lossless re-merge and canonical order.
//
// Why the whole pass can compare subtrees of the input Dag: a node whose
// subtree holds a replaced node or a representative is frozen, so every
// candidate's subtree is unchanged. For the same reason the regions that
// merges change are disjoint, and the error of any set of merges is exactly
// the sum over its members of ERC(member) × distance(member, representative).
// The error budget relies on that; the final exact walk checks it.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <optional>
#include <string>
#include <type_traits>
#include <unordered_map>

#include "core/collectives.h"
#include "core/parallel.h"
#include "dag/reduce.h"
#include "dag/sizes.h"
#include "lossy/exclusive_bytes.h"
#include "lossy/islands.h"
#include "lossy/markov_clustering.h"
#include "lossy/ranks.h"
#include "lossy/rate_distortion.h"
#include "lossy/reference_counts.h"
#include "lossy/representatives.h"
#include "lossy/similarity_graph.h"
#include "lossy/subtree_distance.h"
#include "lossy/symmetric_classes.h"
#include "lossy/topology_hash.h"
#include "lsvdag/diff.h"
#include "lsvdag/lossy.h"

namespace lsvdag {

double effectiveDiffFactor(const LossyOptions& options) {
  if (options.diffFactor) return *options.diffFactor;
  return options.method == LossyMethod::kPaper ? 1.0 : 2.0;
}

uint64_t effectiveMaxRefCount(const LossyOptions& options) {
  if (options.maxRefCount) return *options.maxRefCount;
  return options.method == LossyMethod::kPaper ? 1 : 16;
}

uint64_t similarityThreshold(int height, double diffFactor) {
  if (height <= kLeafHeight) return 1;
  const double m = std::round(static_cast<double>(height) * height * diffFactor);
  if (!(m >= 0)) return 0;
  return m >= 1e18 ? uint64_t{1000000000000000000} : static_cast<uint64_t>(m);
}

namespace {

using Clock = std::chrono::steady_clock;
using detail::edgeCount;
using detail::EdgeParts;
using detail::groupEdges;
using detail::Groups;
using detail::leafEdges;
using detail::topologyGroups;
using detail::WeightedEdge;
__extension__ typedef unsigned __int128 Uint128;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// One member replaced by its cluster's representative.
struct Merge {
  int height;
  uint32_t member;
  uint32_t rep;
  uint64_t distance;  // voxel difference of the two subtrees
};

Status checkOptions(const LossyOptions& o) {
  const double p = effectiveDiffFactor(o);
  if (!std::isfinite(p) || p < 0)
    return invalidArgument("the difference factor must be a finite number >= 0, got " +
                           std::to_string(p));
  if (!std::isfinite(o.inflation) || o.inflation <= 1.0)
    return invalidArgument("the inflation must be a finite number > 1, got " +
                           std::to_string(o.inflation));
  if (effectiveMaxRefCount(o) < 1)
    return invalidArgument("the maximum reference count must be at least 1");
  if (!std::isfinite(o.maxError))
    return invalidArgument("the error budget must be a finite fraction (negative: no budget)");
  if (o.threads < 0) return invalidArgument("threads must be >= 0");
  if (o.method == LossyMethod::kPaper) {
    if (o.maxBytes > 0)
      return invalidArgument("a byte budget needs the rate-distortion method, not the paper's");
    if (o.transforms != LossyTransforms::kNone)
      return invalidArgument("merges up to a transform need the rate-distortion method");
  } else if (o.method == LossyMethod::kRateDistortion) {
    if (o.strict) return invalidArgument("strict applies to the paper's method only");
    if (!std::isfinite(o.minGain) || o.minGain <= 0)
      return invalidArgument("the minimum gain must be a finite number > 0, got " +
                             std::to_string(o.minGain));
    if (o.looseTopology < 0 || o.looseTopology > 2)
      return invalidArgument("looseTopology must be 0, 1 or 2, got " +
                             std::to_string(o.looseTopology));
    if (o.maxBytes > 0 && o.maxError >= 0)
      return invalidArgument("give an error budget or a byte budget, not both");
    if (o.transforms != LossyTransforms::kNone && o.transforms != LossyTransforms::kAll &&
        o.transforms != LossyTransforms::kReflections)
      return invalidArgument("unknown transforms choice");
  } else {
    return invalidArgument("unknown lossy method");
  }
  return Status::ok();
}

// A merge and the lowest candidate index of its island: a height's merges
// are ordered by island (their lowest index), whichever batch found them,
// then as the island's clustering gave them.
struct FoundMerge {
  uint32_t lowest;
  uint32_t member;
  uint32_t rep;
  uint64_t distance;
};

// Clusters islands whose vertices index `cand` (node ids of height h) and
// appends their merges to `out`; `lowest[v]` is vertex v's candidate index.
// With a share of several, only every ranks-th island of the largest-first
// order is this rank's.
void clusterIslands(const Dag& dag, int h, const std::vector<uint32_t>& cand,
                    const std::vector<uint32_t>& lowest, const std::vector<detail::Island>& islands,
                    uint64_t m, const LossyOptions& options, int threads, detail::Share share,
                    uint64_t& clusters, std::vector<FoundMerge>& out) {
  std::vector<std::vector<FoundMerge>> perIsland(islands.size());
  std::vector<uint64_t> clusterCounts(islands.size(), 0);
  detail::MclOptions mcl;
  mcl.inflation = options.inflation;
  // Dense arithmetic (vectorised) beats compressed columns up to about this size.
  mcl.denseLimit = 1024;
  // Largest islands first, so that no thread is left with a big one at the end.
  std::vector<uint32_t> order(islands.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    return islands[a].edges.size() > islands[b].edges.size();
  });
  if (!share.whole()) {
    size_t kept = 0;
    for (size_t slot = static_cast<size_t>(share.rank); slot < order.size();
         slot += static_cast<size_t>(share.ranks))
      order[kept++] = order[slot];
    order.resize(kept);
  }
  detail::parallelBlocks(order.size(), 8, threads, [&](size_t begin, size_t end) {
    for (size_t slot = begin; slot < end; ++slot) {
      const size_t k = order[slot];
      const detail::Island& island = islands[k];
      const uint32_t n = static_cast<uint32_t>(island.vertices.size());
      std::vector<uint32_t> cluster =
          n == 2 ? std::vector<uint32_t>{0, 0} : detail::markovClusters(n, island.edges, mcl);
      const std::vector<uint32_t> reps = detail::chooseRepresentatives(cluster, island.edges);
      std::vector<uint32_t> size(reps.size(), 0);
      for (uint32_t c : cluster) ++size[c];
      for (uint32_t s : size) clusterCounts[k] += s >= 2 ? 1 : 0;
      std::vector<FoundMerge>& result = perIsland[k];
      const uint32_t first = lowest[island.vertices[0]];
      for (uint32_t v = 0; v < n; ++v) {
        const uint32_t r = reps[cluster[v]];
        if (r == v) continue;
        const uint32_t member = cand[island.vertices[v]], rep = cand[island.vertices[r]];
        const uint64_t d = detail::subtreeDistance(dag, h, member, rep);
        if (d == detail::kTopologyDiffers) continue;  // cannot happen inside an island
        if (options.strict && d > m) continue;
        result.push_back({first, member, rep, d});
      }
    }
  });
  for (uint64_t c : clusterCounts) clusters += c;
  for (const std::vector<FoundMerge>& merges : perIsland)
    out.insert(out.end(), merges.begin(), merges.end());
}

// Across ranks: every rank's merges of one height, rank by rank, in
// `found` on every rank, and the height's counts made of the ranks' shares
// (of its islands at height 2, of its groups above) put together.
Status gatherHeight(Communicator& comm, bool grouped, LossyHeightStats& hr,
                    std::vector<FoundMerge>& found, uint64_t& sent) {
  static_assert(std::is_trivially_copyable_v<FoundMerge>);
  std::vector<uint8_t> mine;
  detail::appendArray(mine, std::vector<uint64_t>{hr.edges, hr.islands, hr.largestIsland,
                                                  hr.clusters, found.size()});
  detail::appendArray(mine, found);
  std::vector<uint8_t> all;
  std::vector<uint64_t> counts;
  LSVDAG_RETURN_IF_ERROR(comm.allGather(mine, all, counts));
  sent += mine.size() * static_cast<uint64_t>(comm.size() - 1);
  found.clear();
  if (grouped) hr.edges = hr.islands = hr.largestIsland = 0;
  hr.clusters = 0;
  size_t at = 0;
  for (uint64_t c : counts) {
    if (c > all.size() - at) return internalError("a rank sent a partial list of merges");
    detail::ArrayReader r(all.data() + at, c);
    at += c;
    std::vector<uint64_t> v;
    std::vector<FoundMerge> theirs;
    if (!r.read(v, 5) || !r.read(theirs, v[4]) || !r.done())
      return internalError("a rank sent a partial list of merges");
    if (grouped) {
      hr.edges += v[0];
      hr.islands += v[1];
      hr.largestIsland = std::max(hr.largestIsland, v[2]);
    }
    hr.clusters += v[3];
    found.insert(found.end(), theirs.begin(), theirs.end());
  }
  return Status::ok();
}

// Candidates compared and clustered at a time at one interior height (whole
// topology groups, so a batch may hold more). Islands never span groups, so
// the merges do not depend on it.
size_t batchCandidates(uint64_t memoryLimit) {
  constexpr size_t kMax = size_t{1} << 20;
  if (memoryLimit == 0) return kMax;
  // About 1 KiB per candidate: its edges (a dozen on real scenes, 16 bytes
  // each), which the islands then hold, and the clustering's matrices.
  return static_cast<size_t>(std::clamp<uint64_t>(memoryLimit / 1024, 64, kMax));
}

std::vector<Merge> selectWithinBudget(const Dag& dag, const std::vector<std::vector<uint64_t>>& erc,
                                      const std::vector<Merge>& merges, uint64_t allowed,
                                      int threads) {
  if (merges.empty()) return {};
  std::vector<uint64_t> saved(merges.size());
  detail::parallelBlocks(merges.size(), 1024, threads, [&](size_t begin, size_t end) {
    detail::ExclusiveWalk walk;
    for (size_t i = begin; i < end; ++i)
      saved[i] = detail::exclusiveBytes(dag, erc, merges[i].height, merges[i].member, walk);
  });
  auto cost = [&](size_t i) {
    return erc[static_cast<size_t>(merges[i].height)][merges[i].member] * merges[i].distance;
  };
  std::vector<size_t> order;
  order.reserve(merges.size());
  for (size_t i = 0; i < merges.size(); ++i) order.push_back(i);
  // saved[a] / cost(a) > saved[b] / cost(b), compared exactly in 128 bits.
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    const Uint128 lhs = static_cast<Uint128>(saved[a]) * cost(b);
    const Uint128 rhs = static_cast<Uint128>(saved[b]) * cost(a);
    if (lhs != rhs) return lhs > rhs;
    return a < b;  // merges are ordered by height, then island
  });
  std::vector<char> keep(merges.size(), 0);
  uint64_t used = 0;
  for (size_t i : order) {
    const uint64_t c = cost(i);
    if (c > allowed - used) continue;
    used += c;
    keep[i] = 1;
  }
  std::vector<Merge> kept;
  for (size_t i = 0; i < merges.size(); ++i) {
    if (keep[i]) kept.push_back(merges[i]);
  }
  return kept;
}

// The largest voxel count whose share of `voxels` does not exceed `fraction`.
uint64_t allowedVoxels(double fraction, uint64_t voxels) {
  if (fraction <= 0 || voxels == 0) return 0;
  const long double v = static_cast<long double>(fraction) * static_cast<long double>(voxels);
  uint64_t k = v >= 1.8e19L ? UINT64_MAX : static_cast<uint64_t>(v);
  while (k > 0 && static_cast<double>(k) / static_cast<double>(voxels) > fraction) --k;
  return k;
}

// Both compressLossy()s: `owned`, when given, is `dag` itself, consumed by
// the re-merge once nothing can fail any more.
Result<LossyResult> compressLossyImpl(const Dag& input, Dag* owned, const LossyOptions& options) {
  // Across ranks, rank 0's input is the scene; the others get a copy of it.
  Communicator* comm =
      options.communicator && options.communicator->size() > 1 ? options.communicator : nullptr;
  const bool helper = comm && comm->rank() != 0;
  Status valid = checkOptions(options);
  if (valid.isOk() && !helper && !isCanonical(input))
    valid = invalidArgument("the lossy pass needs a canonical Dag (see reduce())");
  if (comm) valid = detail::agree(*comm, valid);
  LSVDAG_RETURN_IF_ERROR(valid);
  LossyResult result;
  LossyStats& stats = result.stats;
  Dag copy;
  if (comm) {
    stats.ranks = comm->size();
    LSVDAG_RETURN_IF_ERROR(detail::shareDag(*comm, input, copy, stats.sentBytes));
    if (helper) owned = nullptr;  // what this rank was given is not the scene
  }
  const Dag& dag = helper ? copy : input;
  const detail::Share share{comm ? comm->rank() : 0, comm ? comm->size() : 1};
  const int threads = detail::resolveThreads(options.threads);
  stats.voxels = detail::voxelCountOfWellFormed(dag);  // isCanonical() checked its structure
  // Where the ranks' work together ends: the bytes they sent one another,
  // all together, on every rank.
  auto addUpSent = [&]() -> Status {
    if (!comm) return Status::ok();
    LSVDAG_ASSIGN_OR_RETURN(const std::vector<uint64_t> sum,
                            detail::sumOverRanks(*comm, {stats.sentBytes}));
    stats.sentBytes = sum[0];
    return Status::ok();
  };
  // A helper's result: empty, with the ranks and the bytes sent.
  auto helped = [&]() {
    LossyResult r;
    r.stats.ranks = stats.ranks;
    r.stats.sentBytes = stats.sentBytes;
    return r;
  };
  if (dag.empty()) {
    LSVDAG_RETURN_IF_ERROR(addUpSent());
    if (helper) return helped();
    result.dag = owned ? std::move(*owned) : dag;
    return result;
  }
  const int top = dag.levels - 1;  // the root is never clustered
  auto erc = detail::effectiveRefCounts(dag);
  std::vector<uint64_t> topo;  // topology hashes of height h

  // affected[id] at the previous height: replaced, a representative, or frozen.
  std::vector<uint8_t> affected, affectedBelow;
  std::vector<Merge> merges;  // with a budget: every merge found, to choose from
  // Rewire maps: every reference to a member will point at its representative.
  detail::Rewire rewire(static_cast<size_t>(dag.levels));
  auto apply = [&](LossyHeightStats& hr, const Merge& mg) {
    std::vector<uint32_t>& map = rewire[static_cast<size_t>(mg.height)];
    if (map.empty()) {
      map.resize(dag.nodeCount(mg.height));
      std::iota(map.begin(), map.end(), 0u);
    }
    map[mg.member] = mg.rep;
    ++hr.replaced;
    hr.voxelsChanged += erc[static_cast<size_t>(mg.height)][mg.member] * mg.distance;
    ++stats.merges;
  };
  auto t2 = Clock::now();
  // Merges up to a transform: over the classes, applied to them.
  std::optional<detail::SymmetricClasses> classes;
  std::vector<std::vector<uint8_t>> transforms;
  if (options.method == LossyMethod::kRateDistortion) {
    if (options.transforms != LossyTransforms::kNone)
      classes = detail::symmetricClasses(dag, options.transforms == LossyTransforms::kReflections,
                                         threads);
    auto chosen = detail::chooseRateDistortion(
        dag, erc, options, allowedVoxels(options.maxError, stats.voxels), threads,
        classes ? &*classes : nullptr, &erc, &stats.sentBytes);
    if (!chosen.isOk()) return chosen.status();
    LSVDAG_RETURN_IF_ERROR(addUpSent());
    if (helper) return helped();
    detail::RateDistortionSelection& sel = chosen.value().selection;
    rewire = std::move(sel.rewire);
    transforms = std::move(sel.transforms);
    stats.heights = std::move(sel.heights);
    stats.merges = sel.merges;
    stats.gain = chosen.value().gain;
    stats.selections = chosen.value().selections;
    t2 = Clock::now();
  } else {
    for (int h = kLeafHeight; h <= top; ++h) {
      LossyHeightStats hr;
      hr.height = h;
      hr.nodes = dag.nodeCount(h);
      const uint64_t m = similarityThreshold(h, effectiveDiffFactor(options));
      const auto t0 = Clock::now();

      // Candidates: rare and not frozen (a child was affected one height below).
      affected.assign(dag.nodeCount(h), 0);
      if (h > kLeafHeight) {
        const InteriorLevel& l = dag.level(h);
        for (uint32_t n = 0; n < l.nodeCount(); ++n) {
          for (uint32_t c = l.firstChild[n]; c < l.firstChild[n + 1]; ++c) {
            if (affectedBelow[l.children[c]]) {
              affected[n] = 1;
              break;
            }
          }
        }
      }
      std::vector<uint32_t> cand;
      const uint64_t maxRefCount = effectiveMaxRefCount(options);
      for (uint32_t n = 0; n < dag.nodeCount(h); ++n) {
        if (!affected[n] && erc[static_cast<size_t>(h)][n] <= maxRefCount) cand.push_back(n);
      }
      hr.candidates = cand.size();
      {
        std::vector<uint64_t> below;  // height h-1's, only needed to hash height h
        below.swap(topo);
        topo = detail::topologyHashesAt(dag, h, below);
      }

      // Without a budget every merge is applied as found: the rewire maps and
      // `affected` do not depend on the order. A budget ranks all merges at the
      // end, in island order, whichever batch found them.
      std::vector<FoundMerge> found;
      auto take = [&]() {
        for (const FoundMerge& f : found) {
          affected[f.member] = 1;
          affected[f.rep] = 1;
          if (options.maxError < 0) {
            apply(hr, {h, f.member, f.rep, f.distance});
          } else {
            merges.push_back({h, f.member, f.rep, f.distance});
          }
        }
        found.clear();
      };
      // Across ranks, a rank clusters its share of the islands (height 2)
      // or the islands of its share of the groups (above), and the merges
      // are applied once every rank's are gathered.
      auto clusterBatch = [&](uint32_t n, EdgeParts&& parts, const std::vector<uint32_t>& nodes,
                              const std::vector<uint32_t>& lowest, detail::Share islandShare,
                              Clock::time_point t1) {
        hr.edges += edgeCount(parts);
        const std::vector<detail::Island> islands = detail::findIslands(n, std::move(parts));
        hr.islands += islands.size();
        for (const detail::Island& island : islands)
          hr.largestIsland = std::max<uint64_t>(hr.largestIsland, island.vertices.size());
        clusterIslands(dag, h, nodes, lowest, islands, m, options, threads, islandShare,
                       hr.clusters, found);
        if (options.maxError < 0 && !comm) take();
        hr.clusteringSeconds += secondsSince(t1);
      };
      Status stop;  // this rank's progress callback cancelled the pass
      if (h == kLeafHeight) {
        EdgeParts parts = leafEdges(dag, cand, m, threads, hr.comparisons);
        hr.similaritySeconds = secondsSince(t0);
        std::vector<uint32_t> lowest(cand.size());
        std::iota(lowest.begin(), lowest.end(), 0u);
        clusterBatch(static_cast<uint32_t>(cand.size()), std::move(parts), cand, lowest, share,
                     Clock::now());
      } else if (cand.size() >= 2) {
        const Groups groups = topologyGroups(cand, topo, hr.comparisons);
        hr.similaritySeconds = secondsSince(t0);
        const size_t batch = batchCandidates(options.memoryLimit);
        // This rank's groups: positions [from, to) of the sorted candidates.
        size_t from = 0, to = groups.sorted.size();
        if (comm) {
          std::vector<uint64_t> cost;  // pairs compared, per group
          std::vector<size_t> starts;
          for (size_t p = 0; p < groups.sorted.size(); p = groups.end[p]) {
            const uint64_t size = groups.end[p] - p;
            starts.push_back(p);
            cost.push_back(size * (size - 1) / 2 + 1);
          }
          const auto [g0, g1] =
              detail::shareOfItems(cost.size(), share, [&](size_t g) { return cost[g]; });
          from = g0 < starts.size() ? starts[g0] : groups.sorted.size();
          to = g1 < starts.size() ? starts[g1] : groups.sorted.size();
        }
        std::vector<std::pair<uint32_t, uint32_t>> byIndex;
        std::vector<uint32_t> local, nodes, lowest;
        for (size_t first = from; first < to;) {
          size_t last = groups.end[first];
          while (last < to && last - first < batch) last = groups.end[last];
          // Batch-local ids follow candidate order, as the islands' do.
          byIndex.resize(last - first);
          for (size_t p = first; p < last; ++p)
            byIndex[p - first] = {groups.sorted[p], static_cast<uint32_t>(p - first)};
          std::sort(byIndex.begin(), byIndex.end());
          local.resize(byIndex.size());
          nodes.resize(byIndex.size());
          lowest.resize(byIndex.size());
          for (size_t r = 0; r < byIndex.size(); ++r) {
            local[byIndex[r].second] = static_cast<uint32_t>(r);
            nodes[r] = cand[byIndex[r].first];
            lowest[r] = byIndex[r].first;
          }
          const auto s0 = Clock::now();
          EdgeParts parts = groupEdges(dag, h, cand, groups, first, last, local, m, threads);
          hr.similaritySeconds += secondsSince(s0);
          clusterBatch(static_cast<uint32_t>(byIndex.size()), std::move(parts), nodes, lowest,
                       detail::Share{}, Clock::now());
          first = last;
          if (options.progress && !options.progress({"lossy", static_cast<uint64_t>(h - 2),
                                                     static_cast<uint64_t>(top - 1)})) {
            stop = cancelled("the lossy pass was cancelled");
            break;
          }
        }
      }
      if (comm) {
        LSVDAG_RETURN_IF_ERROR(detail::agree(*comm, stop));
        LSVDAG_RETURN_IF_ERROR(gatherHeight(*comm, h > kLeafHeight, hr, found, stats.sentBytes));
      }
      LSVDAG_RETURN_IF_ERROR(stop);
      std::stable_sort(found.begin(), found.end(), [](const FoundMerge& x, const FoundMerge& y) {
        return x.lowest < y.lowest;
      });
      take();
      stats.heights.push_back(hr);
      affectedBelow.swap(affected);
      // Without a budget, a height's reference counts are done with once its
      // merges are applied; a budget ranks all merges at the end.
      if (options.maxError < 0) std::vector<uint64_t>().swap(erc[static_cast<size_t>(h)]);

      if (options.progress && !options.progress({"lossy", static_cast<uint64_t>(h - 1),
                                                 static_cast<uint64_t>(top - 1)}))
        stop = cancelled("the lossy pass was cancelled");
      if (comm) stop = detail::agree(*comm, stop);
      LSVDAG_RETURN_IF_ERROR(stop);
    }

    // Rank 0 chooses within the budget, rewires and measures alone.
    LSVDAG_RETURN_IF_ERROR(addUpSent());
    if (helper) return helped();
    t2 = Clock::now();
    if (options.maxError >= 0) {
      merges = selectWithinBudget(dag, erc, merges, allowedVoxels(options.maxError, stats.voxels),
                                  threads);
      for (const Merge& mg : merges)
        apply(stats.heights[static_cast<size_t>(mg.height - kLeafHeight)], mg);
      std::vector<Merge>().swap(merges);
    }
  }
  // Only the input, the rewire maps and the result from here on.
  std::vector<std::vector<uint64_t>>().swap(erc);
  std::vector<uint64_t>().swap(topo);
  std::vector<uint8_t>().swap(affected);
  std::vector<uint8_t>().swap(affectedBelow);
  const double selectSeconds = secondsSince(t2);
  for (LossyHeightStats& hr : stats.heights)
    hr.paperBytesBefore = detail::paperBytesAt(dag, hr.height);
  if (classes) {
    // Merges up to a transform: the result first (the classes expanded),
    // then the exact walk of the input against it.
    if (options.progress && !options.progress({"rewire", 0, 0}))
      return cancelled("the lossy pass was cancelled");
    const auto t4 = Clock::now();
    result.dag = detail::applyClassRewire(*classes, rewire, transforms);
    classes.reset();
    stats.rewiringSeconds = selectSeconds + secondsSince(t4);
    if (options.progress && !options.progress({"error", 0, 0}))
      return cancelled("the lossy pass was cancelled");
    const auto t3 = Clock::now();
    auto diff = diffVoxels(dag, result.dag);
    if (!diff.isOk()) return diff.status();
    stats.voxelsChanged = diff.value().differing;
    stats.measureSeconds = secondsSince(t3);
    if (owned) *owned = Dag{};
  } else {
    // The exact error, measured before the result exists: the walk compares
    // the input with itself rewired, whose voxels the result has (the
    // re-merge is lossless), so the two Dags are never needed whole at once.
    if (options.progress && !options.progress({"error", 0, 0}))
      return cancelled("the lossy pass was cancelled");
    const auto t3 = Clock::now();
    stats.voxelsChanged = detail::diffRewired(dag, rewire).differing;
    stats.measureSeconds = secondsSince(t3);
    if (options.progress && !options.progress({"rewire", 0, 0}))
      return cancelled("the lossy pass was cancelled");
    const auto t4 = Clock::now();
    result.dag = owned ? detail::reduceRewired(std::move(*owned), std::move(rewire))
                       : detail::reduceRewired(dag, rewire);
    stats.rewiringSeconds = selectSeconds + secondsSince(t4);
  }
  rewire.clear();
  for (LossyHeightStats& hr : stats.heights) {
    hr.nodesAfter = result.dag.nodeCount(hr.height);
    hr.paperBytesAfter = detail::paperBytesAt(result.dag, hr.height);
  }
  return result;
}

}  // namespace

Result<LossyResult> compressLossy(const Dag& dag, const LossyOptions& options) {
  return compressLossyImpl(dag, nullptr, options);
}

Result<LossyResult> compressLossy(Dag&& dag, const LossyOptions& options) {
  return compressLossyImpl(dag, &dag, options);
}

}  // namespace lsvdag
