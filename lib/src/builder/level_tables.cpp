#include "builder/level_tables.h"

#include <string>
#include <type_traits>
#include <utility>

#include "builder/merge_records.h"
#include "core/spill_file.h"

namespace lsvdag::detail {
namespace {

// Adds one chunk's local Dag to `g` (find-or-insert, height by height) and
// sets `root` to the id of the chunk's root in `g`.
Status mergeChunk(DedupDag& g, const Dag& chunk, int chunkLevels, std::vector<uint32_t>& map,
                  std::vector<uint32_t>& next, uint32_t& root) {
  if (chunk.levels != chunkLevels || chunk.empty()) {
    return internalError("chunk Dag of " + std::to_string(chunk.levels) + " levels, expected " +
                         std::to_string(chunkLevels));
  }
  map.resize(chunk.leaves.size());
  for (size_t i = 0; i < chunk.leaves.size(); ++i) map[i] = g.leaf(chunk.leaves[i]);
  uint32_t kids[8];
  for (int h = 3; h <= chunkLevels; ++h) {
    const InteriorLevel& l = chunk.level(h);
    next.resize(l.nodeCount());
    for (uint32_t n = 0; n < l.nodeCount(); ++n) {
      const uint32_t first = l.firstChild[n];
      const uint32_t k = l.firstChild[n + 1] - first;
      for (uint32_t c = 0; c < k; ++c) kids[c] = map[l.children[first + c]];
      next[n] = g.interior(h, l.masks[n], kids);
    }
    map.swap(next);
  }
  if (map.size() != 1) return internalError("chunk Dag without a single root");
  root = map[0];
  if (g.dag().leaves.size() > UINT32_MAX - 1) return outOfRange("more than 2^32 leaves");
  return Status::ok();
}

class InMemoryLevelTables final : public LevelTables {
 public:
  InMemoryLevelTables(int levels, int chunkLevels) : chunkLevels_(chunkLevels) {
    merged_.dag.reset(levels);
  }

  Status addChunk(const Dag& chunk) override {
    uint32_t root = 0;
    LSVDAG_RETURN_IF_ERROR(mergeChunk(merged_.dag, chunk, chunkLevels_, map_, next_, root));
    merged_.chunkRoots.push_back(root);
    return Status::ok();
  }

  Result<MergedLevels> finish() override { return std::move(merged_); }

 private:
  int chunkLevels_;
  MergedLevels merged_;
  std::vector<uint32_t> map_, next_;
};

// ---------------------------------------------------------------------------
// Spilling tables. A run is the DedupDag of consecutive chunks; run-local ids
// follow first insertion within the run. The global id of a node is its
// first insertion over all chunks, so its first occurrence is in the lowest
// run that holds it, and among the nodes first seen in run r the global
// order is run r's local order. finish() therefore needs, per height, only
// which (run, local) occurrences are firsts and which first every
// occurrence equals: an external sort by key finds both.

// Occurrence (run, local) equals the first occurrence (firstRun, firstLocal).
struct OwnerRec {
  uint32_t run;
  uint32_t local;
  uint32_t firstRun;
  uint32_t firstLocal;
};
struct OwnerLess {
  bool operator()(const OwnerRec& a, const OwnerRec& b) const {
    return a.run != b.run ? a.run < b.run : a.local < b.local;
  }
};

// Hash set slots are 8 bytes at a load between 3/8 and 3/4.
constexpr uint64_t kHashBytesPerNode = 16;

class SpillingLevelTables final : public LevelTables {
 public:
  SpillingLevelTables(int levels, int chunkLevels, SpillOptions options, std::string dir)
      : levels_(levels),
        chunkLevels_(chunkLevels),
        options_(std::move(options)),
        dir_(std::move(dir)) {
    run_.reset(levels_);
  }

  Status addChunk(const Dag& chunk) override {
    uint32_t root = 0;
    LSVDAG_RETURN_IF_ERROR(mergeChunk(run_, chunk, chunkLevels_, map_, next_, root));
    runRoots_.push_back(root);
    if (runBytes() > options_.budgetBytes) return spillRun();
    return Status::ok();
  }

  Result<MergedLevels> finish() override {
    if (runs_.empty()) {
      MergedLevels m;
      m.dag = std::move(run_);
      m.chunkRoots = std::move(runRoots_);
      return m;
    }
    if (!runRoots_.empty()) LSVDAG_RETURN_IF_ERROR(spillRun());
    run_ = DedupDag();  // frees the hash sets before the merge
    MergedLevels out;
    out.dag.reset(levels_);
    Dag& dag = out.dag.dag();
    std::vector<SpillFile> maps;  // per run: local -> global ids of the height just merged
    const uint64_t heights = static_cast<uint64_t>(chunkLevels_ - 1);
    auto report = [&](int h) -> Status {
      if (options_.progress &&
          !options_.progress(Progress{"merge", static_cast<uint64_t>(h - 1), heights}))
        return cancelled("cancelled while merging the spilled level tables");
      return Status::ok();
    };
    LSVDAG_RETURN_IF_ERROR(report(1));
    LSVDAG_RETURN_IF_ERROR((mergeHeight<LeafRec, LeafLess>(2, maps, dag)));
    LSVDAG_RETURN_IF_ERROR(report(2));
    for (int h = 3; h <= chunkLevels_; ++h) {
      LSVDAG_RETURN_IF_ERROR((mergeHeight<NodeRec, NodeLess>(h, maps, dag)));
      LSVDAG_RETURN_IF_ERROR(report(h));
    }
    std::vector<uint32_t> top, roots;
    for (size_t r = 0; r < runs_.size(); ++r) {
      LSVDAG_RETURN_IF_ERROR(loadIds(maps[r], runs_[r].nodes.back(), top));
      LSVDAG_RETURN_IF_ERROR(loadIds(runs_[r].roots, runs_[r].rootCount, roots));
      for (uint32_t id : roots) {
        if (id >= top.size()) return corrupt(runs_[r].roots, "chunk root out of range");
        out.chunkRoots.push_back(top[id]);
      }
    }
    runs_.clear();
    return out;
  }

  BuildStats stats() const override {
    BuildStats s;
    s.spillBytes = counters_.bytes;
    s.spillRuns = spillRuns_;
    return s;
  }

 private:
  struct RunFiles {
    std::vector<SpillFile> heights;  // [h - 2]: leaf words; or masks, then children
    std::vector<uint32_t> nodes;     // [h - 2]: node count
    SpillFile roots;
    uint32_t rootCount = 0;
  };

  static Status corrupt(const SpillFile& f, const std::string& what) {
    return ioError("spill file " + f.path() + ": " + what);
  }

  uint64_t runBytes() const {
    const Dag& d = run_.dag();
    uint64_t nodes = d.leaves.size();
    uint64_t bytes = d.leaves.size() * sizeof(uint64_t);
    for (int h = 3; h <= chunkLevels_; ++h) {
      const InteriorLevel& l = d.level(h);
      nodes += l.nodeCount();
      bytes += l.masks.size() + sizeof(uint32_t) * (l.firstChild.size() + l.children.size());
    }
    return bytes + nodes * kHashBytesPerNode;
  }

  Status spillRun() {
    RunFiles rf;
    const Dag& d = run_.dag();
    rf.heights.resize(static_cast<size_t>(chunkLevels_ - 1));
    rf.nodes.resize(static_cast<size_t>(chunkLevels_ - 1));
    {
      SpillWriter w;
      LSVDAG_RETURN_IF_ERROR(w.open(dir_, &counters_));
      LSVDAG_RETURN_IF_ERROR(w.write(d.leaves.data(), d.leaves.size() * sizeof(uint64_t)));
      LSVDAG_RETURN_IF_ERROR(w.finish(rf.heights[0]));
      rf.nodes[0] = static_cast<uint32_t>(d.leaves.size());
    }
    for (int h = 3; h <= chunkLevels_; ++h) {
      const InteriorLevel& l = d.level(h);
      SpillWriter w;
      LSVDAG_RETURN_IF_ERROR(w.open(dir_, &counters_));
      LSVDAG_RETURN_IF_ERROR(w.write(l.masks.data(), l.masks.size()));
      LSVDAG_RETURN_IF_ERROR(w.write(l.children.data(), l.children.size() * sizeof(uint32_t)));
      LSVDAG_RETURN_IF_ERROR(w.finish(rf.heights[static_cast<size_t>(h - 2)]));
      rf.nodes[static_cast<size_t>(h - 2)] = l.nodeCount();
    }
    SpillWriter w;
    LSVDAG_RETURN_IF_ERROR(w.open(dir_, &counters_));
    LSVDAG_RETURN_IF_ERROR(w.write(runRoots_.data(), runRoots_.size() * sizeof(uint32_t)));
    LSVDAG_RETURN_IF_ERROR(w.finish(rf.roots));
    rf.rootCount = static_cast<uint32_t>(runRoots_.size());
    runs_.push_back(std::move(rf));
    ++spillRuns_;
    run_ = DedupDag();
    run_.reset(levels_);
    runRoots_.clear();
    return Status::ok();
  }

  static Status loadIds(const SpillFile& f, uint32_t count, std::vector<uint32_t>& ids) {
    ids.resize(count);
    SpillReader rd;
    LSVDAG_RETURN_IF_ERROR(rd.open(f));
    return rd.read(ids.data(), ids.size() * sizeof(uint32_t));
  }

  // Calls fn(record) for every node of height h of run r in local order,
  // children mapped through `below` (run r's ids of height h-1 -> global).
  template <typename Rec, typename Fn>
  Status forEachRecord(size_t r, int h, const std::vector<uint32_t>& below, Fn&& fn) const {
    const SpillFile& file = runs_[r].heights[static_cast<size_t>(h - 2)];
    const uint32_t n = runs_[r].nodes[static_cast<size_t>(h - 2)];
    SpillReader rd;
    LSVDAG_RETURN_IF_ERROR(rd.open(file));
    Rec rec{};
    rec.run = static_cast<uint32_t>(r);
    if constexpr (std::is_same_v<Rec, LeafRec>) {
      (void)below;
      for (uint32_t l = 0; l < n; ++l) {
        LSVDAG_RETURN_IF_ERROR(rd.get(rec.word));
        rec.local = l;
        LSVDAG_RETURN_IF_ERROR(fn(rec));
      }
    } else {
      std::vector<uint8_t> masks(n);
      LSVDAG_RETURN_IF_ERROR(rd.read(masks.data(), masks.size()));
      uint32_t kids[8];
      for (uint32_t l = 0; l < n; ++l) {
        const int k = popcount8(masks[l]);
        if (k == 0) return corrupt(file, "empty child mask");
        LSVDAG_RETURN_IF_ERROR(rd.read(kids, static_cast<size_t>(k) * sizeof(uint32_t)));
        rec.mask = masks[l];
        for (int c = 0; c < 8; ++c) {
          if (c >= k) {
            rec.kids[c] = 0;
          } else if (kids[c] >= below.size()) {
            return corrupt(file, "child id out of range");
          } else {
            rec.kids[c] = below[kids[c]];
          }
        }
        rec.local = l;
        LSVDAG_RETURN_IF_ERROR(fn(rec));
      }
    }
    return Status::ok();
  }

  // Merges height h of all runs into `dag`; on entry `maps` holds each run's
  // map of height h-1, on return its map of height h.
  template <typename Rec, typename Less>
  Status mergeHeight(int h, std::vector<SpillFile>& maps, Dag& dag) {
    const size_t runs = runs_.size();
    const size_t hi = static_cast<size_t>(h - 2);
    std::vector<uint32_t> below;
    auto loadBelow = [&](size_t r) -> Status {
      if (h == kLeafHeight) return Status::ok();
      return loadIds(maps[r], runs_[r].nodes[hi - 1], below);
    };

    // First occurrences, one bit per (run, local), and for each occurrence its first.
    std::vector<std::vector<uint64_t>> firsts(runs);
    for (size_t r = 0; r < runs; ++r) firsts[r].assign((runs_[r].nodes[hi] + 63u) / 64u, 0);
    ExternalSorter<OwnerRec, OwnerLess> owners(dir_, options_.sortBytes, options_.mergeFanIn,
                                               &counters_);
    {
      ExternalSorter<Rec, Less> byKey(dir_, options_.sortBytes, options_.mergeFanIn, &counters_);
      for (size_t r = 0; r < runs; ++r) {
        LSVDAG_RETURN_IF_ERROR(loadBelow(r));
        LSVDAG_RETURN_IF_ERROR(
            forEachRecord<Rec>(r, h, below, [&](const Rec& rec) { return byKey.add(rec); }));
      }
      LSVDAG_RETURN_IF_ERROR(byKey.finish());
      Rec cur{}, first{};
      bool have = false, any = false;
      while (true) {
        LSVDAG_RETURN_IF_ERROR(byKey.next(cur, have));
        if (!have) break;
        if (!any || !sameKey(cur, first)) {
          first = cur;
          any = true;
          firsts[first.run][first.local >> 6] |= uint64_t{1} << (first.local & 63);
        }
        LSVDAG_RETURN_IF_ERROR(owners.add(OwnerRec{cur.run, cur.local, first.run, first.local}));
      }
    }

    // Global id of a first = firsts in earlier runs + its rank in its run.
    std::vector<std::vector<uint32_t>> rank(runs);
    std::vector<uint64_t> base(runs);
    uint64_t total = 0;
    for (size_t r = 0; r < runs; ++r) {
      base[r] = total;
      rank[r].resize(firsts[r].size());
      uint32_t count = 0;
      for (size_t w = 0; w < firsts[r].size(); ++w) {
        rank[r][w] = count;
        count += static_cast<uint32_t>(popcount64(firsts[r][w]));
      }
      total += count;
    }
    if (total > UINT32_MAX - 1) {
      return outOfRange("more than 2^32 nodes of height " + std::to_string(h));
    }
    auto globalId = [&](uint32_t r, uint32_t l) {
      const uint64_t below_l = firsts[r][l >> 6] & ((uint64_t{1} << (l & 63)) - 1);
      return static_cast<uint32_t>(base[r] + rank[r][l >> 6] +
                                   static_cast<uint32_t>(popcount64(below_l)));
    };

    // Each run's map local -> global, in local order thanks to the sort.
    LSVDAG_RETURN_IF_ERROR(owners.finish());
    std::vector<SpillFile> nextMaps(runs);
    std::vector<uint32_t> ids;
    for (size_t r = 0; r < runs; ++r) {
      SpillWriter w;
      LSVDAG_RETURN_IF_ERROR(w.open(dir_, &counters_));
      ids.clear();
      for (uint32_t l = 0; l < runs_[r].nodes[hi]; ++l) {
        OwnerRec o{};
        bool have = false;
        LSVDAG_RETURN_IF_ERROR(owners.next(o, have));
        if (!have || o.run != r || o.local != l) {
          return internalError("spilled level tables lost a node of height " + std::to_string(h));
        }
        ids.push_back(globalId(o.firstRun, o.firstLocal));
        if (ids.size() == 4096) {
          LSVDAG_RETURN_IF_ERROR(w.write(ids.data(), ids.size() * sizeof(uint32_t)));
          ids.clear();
        }
      }
      LSVDAG_RETURN_IF_ERROR(w.write(ids.data(), ids.size() * sizeof(uint32_t)));
      LSVDAG_RETURN_IF_ERROR(w.finish(nextMaps[r]));
    }

    // The global table: the firsts in (run, local) order, which is global id order.
    for (size_t r = 0; r < runs; ++r) {
      LSVDAG_RETURN_IF_ERROR(loadBelow(r));
      const std::vector<uint64_t>& bits = firsts[r];
      LSVDAG_RETURN_IF_ERROR(forEachRecord<Rec>(r, h, below, [&](const Rec& rec) {
        if (((bits[rec.local >> 6] >> (rec.local & 63)) & 1) == 0) return Status::ok();
        if constexpr (std::is_same_v<Rec, LeafRec>) {
          dag.leaves.push_back(rec.word);
        } else {
          dag.level(h).append(static_cast<uint8_t>(rec.mask), rec.kids);
        }
        return Status::ok();
      }));
    }
    if (dag.nodeCount(h) != total) {
      return internalError("spilled level tables merged a wrong node count at height " +
                           std::to_string(h));
    }
    maps = std::move(nextMaps);
    return Status::ok();
  }

  int levels_;
  int chunkLevels_;
  SpillOptions options_;
  std::string dir_;
  SpillCounters counters_;
  uint64_t spillRuns_ = 0;
  DedupDag run_;
  std::vector<uint32_t> runRoots_;
  std::vector<RunFiles> runs_;
  std::vector<uint32_t> map_, next_;
};

}  // namespace

std::unique_ptr<LevelTables> makeInMemoryLevelTables(int levels, int chunkLevels) {
  return std::make_unique<InMemoryLevelTables>(levels, chunkLevels);
}

Result<std::unique_ptr<LevelTables>> makeSpillingLevelTables(int levels, int chunkLevels,
                                                             SpillOptions options) {
  std::string dir = spillDirectory(options.tmpDir);
  LSVDAG_RETURN_IF_ERROR(probeSpillDirectory(dir));
  return std::unique_ptr<LevelTables>(std::make_unique<SpillingLevelTables>(
      levels, chunkLevels, std::move(options), std::move(dir)));
}

}  // namespace lsvdag::detail
