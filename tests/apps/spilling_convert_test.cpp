// lsvdag-convert under a memory limit: byte-identical outputs (lossless,
// lossy, .vdb) with level tables spilled to disk, and clear errors for a bad
// limit or an unusable --tmpdir.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "support/run_app.h"
#include "support/test_support.h"

namespace lsvdag {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

#ifdef LSVDAG_CONVERT_EXE
const std::string kConvert = LSVDAG_CONVERT_EXE;
const std::string kSample = LSVDAG_SAMPLE_MESH;

uint64_t jsonNumber(const std::string& json, const std::string& key) {
  const size_t at = json.find("\"" + key + "\":");
  if (at == std::string::npos) return UINT64_MAX;
  return std::stoull(json.substr(at + key.size() + 3));
}

TEST(SpillingConvert, OutputIsByteIdenticalWithATinyMemoryLimit) {
  TempDir dir, spill;
  const std::string plain = dir.file("plain.lsvdag");
  testing::AppRun r = testing::runApp(kConvert, {kSample, plain, "--levels", "8", "-q"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const std::vector<std::string>& extra :
       std::vector<std::vector<std::string>>{{}, {"--chunk-levels", "5", "-j", "2"}}) {
    const std::string out = dir.file("spilled.lsvdag");
    const std::string stats = dir.file("stats.json");
    std::vector<std::string> args = {kSample,          out,   "--levels", "8",
                                     "--memory-limit", "1K",  "--tmpdir", spill.path(),
                                     "--stats-json",   stats, "-q",       "-f"};
    args.insert(args.end(), extra.begin(), extra.end());
    r = testing::runApp(kConvert, args);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(testing::readBytes(out), testing::readBytes(plain));
    const std::string json = testing::readBytes(stats);
    EXPECT_GT(jsonNumber(json, "spill_bytes"), 0u) << json;
    EXPECT_GE(jsonNumber(json, "spill_runs"), extra.empty() ? 1u : 2u) << json;
    EXPECT_TRUE(testing::listDir(spill.path()).empty());
  }
  const std::string stats = dir.file("plain.json");
  r = testing::runApp(kConvert,
                      {kSample, plain, "--levels", "6", "--stats-json", stats, "-q", "-f"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(jsonNumber(testing::readBytes(stats), "spill_runs"), 0u);
}

TEST(SpillingConvert, LossyAndVdbOutputsAreByteIdenticalWithATinyMemoryLimit) {
  TempDir dir, spill;
  // Lossy: the build spills and the lossy pass works in its smallest batches.
  const std::string plain = dir.file("plain.lsvdag"), tiny = dir.file("tiny.lsvdag");
  testing::AppRun r = testing::runApp(kConvert, {kSample, plain, "--levels", "8", "--lossy", "-q"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::string stats = dir.file("stats.json");
  r = testing::runApp(kConvert, {kSample, tiny, "--levels", "8", "--lossy", "--memory-limit", "1K",
                                 "--tmpdir", spill.path(), "--stats-json", stats, "-q"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_GT(jsonNumber(testing::readBytes(stats), "spill_bytes"), 0u);
  EXPECT_GT(jsonNumber(testing::readBytes(stats), "merges"), 0u);
  EXPECT_EQ(testing::readBytes(tiny), testing::readBytes(plain));
  EXPECT_TRUE(testing::listDir(spill.path()).empty());

  // OpenVDB input: the scene exported as a grid, imported with and without a limit.
  const std::string vdb = dir.file("scene.vdb");
  r = testing::runApp(kConvert, {plain, vdb, "-q"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::string fromVdb = dir.file("from-vdb.lsvdag"),
                    fromVdbTiny = dir.file("tiny-vdb.lsvdag");
  r = testing::runApp(kConvert, {vdb, fromVdb, "-q"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  r = testing::runApp(kConvert, {vdb, fromVdbTiny, "--memory-limit", "1K", "--tmpdir", spill.path(),
                                 "--stats-json", stats, "-q", "-f"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_GT(jsonNumber(testing::readBytes(stats), "spill_bytes"), 0u);
  EXPECT_EQ(testing::readBytes(fromVdbTiny), testing::readBytes(fromVdb));
  EXPECT_TRUE(testing::listDir(spill.path()).empty());
}

TEST(SpillingConvert, ABadMemoryLimitIsAUsageError) {
  TempDir dir;
  const std::string out = dir.file("o.lsvdag");
  for (const char* bad :
       {"", "0", "abc", "4X", "-1", "1.5G", "G", "99999999999999999999", "20000000000000000000K"}) {
    SCOPED_TRACE(bad);
    testing::AppRun r =
        testing::runApp(kConvert, {kSample, out, "--levels", "6", "--memory-limit", bad});
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_THAT(r.err, HasSubstr("--memory-limit"));
    EXPECT_FALSE(testing::fileExists(out));
  }
  for (const char* good : {"100K", "512m", "4G", "123456"}) {
    SCOPED_TRACE(good);
    testing::AppRun r = testing::runApp(kConvert, {kSample, out, "--levels", "6", "--memory-limit",
                                                   good, "--tmpdir", dir.path(), "-q", "-f"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
  }
}

TEST(SpillingConvert, AnUnusableTmpDirExitsOneAndWritesNothing) {
  TempDir dir;
  const std::string out = dir.file("o.lsvdag");
  const std::string missing = dir.file("missing");
  testing::AppRun r = testing::runApp(
      kConvert, {kSample, out, "--levels", "6", "--memory-limit", "1K", "--tmpdir", missing});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_THAT(r.err, HasSubstr(missing));
  EXPECT_FALSE(testing::fileExists(out));
  EXPECT_TRUE(testing::listDir(dir.path()).empty());
  if (geteuid() != 0) {  // root may write to a read-only directory
    const std::string ro = dir.file("ro");
    ASSERT_EQ(mkdir(ro.c_str(), 0555), 0);
    r = testing::runApp(kConvert,
                        {kSample, out, "--levels", "6", "--memory-limit", "1K", "--tmpdir", ro});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_THAT(r.err, HasSubstr(ro));
    EXPECT_FALSE(testing::fileExists(out));
    EXPECT_TRUE(testing::listDir(ro).empty());
  }
}
#endif
}  // namespace
}  // namespace lsvdag
