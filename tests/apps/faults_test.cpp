// lsvdag-convert under faults: a file-size limit (`ulimit -f`, the same
// EFBIG a full disk gives as ENOSPC) at several points of every output format
// and of the spill files: a clear error, exit 1, no output and nothing left
// behind.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "support/run_app.h"
#include "support/test_support.h"

namespace lsvdag::testing {
namespace {

const std::string kConvert = LSVDAG_CONVERT_EXE;
const std::string kSample = LSVDAG_SAMPLE_MESH;

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

struct Output {
  std::string name;
  std::vector<std::string> options;
  const char* levels = "9";
};

const std::vector<Output>& outputs() {
  static const std::vector<Output> all = {
      // Past the encoder's 1 MiB block buffer: a write fails while NODE streams.
      {"raw.lsvdag", {}, "10"},
      {"zstd.lsvdag", {"--zstd"}},
      {"compact.lsvdag", {"--encoding", "compact"}},
      {"symmetric-cross.lsvdag", {"--encoding", "symmetric-cross"}},
      {"lossy.lsvdag", {"--lossy"}},
      {"scene.svdag", {}},
      {"scene.esvdag", {}},
      {"scene.ssvdag", {}},
      {"scene.vdb", {}},
  };
  return all;
}

std::vector<std::string> convertArgs(const std::string& out, const Output& o) {
  std::vector<std::string> args = {kSample, out, "--levels", o.levels, "-q"};
  args.insert(args.end(), o.options.begin(), o.options.end());
  return args;
}

TEST(ConvertFaults, FileSizeLimitAtEveryStageOfEveryOutputLeavesNothing) {
  for (const Output& o : outputs()) {
    SCOPED_TRACE(o.name);
    TempDir full;
    const std::string fullPath = full.file(o.name);
    AppRun r = runApp(kConvert, convertArgs(fullPath, o));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const uint64_t kib = readBytes(fullPath).size() / 1024;
    ASSERT_GE(kib, 8u) << "the sample must be big enough to fail at several points";
    // The first block, the middle and the last block short of the end.
    for (const uint64_t limit : {uint64_t{1}, kib / 2, kib - 1}) {
      SCOPED_TRACE("ulimit -f " + std::to_string(limit));
      TempDir dir;
      const std::string out = dir.file(o.name);
      RunLimits limits;
      limits.fileSizeKiB = limit;
      r = runApp(kConvert, convertArgs(out, o), limits);
      EXPECT_EQ(r.exitCode, 1) << r.err;
      EXPECT_TRUE(has(r.err, "File too large")) << r.err;
      EXPECT_TRUE(has(r.err, o.name)) << r.err;
      EXPECT_TRUE(listDir(dir.path()).empty()) << "left: " << listDir(dir.path()).size();
    }
  }
}

TEST(ConvertFaults, SpillWriteFailureLeavesNoSpillFiles) {
  TempDir dir;
  const std::string spill = dir.file("spill");
  ASSERT_EQ(runApp("/bin/mkdir", {spill}).exitCode, 0);
  const std::string out = dir.file("out.lsvdag");
  for (const char* lossy : {"", "--lossy"}) {
    SCOPED_TRACE(lossy);
    std::vector<std::string> args = {
        kSample,    out,   "--levels",       "11", "-q", "--memory-limit", "8M",
        "--tmpdir", spill, "--chunk-levels", "6"};
    if (*lossy) args.push_back(lossy);
    RunLimits limits;
    limits.fileSizeKiB = 4;
    AppRun r = runApp(kConvert, args, limits);
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_TRUE(has(r.err, "spill file")) << r.err;
    EXPECT_TRUE(has(r.err, "File too large")) << r.err;
    EXPECT_TRUE(listDir(spill).empty());
    EXPECT_FALSE(fileExists(out));
  }
}

}  // namespace
}  // namespace lsvdag::testing
