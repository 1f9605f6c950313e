// lsvdag-convert under mpirun (docs/distributed.md): 1, 2 and 3 ranks on this
// machine (--oversubscribe) write the file one process writes, byte for
// byte, for meshes and .vdb input, lossless and lossy; a rank that fails or
// dies fails the job with no output.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "support/run_app.h"
#include "support/test_support.h"

namespace lsvdag::testing {
namespace {

const std::string kConvert = LSVDAG_CONVERT_EXE;
const std::string kSample = LSVDAG_SAMPLE_MESH;
const std::string kMpirun = LSVDAG_MPIEXEC;

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

size_t countOf(const std::string& s, const std::string& part) {
  size_t n = 0;
  for (size_t at = s.find(part); at != std::string::npos; at = s.find(part, at + 1)) ++n;
  return n;
}

RunLimits mpiEnvironment() {
  RunLimits l;
  // The CI machine runs as root; Open MPI asks for both to allow it. In a
  // container that forbids reading another process's memory, Open MPI's
  // shared-memory transport fails with its single-copy mode: copy twice.
  l.environment = {"OMPI_ALLOW_RUN_AS_ROOT=1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1",
                   "OMPI_MCA_rmaps_base_oversubscribe=1",
                   "OMPI_MCA_btl_vader_single_copy_mechanism=none"};
  return l;
}

AppRun onRanks(int ranks, const std::vector<std::string>& args) {
  std::vector<std::string> all = {"--oversubscribe", "-np", std::to_string(ranks), kConvert};
  all.insert(all.end(), args.begin(), args.end());
  return runApp(kMpirun, all, mpiEnvironment());
}

// One process, then 1, 2 and 3 ranks: the same bytes each time.
void expectSameFileOnRanks(const TempDir& dir, const std::string& input,
                           const std::vector<std::string>& options, const std::string& ext,
                           bool built = true) {
  static int calls = 0;
  const std::string tag = std::to_string(++calls);
  const std::string single = dir.file("single" + tag + ext);
  std::vector<std::string> args = {input, single};
  args.insert(args.end(), options.begin(), options.end());
  AppRun one = runApp(kConvert, args);
  ASSERT_EQ(one.exitCode, 0) << one.err;
  const std::string expected = readBytes(single);
  ASSERT_FALSE(expected.empty());
  for (int ranks : {1, 2, 3}) {
    SCOPED_TRACE(std::to_string(ranks) + " ranks");
    const std::string out = dir.file("ranks" + std::to_string(ranks) + "-" + tag + ext);
    args[1] = out;
    AppRun r = onRanks(ranks, args);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(readBytes(out) == expected) << "the file differs from one process's";
    // One summary, from rank 0.
    EXPECT_EQ(countOf(r.out, "bytes written"), 1u) << r.out;
    if (ranks > 1 && built) {
      EXPECT_TRUE(has(r.out, "built across " + std::to_string(ranks) + " ranks"));
    }
    // The lossy pass runs across the ranks, whatever the input.
    const bool lossy = std::find(options.begin(), options.end(), "--lossy") != options.end();
    EXPECT_EQ(has(r.out, "lossy pass across " + std::to_string(ranks) + " ranks"),
              lossy && ranks > 1)
        << r.out;
  }
}

TEST(ConvertMpi, MeshesAreIdenticalToOneProcess) {
  TempDir dir;
  expectSameFileOnRanks(dir, kSample, {"--levels", "8"}, ".lsvdag");
  // With level tables spilled to disk on every rank.
  expectSameFileOnRanks(
      dir, kSample,
      {"--levels", "9", "--chunk-levels", "5", "--memory-limit", "256K", "--tmpdir", dir.path()},
      ".lsvdag");
}

TEST(ConvertMpi, LossyIsIdenticalToOneProcess) {
  TempDir dir;
  expectSameFileOnRanks(dir, kSample, {"--levels", "8", "--lossy"}, ".lsvdag");
  expectSameFileOnRanks(dir, kSample, {"--levels", "8", "--lossy", "--max-error", "0.01", "--zstd"},
                        ".lsvdag");
  expectSameFileOnRanks(dir, kSample, {"--levels", "8", "--lossy", "--method", "paper"}, ".lsvdag");
}

TEST(ConvertMpi, VdbInputIsIdenticalToOneProcess) {
  TempDir dir;
  const std::string vdb = dir.file("in.vdb");
  AppRun made = runApp(kConvert, {kSample, vdb, "--levels", "8"});
  ASSERT_EQ(made.exitCode, 0) << made.err;
  expectSameFileOnRanks(dir, vdb, {}, ".lsvdag");
  expectSameFileOnRanks(dir, vdb, {"--lossy"}, ".lsvdag");
}

TEST(ConvertMpi, OutputsOtherThanLsvdagAndInputsThatAreNotBuilt) {
  TempDir dir;
  expectSameFileOnRanks(dir, kSample, {"--levels", "7"}, ".svdag");
  const std::string in = dir.file("in.lsvdag");
  ASSERT_EQ(runApp(kConvert, {kSample, in, "--levels", "8"}).exitCode, 0);
  // A .lsvdag input is not built: rank 0 reads it alone, and the ranks
  // share its lossy pass.
  expectSameFileOnRanks(dir, in, {"--lossy"}, ".lsvdag", false);
  expectSameFileOnRanks(dir, in, {"--lossy", "--method", "paper"}, ".lsvdag", false);
}

TEST(ConvertMpi, AnInputRankZeroCannotReadEndsTheJobBeforeTheLossyPass) {
  TempDir dir;
  const std::string in = dir.write("broken.lsvdag", std::string(200, 'x'));
  const std::string out = dir.file("out.lsvdag");
  AppRun r = onRanks(2, {in, out, "--lossy"});
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_EQ(countOf(r.err, "lsvdag-convert: "), 1u) << r.err;
  EXPECT_TRUE(has(r.err, in)) << r.err;
  EXPECT_FALSE(fileExists(out));
}

TEST(ConvertMpi, ARankThatFailsFailsTheJobWithItsReason) {
  TempDir dir;
  const std::string out = dir.file("out.lsvdag");
  const std::string missing = dir.file("no-such-folder");
  // Rank 1 alone spills to a folder that does not exist (its TMPDIR).
  const std::vector<std::string> args = {kSample, out, "--levels", "8", "--memory-limit", "512M"};
  std::vector<std::string> all = {"--oversubscribe",      "-np",   "1", "-x",
                                  "TMPDIR=" + dir.path(), kConvert};
  all.insert(all.end(), args.begin(), args.end());
  all.insert(all.end(), {":", "-np", "1", "-x", "TMPDIR=" + missing, kConvert});
  all.insert(all.end(), args.begin(), args.end());
  AppRun r = runApp(kMpirun, all, mpiEnvironment());
  EXPECT_NE(r.exitCode, 0);
  EXPECT_TRUE(has(r.err, "rank 1: cannot create a spill file in " + missing)) << r.err;
  EXPECT_EQ(countOf(r.err, "rank 1: "), 1u) << r.err;
  EXPECT_FALSE(fileExists(out));
  EXPECT_EQ(listDir(dir.path()).size(), 0u);
}

TEST(ConvertMpi, ARankThatDiesEndsTheJobWithoutOutput) {
  TempDir dir;
  const std::string out = dir.file("out.lsvdag");
  const std::string command = kConvert + " " + kSample + " " + out + " --levels 11 --tmpdir " +
                              dir.path() + " & sleep 0.5; kill -9 $!; wait $!";
  AppRun r = runApp(kMpirun,
                    {"--oversubscribe", "-np", "1", kConvert, kSample, out, "--levels", "11",
                     "--tmpdir", dir.path(), ":", "-np", "1", "sh", "-c", command},
                    mpiEnvironment());
  EXPECT_NE(r.exitCode, 0);
  EXPECT_FALSE(fileExists(out));
  EXPECT_EQ(listDir(dir.path()).size(), 0u) << "a temporary or spill file was left";
}

// The launcher's place comes from its environment (Open MPI's, Hydra's and
// Slurm's PMI, PMIx under Slurm). Set by hand, with no mpirun, MPI starts a
// world of one: a job of one rank converts as one process, and a job of two
// whose MPI sees one is refused, with no output, by the rank 0 of the
// launcher alone (what an MPI that is not the launcher's does).
TEST(ConvertMpi, TheLauncherPlaceMustBeMpis) {
  TempDir dir;
  const std::string single = dir.file("single.lsvdag");
  ASSERT_EQ(runApp(kConvert, {kSample, single, "--levels", "6"}).exitCode, 0);
  const std::vector<std::pair<std::string, std::string>> launchers = {
      {"PMI_SIZE", "PMI_RANK"}, {"SLURM_NTASKS", "PMIX_RANK"}};
  for (const auto& [sizeVar, rankVar] : launchers) {
    SCOPED_TRACE(sizeVar + " and " + rankVar);
    RunLimits one = mpiEnvironment();
    one.environment.push_back(sizeVar + "=1");
    one.environment.push_back(rankVar + "=0");
    const std::string out = dir.file("one-" + sizeVar + ".lsvdag");
    AppRun r = runApp(kConvert, {kSample, out, "--levels", "6"}, one);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(readBytes(out) == readBytes(single));
    for (int rank : {0, 1}) {
      RunLimits two = mpiEnvironment();
      two.environment.push_back(sizeVar + "=2");
      two.environment.push_back(rankVar + "=" + std::to_string(rank));
      const std::string refused = dir.file("two-" + std::to_string(rank) + ".lsvdag");
      AppRun t = runApp(kConvert, {kSample, refused, "--levels", "6"}, two);
      EXPECT_EQ(t.exitCode, 1) << t.err;
      EXPECT_FALSE(fileExists(refused));
      if (rank == 0) {
        EXPECT_TRUE(has(t.err, "as rank 0 of 2, but MPI sees rank 0 of 1")) << t.err;
      } else {
        EXPECT_EQ(t.err, "");
      }
      EXPECT_EQ(t.out, "");
    }
  }
}

TEST(ConvertMpi, UsageErrorsAreSaidOnce) {
  TempDir dir;
  const std::string out = dir.write("out.lsvdag", "keep me");
  AppRun r = onRanks(3, {kSample, out, "--levels", "8"});
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_EQ(countOf(r.err, "exists; it is kept"), 1u) << r.err;
  EXPECT_EQ(readBytes(out), "keep me");
}

}  // namespace
}  // namespace lsvdag::testing
