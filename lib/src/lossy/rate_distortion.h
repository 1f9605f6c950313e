// The rate-distortion method of the lossy pass (docs/lossy-pass.md §16): each
// rare subtree's nearest subtrees of its height, merges taken from the top
// height down while they save at least `gain` bytes per voxel changed.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "dag/reduce.h"
#include "lossy/symmetric_classes.h"
#include "lsvdag/dag.h"
#include "lsvdag/lossy.h"

namespace lsvdag::detail {

/// The merges chosen at one gain.
struct RateDistortionSelection {
  Rewire rewire;
  /// Over classes (symmetric_classes.h): per height, per class, the
  /// transform of its target's references (rewire[h][c] != c only).
  std::vector<std::vector<uint8_t>> transforms;
  std::vector<LossyHeightStats> heights;  // 2 .. levels-1, bottom up
  uint64_t merges = 0;
  /// Sum over the merges of ERC(member) · d(member, target): at least the
  /// voxels changed, and equal to them when no member occurs inside another
  /// member's region (always with maxRefCount 1).
  uint64_t voxelsBound = 0;
  /// Bytes the merges make unreachable, in the paper tool's accounting,
  /// before the re-merge finds the parents that became equal.
  uint64_t bytesSaved = 0;
};

/// The similarity search, done once for any number of selections.
class RateDistortion {
 public:
  /// `dag` (canonical) and `erc` (its effective reference counts) must
  /// outlive this object; `diffFactor` and `maxRefCount` are the values in
  /// force. With `keepLists`, prepare() finds every height's nearest targets
  /// once (about 80 bytes per candidate) for all later selections; without,
  /// each select() finds them again, one height at a time. The merges are
  /// the same either way. With `classes` (of `dag`, outliving this object)
  /// the members, targets and savings are classes up to symmetry and the
  /// selection's rewire maps are over them, with a transform each; the
  /// search for targets still runs over `dag`, from each class's first node.
  RateDistortion(const Dag& dag, const std::vector<std::vector<uint64_t>>& erc,
                 const LossyOptions& options, double diffFactor, uint64_t maxRefCount, int threads,
                 bool keepLists, const SymmetricClasses* classes = nullptr);
  ~RateDistortion();
  RateDistortion(const RateDistortion&) = delete;
  RateDistortion& operator=(const RateDistortion&) = delete;

  /// The topology hashes and, with keepLists, every height's targets. Fails
  /// only when the progress callback cancels.
  Status prepare();

  /// For a single select(): each height's hashes and flags, and its entry of
  /// `erc` (the reference counts given to the constructor), are freed once
  /// the selection has passed it. select() may not be called again.
  void releaseAsItGoes(std::vector<std::vector<uint64_t>>* erc);

  /// The merges that save at least `gain` bytes per voxel changed, heights
  /// top down; also those of gain in [tieGain, gain) while their bound of
  /// changed voxels stays within `tieBudget`, and none beyond a bound of
  /// `cap` in all. Fails only when the progress callback cancels.
  Result<RateDistortionSelection> select(double gain, double tieGain, uint64_t tieBudget,
                                         uint64_t cap);
  Result<RateDistortionSelection> select(double gain) { return select(gain, gain, 0, UINT64_MAX); }

  /// The largest gain of any candidate merge (0 when there is none), once
  /// every height's targets were found (by prepare() with keepLists, or by a
  /// select()). Any gain above it selects nothing, and gain 0 every merge the
  /// rules allow.
  double maxGain() const;

  /// Across ranks, on rank 0: each search of targets sends its command to
  /// the other ranks (serve()), searches this rank's share and gathers
  /// theirs. `sent` grows by the bytes sent; both must outlive this object.
  void acrossRanks(Communicator& comm, uint64_t& sent);

  /// The other ranks' side: searches their share of each search rank 0
  /// asks for, over the same `dag`, `erc` and `classes` as rank 0's, until
  /// rank 0 says it is done (finish()); returns rank 0's status.
  static Status serve(const Dag& dag, const std::vector<std::vector<uint64_t>>& erc,
                      const LossyOptions& options, uint64_t maxRefCount, int threads,
                      const SymmetricClasses* classes, Communicator& comm, uint64_t& sent);

  /// Rank 0: tells the serving ranks it is done, with `status`, which they
  /// return (prefixed "rank 0: ").
  static Status finish(Communicator& comm, const Status& status, uint64_t& sent);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// What the method chose: the selection, the gain it was made at and how
/// many selections were tried.
struct RateDistortionChoice {
  RateDistortionSelection selection;
  double gain = 0;
  uint32_t selections = 0;
};

/// The merges of compressLossy() with kRateDistortion: at options.minGain,
/// or, with a budget, at the gain its search settles on (`allowedVoxels`:
/// the error budget as changed voxels, read only when options.maxError >=
/// 0). Fails with kOutOfRange for a byte budget every merge leaves unmet,
/// and with kCancelled when the progress callback asks to stop.
/// With `classes` (of `dag`) the merges are over classes up to symmetry.
/// With `releasable` (the same object as `erc`) and no budget, each height of
/// it is freed once the selection has passed it.
/// Across ranks (options.communicator of several) every rank calls it with
/// the same `dag`, `erc` and `classes`; rank 0 chooses, the others search
/// their shares of its searches and return an empty choice; every rank
/// returns the same status, and `sentBytes` (when given) grows by the bytes
/// this rank sent.
Result<RateDistortionChoice> chooseRateDistortion(
    const Dag& dag, const std::vector<std::vector<uint64_t>>& erc, const LossyOptions& options,
    uint64_t allowedVoxels, int threads, const SymmetricClasses* classes = nullptr,
    std::vector<std::vector<uint64_t>>* releasable = nullptr, uint64_t* sentBytes = nullptr);

/// The scene a selection makes of `dag`: reduced, canonical.
Dag selectedScene(const Dag& dag, const SymmetricClasses* classes,
                  const RateDistortionSelection& selection);

}  // namespace lsvdag::detail
