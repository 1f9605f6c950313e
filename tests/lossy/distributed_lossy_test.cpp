// The lossy pass across ranks (LossyOptions::communicator), on ranks that are
// threads of this process: for any rank count, rank 0's result is the
// one-process result, whatever the method, budget, transforms and memory;
// the other ranks return an empty Dag; every rank returns the same status.
#include <gtest/gtest.h>

#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "lsvdag/lossy.h"
#include "scenes.h"
#include "support/test_support.h"
#include "support/thread_communicator.h"

namespace lsvdag::testing {
namespace {

using ::testing::HasSubstr;

// compressLossy() on `ranks` ranks: rank 0 with `dag`, the others with an
// empty Dag (what the build across ranks leaves them). Results by rank.
std::vector<Result<LossyResult>> onRanks(int ranks, const Dag& dag, const LossyOptions& options,
                                         bool consume = false) {
  std::vector<std::optional<Result<LossyResult>>> out(static_cast<size_t>(ranks));
  runOnRanks(ranks, [&](Communicator& comm) {
    LossyOptions o = options;
    o.communicator = &comm;
    if (comm.rank() != 0) o.progress = nullptr;  // as lsvdag-convert's quiet ranks
    Dag mine = comm.rank() == 0 ? dag : Dag{};
    out[static_cast<size_t>(comm.rank())].emplace(consume ? compressLossy(std::move(mine), o)
                                                          : compressLossy(mine, o));
  });
  std::vector<Result<LossyResult>> results;
  for (auto& r : out) results.push_back(std::move(*r));
  return results;
}

// Rank 0's result is `reference`'s: the same Dag and the same counts.
void expectOneResult(const std::vector<Result<LossyResult>>& results,
                     const LossyResult& reference) {
  const int ranks = static_cast<int>(results.size());
  for (int r = 0; r < ranks; ++r) {
    SCOPED_TRACE("rank " + std::to_string(r) + " of " + std::to_string(ranks));
    const auto& result = results[static_cast<size_t>(r)];
    ASSERT_TRUE(result.isOk()) << result.status().message();
    const LossyStats& s = result->stats;
    EXPECT_EQ(s.ranks, ranks);
    // All ranks together: rank 0 shares the Dag, the others send what they find.
    EXPECT_EQ(s.sentBytes, results[0]->stats.sentBytes);
    if (ranks > 1) {
      EXPECT_GT(s.sentBytes, 0u);
    } else {
      EXPECT_EQ(s.sentBytes, 0u);
    }
    if (r != 0) {
      EXPECT_TRUE(result->dag.empty());
      continue;
    }
    EXPECT_TRUE(identicalDags(reference.dag, result->dag));
    EXPECT_EQ(s.voxels, reference.stats.voxels);
    EXPECT_EQ(s.voxelsChanged, reference.stats.voxelsChanged);
    EXPECT_EQ(s.merges, reference.stats.merges);
    EXPECT_EQ(s.gain, reference.stats.gain);
    EXPECT_EQ(s.selections, reference.stats.selections);
    ASSERT_EQ(s.heights.size(), reference.stats.heights.size());
    for (size_t k = 0; k < s.heights.size(); ++k) {
      const LossyHeightStats &a = s.heights[k], &b = reference.stats.heights[k];
      SCOPED_TRACE("height " + std::to_string(b.height));
      EXPECT_EQ(a.candidates, b.candidates);
      expectSameCounts(a, b);
      EXPECT_EQ(a.nodesAfter, b.nodesAfter);
    }
  }
}

struct Case {
  std::string name;
  LossyOptions options;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  LossyOptions paper;
  paper.method = LossyMethod::kPaper;
  out.push_back({"paper", paper});
  LossyOptions paperBudget = paper;
  paperBudget.maxError = 0.002;
  paperBudget.memoryLimit = 64 * 1024;  // batches of 64 candidates
  out.push_back({"paper, budget, small batches", paperBudget});
  LossyOptions rd;
  rd.minGain = 1.0;
  out.push_back({"rd", rd});
  LossyOptions rdLoose = rd;
  rdLoose.looseTopology = 2;
  out.push_back({"rd, loose topology 2", rdLoose});
  LossyOptions rdBudget;
  rdBudget.maxError = 0.004;
  out.push_back({"rd, error budget, lists kept", rdBudget});
  LossyOptions rdBudgetSearched = rdBudget;
  rdBudgetSearched.memoryLimit = 1024;  // the lists found again for each try
  out.push_back({"rd, error budget, lists found again", rdBudgetSearched});
  LossyOptions rdBytes;
  rdBytes.maxBytes = 1;  // set per scene below
  out.push_back({"rd, byte budget", rdBytes});
  LossyOptions rdTurned = rd;
  rdTurned.transforms = LossyTransforms::kAll;
  out.push_back({"rd, merges up to a symmetry", rdTurned});
  return out;
}

TEST(DistributedLossy, EveryMethodGivesTheOneProcessResultOnAnyRankCount) {
  const Dag dag = buildFromVoxels(7, noisyShell(7, 57));
  for (Case c : cases()) {
    SCOPED_TRACE(c.name);
    c.options.threads = 2;
    if (c.options.maxBytes > 0) {
      const auto lossless = encodedBytes(dag, c.options.bytesEncoding, 1);
      ASSERT_TRUE(lossless.isOk());
      c.options.maxBytes = *lossless * 97 / 100;
    }
    const auto reference = compressLossy(dag, c.options);
    ASSERT_TRUE(reference.isOk()) << reference.status().message();
    ASSERT_GT(reference->stats.merges, 0u);
    for (int ranks : {1, 2, 3}) expectOneResult(onRanks(ranks, dag, c.options), *reference);
  }
}

TEST(DistributedLossy, MoreRanksThanWorkAndAConsumedInput) {
  // Four ranks on a scene whose heights have fewer groups than ranks, and
  // the overload that consumes its input.
  const Dag dag = buildFromVoxels(5, noisyShell(5, 3));
  for (LossyMethod method : {LossyMethod::kPaper, LossyMethod::kRateDistortion}) {
    LossyOptions o;
    o.method = method;
    o.minGain = 0.5;
    const auto reference = compressLossy(dag, o);
    ASSERT_TRUE(reference.isOk());
    expectOneResult(onRanks(4, dag, o, true), *reference);
  }
  // An empty scene: nothing to share but its shape.
  const Dag empty = emptyDag(6);
  const auto none = compressLossy(empty, LossyOptions{});
  ASSERT_TRUE(none.isOk());
  expectOneResult(onRanks(2, empty, LossyOptions{}), *none);
}

TEST(DistributedLossy, EveryRankReturnsRankZerosFailure) {
  const Dag dag = buildFromVoxels(6, noisyShell(6, 9));
  // Bad options, found by every rank.
  LossyOptions bad;
  bad.inflation = 0.5;
  for (const auto& r : onRanks(3, dag, bad)) {
    ASSERT_FALSE(r.isOk());
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(r.status().message(), HasSubstr("inflation"));
  }
  // A Dag that is not canonical, which only rank 0 holds.
  Dag loose = dag;
  loose.leaves.push_back(loose.leaves[0]);
  for (const auto& r : onRanks(2, loose, LossyOptions{})) {
    ASSERT_FALSE(r.isOk());
    EXPECT_THAT(r.status().message(), HasSubstr("rank 0: the lossy pass needs a canonical Dag"));
  }
  // Rank 0's progress callback cancels, part way through each method.
  for (LossyMethod method : {LossyMethod::kPaper, LossyMethod::kRateDistortion}) {
    for (int after : {0, 2}) {
      std::atomic<int> calls{0};
      LossyOptions o;
      o.method = method;
      o.progress = [&](const Progress&) { return calls++ < after; };
      for (const auto& r : onRanks(3, dag, o)) {
        ASSERT_FALSE(r.isOk());
        EXPECT_EQ(r.status().code(), StatusCode::kCancelled) << r.status().message();
      }
    }
  }
}

}  // namespace
}  // namespace lsvdag::testing
