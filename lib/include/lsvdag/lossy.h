// The lossy pass: merges similar subtrees (van der Laan, Scandolo, Eisemann
// 2020; docs/lossy-pass.md), optionally within an error budget.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "lsvdag/api.h"
#include "lsvdag/communicator.h"
#include "lsvdag/dag.h"
#include "lsvdag/encoding.h"
#include "lsvdag/progress.h"
#include "lsvdag/status.h"

namespace lsvdag {

/// How the pass chooses its merges (docs/lossy-pass.md).
enum class LossyMethod {
  /// Each rare subtree's nearest subtrees of its height are its possible
  /// targets; merges are taken from the top height down while they save at
  /// least `minGain` bytes per voxel changed, or as a budget allows
  /// (docs/lossy-pass.md §16). The default: fewer bytes at the same exact
  /// error than the paper's method.
  kRateDistortion,
  /// The paper's: Markov clustering of each height's similarity graph,
  /// bottom up (docs/lossy-pass.md §§4–13).
  kPaper,
};

/// Which turned copies of a target the rate-distortion method may merge into
/// (docs/lossy-pass.md §18).
enum class LossyTransforms {
  /// Targets as they are: the choice for the svdag and compact encodings.
  kNone,
  /// Members and targets are classes of subtrees equal up to one of the 48
  /// symmetries of the cube (axis permutations and reflections), the nodes
  /// the symmetric encodings store, and a member may merge into any turned
  /// copy of a target found in the scene: the choice for `symmetric` and
  /// `symmetric-cross`.
  kAll,
  /// The same up to the 8 reflections only, the group of the paper tool's
  /// `.ssvdag` files.
  kReflections,
};

struct LossyOptions {
  LossyMethod method = LossyMethod::kRateDistortion;
  /// Difference factor p: at height h two subtrees are similar when they
  /// differ in at most m = round(h² · p) voxels (height 2: one voxel, always;
  /// kRateDistortion: at most 65,535).
  /// Unset: 1 for kPaper, 2 for kRateDistortion (a wider pool, from which
  /// the gain chooses).
  std::optional<double> diffFactor;
  /// kPaper: Markov clustering inflation r (> 1): larger gives smaller clusters.
  double inflation = 2.0;
  /// Only subtrees that appear at most this often in the scene (effective
  /// reference count) are merged. At least 1. Unset: 1 for kPaper, 16 for
  /// kRateDistortion.
  std::optional<uint64_t> maxRefCount;
  /// kPaper: replace only cluster members within m voxels of their
  /// representative.
  bool strict = false;
  /// kRateDistortion without a budget: take the merges that save at least
  /// this many bytes (paper accounting) per voxel changed. > 0.
  double minGain = 2.5;
  /// kRateDistortion: how far the structure of merged subtrees may differ in
  /// the lowest heights. 0: not at all (the paper's rule: a merge never
  /// empties or fills a 2³ block). 1: a 2³ block may empty or fill. 2: also a
  /// whole 4³ leaf under a height-3 node (heights 5 and up; slower).
  int looseTopology = 1;
  /// kRateDistortion: merges up to a symmetry (see LossyTransforms). The
  /// savings are then counted over the classes, and the result is smaller
  /// in the symmetric encodings and may be larger in the others.
  LossyTransforms transforms = LossyTransforms::kNone;
  /// Error budget: when >= 0, the exact error (changed voxels / voxels)
  /// stays at or below this fraction. kRateDistortion: the smallest gain
  /// that fits. kPaper: the merges found with the options above are ranked
  /// by bytes saved per voxel changed and applied best first while they
  /// fit. Negative: no budget.
  double maxError = -1.0;
  /// kRateDistortion byte budget: when > 0, the least error whose result
  /// takes at most this many bytes in `bytesEncoding` (encodedBytes():
  /// node section and level table), within 1 % below it where the merges'
  /// steps allow. Fails with kOutOfRange when even taking every merge
  /// leaves the scene larger. Not with maxError.
  uint64_t maxBytes = 0;
  NodeEncoding bytesEncoding = NodeEncoding::kSvdag;
  /// Worker threads; 0 uses the hardware concurrency. Output is identical for any value.
  int threads = 0;
  /// Working memory in bytes, beyond the input and output Dags and 8 bytes
  /// per node of reference counts. kPaper: each height's candidates are
  /// compared and clustered in batches of whole topology groups, about 1 KiB
  /// per candidate; 0: batches of 2^20 candidates. kRateDistortion: a budget
  /// keeps every height's nearest targets (about 80 bytes per candidate)
  /// when they fit, and finds them again for each try otherwise. The output
  /// is identical for any value.
  uint64_t memoryLimit = 0;
  ProgressCallback progress;
  /// A pass across ranks (docs/distributed.md): every rank of the
  /// communicator calls compressLossy() with the same options, rank 0 with
  /// the scene's Dag and the others with any Dag (an empty one: what
  /// buildDag() across ranks leaves them), which they ignore. Rank 0 shares
  /// its Dag with the others; each rank then searches its share of every
  /// height (kPaper: of the topology groups and their islands;
  /// kRateDistortion: of the members' nearest-target searches) and rank 0
  /// gathers what they found, chooses and rewires. Rank 0's result equals
  /// a pass in one process; the other ranks return an empty Dag and only
  /// `ranks` and `sentBytes` of the stats. Every rank returns the same
  /// status for what the ranks do together; rank 0 alone may still fail
  /// after that, when its progress callback cancels the final measure or
  /// rewiring. Null, or a communicator of one rank: this process works alone.
  Communicator* communicator = nullptr;
};

/// p and R in force for `options` (their defaults filled in for its method).
LSVDAG_API double effectiveDiffFactor(const LossyOptions& options);
LSVDAG_API uint64_t effectiveMaxRefCount(const LossyOptions& options);

/// What the pass did at one height.
struct LossyHeightStats {
  int height = 0;
  uint64_t nodes = 0;        // nodes at this height before the pass
  uint64_t candidates = 0;   // nodes eligible for merging (ERC <= R, not frozen)
  uint64_t comparisons = 0;  // candidate pairs compared (equal topology hash)
  uint64_t edges = 0;        // pairs of similar candidates
  uint64_t islands = 0;      // connected components of the similarity graph (>= 2 nodes)
  uint64_t largestIsland = 0;
  uint64_t clusters = 0;  // clusters of >= 2 members
  uint64_t replaced = 0;  // nodes replaced by their representative
  uint64_t voxelsChanged = 0;
  uint64_t nodesAfter = 0;        // nodes at this height in the result
  uint64_t paperBytesBefore = 0;  // this height's share of the paper accounting
  uint64_t paperBytesAfter = 0;
  double similaritySeconds = 0;  // topology hash, comparisons, one-bit-flip search
  double clusteringSeconds = 0;  // islands, Markov clustering, representatives
};

struct LSVDAG_API LossyStats {
  std::vector<LossyHeightStats> heights;  // heights 2 .. levels-1, bottom up
  uint64_t voxels = 0;                    // voxels of the input
  uint64_t voxelsChanged = 0;             // exact Hamming distance of input and result
  uint64_t merges = 0;                    // members replaced in all
  double rewiringSeconds = 0;             // rewiring, lossless re-merge, canonical order
  double measureSeconds = 0;              // the exact error walk
  /// kRateDistortion: the gain in force (bytes saved per voxel changed;
  /// with a budget, the one the search settled on) and how many selections
  /// the budget's search tried (1 without a budget).
  double gain = 0;
  uint32_t selections = 0;
  /// A pass across ranks (LossyOptions::communicator): the ranks (1 for a
  /// pass in one process) and the bytes they sent one another, all ranks
  /// together.
  int ranks = 1;
  uint64_t sentBytes = 0;
  double error() const {
    return voxels == 0 ? 0.0 : static_cast<double>(voxelsChanged) / static_cast<double>(voxels);
  }
};

/// The pass's output: the scene and what the pass did (the same {dag, stats}
/// shape as BuildResult).
struct LossyResult {
  Dag dag;  // canonical
  LossyStats stats;
};

/// Runs the lossy pass over a canonical Dag. The result is canonical and a
/// pure function of (dag, options without threads/progress/memoryLimit/
/// communicator).
/// Every changed voxel lies inside a 2³ block that was non-empty in the input
/// (kPaper, or looseTopology 0), a 4³ leaf (looseTopology 1) or an 8³
/// height-3 node (2) that was; with maxError >= 0 the exact error never
/// exceeds it, and with maxBytes the result fits. Fails with
/// kInvalidArgument for bad options or a Dag that is not canonical,
/// kOutOfRange when maxBytes cannot be reached, and kCancelled when the
/// progress callback asks to stop.
LSVDAG_API Result<LossyResult> compressLossy(const Dag& dag, const LossyOptions& options);

/// The same, consuming `dag`: the re-merge frees it height by height while
/// the result grows, so the input and the result are never held whole at
/// once. On success `dag` is left empty; on failure it is left as it was.
LSVDAG_API Result<LossyResult> compressLossy(Dag&& dag, const LossyOptions& options);

/// m = round(h² · p) for height >= 3; 1 at height 2.
LSVDAG_API uint64_t similarityThreshold(int height, double diffFactor);

}  // namespace lsvdag
