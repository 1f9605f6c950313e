// lsvdag-convert under faults: a file-size limit (`ulimit -f`, the same
// EFBIG a full disk gives as ENOSPC) at several points of every output format
// and of the spill files, and reads and writes failing at chosen calls through
// an injected I/O layer (support/io_faults.cpp): a clear error, exit 1, no
// output and nothing left behind.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

#include "core/file_io.h"
#include "support/run_app.h"
#include "support/test_support.h"

namespace lsvdag::testing {
namespace {

const std::string kConvert = LSVDAG_CONVERT_EXE;
const std::string kSample = LSVDAG_SAMPLE_MESH;
const std::string kIoFaults = LSVDAG_IO_FAULTS;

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
      {"scene.nvdb", {}},
      {"mask.nvdb", {"--nvdb-type", "mask"}},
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

// Allocations that fail (a small `ulimit -v`) while building, in the lossy
// pass and in the OpenVDB and NanoVDB exports: "out of memory", exit 1,
// nothing left.
// (AddressSanitizer needs far more address space than any such limit.)
TEST(ConvertFaults, OutOfMemoryIsAClearErrorThatLeavesNothing) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "address-space limits do not apply under AddressSanitizer";
#else
  TempDir dir;
  const std::string scene = dir.file("scene.lsvdag");
  ASSERT_EQ(runApp(kConvert, {kSample, scene, "--levels", "10", "-q"}).exitCode, 0);
  TempDir out;
  struct Case {
    std::vector<std::string> args;
    uint64_t kib;
  } cases[] = {
      {{kSample, out.file("a.lsvdag"), "--levels", "12", "-q"}, 160000},
      {{kSample, out.file("b.lsvdag"), "--levels", "12", "-q"}, 300000},
      {{kSample, out.file("c.lsvdag"), "--levels", "11", "--lossy", "-q"}, 160000},
      {{scene, out.file("d.vdb"), "-q"}, 130000},
      {{scene, out.file("e.nvdb"), "-q"}, 200000},
  };
  // Where exactly memory runs out depends on the machine's libraries: each
  // run either succeeds or fails cleanly, and most here run out.
  int outOfMemory = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args[1] + " at ulimit -v " + std::to_string(c.kib));
    RunLimits limits;
    limits.addressSpaceKiB = c.kib;
    const AppRun r = runApp(kConvert, c.args, limits);
    EXPECT_TRUE(r.exitCode == 0 || r.exitCode == 1) << r.exitCode << ": " << r.err;
    if (r.exitCode == 1) {
      ++outOfMemory;
      EXPECT_TRUE(has(r.err, "out of memory") || has(r.err, "Cannot allocate memory")) << r.err;
      EXPECT_FALSE(fileExists(c.args[1]));
    }
    for (const std::string& n : listDir(out.path())) {
      EXPECT_EQ(n.find(".tmp-"), std::string::npos) << "left behind: " << n;
    }
  }
  EXPECT_GE(outOfMemory, 2);
#endif
}

// Writers of the same output at the same time: one complete file wins,
// never a mix, and no temporary file stays.
TEST(ConvertFaults, ConcurrentWritersLeaveOneCompleteFile) {
  TempDir dir;
  const std::string out = dir.file("shared.lsvdag");
  const std::vector<std::string> levels = {"9", "10", "9", "10"};
  std::vector<std::string> expected;
  for (const char* l : {"9", "10"}) {
    const std::string ref = dir.file(std::string("ref") + l + ".lsvdag");
    ASSERT_EQ(runApp(kConvert, {kSample, ref, "--levels", l, "-q"}).exitCode, 0);
    expected.push_back(readBytes(ref));
  }
  for (int round = 0; round < 5; ++round) {
    std::vector<pid_t> pids;
    for (const std::string& l : levels) {
      const pid_t pid = ::fork();
      if (pid == 0) {
        ::execl(kConvert.c_str(), kConvert.c_str(), kSample.c_str(), out.c_str(), "--levels",
                l.c_str(), "-q", "-f", static_cast<char*>(nullptr));
        ::_exit(127);
      }
      pids.push_back(pid);
    }
    for (pid_t pid : pids) {
      int status = 0;
      ::waitpid(pid, &status, 0);
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    }
    const std::string got = readBytes(out);
    EXPECT_TRUE(got == expected[0] || got == expected[1]) << "a mix of " << got.size() << " bytes";
    for (const std::string& n : listDir(dir.path())) {
      EXPECT_EQ(n.find(".tmp-"), std::string::npos) << "left behind: " << n;
    }
  }
}

// The tag of a process of this host that has ended: "HOST-PID" with the pid
// of a child that has exited and been reaped.
std::string deadProcessTag() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  const std::string own = detail::processTag();
  return own.substr(0, own.rfind('-') + 1) + std::to_string(child);
}

// What a run killed with SIGKILL leaves (its temporary output, its spill
// files) is removed by the next run in the same folders; the files of running
// processes and of other hosts are not touched.
TEST(ConvertFaults, ALaterRunRemovesWhatAKilledRunLeft) {
  TempDir dir;
  const std::string spill = dir.file("spill");
  ASSERT_EQ(runApp("/bin/mkdir", {spill}).exitCode, 0);
  const std::string dead = deadProcessTag();
  const std::string live = detail::processTag();  // this test runs
  const std::vector<std::string> stale = {".out.lsvdag.tmp-" + dead + "-0",
                                          ".out.lsvdag.tmp-" + dead + "-7"};
  const std::vector<std::string> kept = {".out.lsvdag.tmp-" + live + "-0",
                                         ".out.lsvdag.tmp-otherhost-1-0",
                                         ".other.lsvdag.tmp-" + dead + "-0"};
  for (const std::string& n : stale) dir.write(n, "partial");
  for (const std::string& n : kept) dir.write(n, "partial");
  const std::string staleSpill = "spill/lsvdag-spill-" + dead + "-AbC123";
  const std::string liveSpill = "spill/lsvdag-spill-" + live + "-XyZ789";
  dir.write(staleSpill, "spilled");
  dir.write(liveSpill, "spilled");

  AppRun r = runApp(kConvert, {kSample, dir.file("out.lsvdag"), "--levels", "8", "-q",
                               "--memory-limit", "1K", "--tmpdir", spill});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const std::string& n : stale) EXPECT_FALSE(fileExists(dir.file(n))) << n;
  for (const std::string& n : kept) EXPECT_TRUE(fileExists(dir.file(n))) << n;
  EXPECT_FALSE(fileExists(dir.file(staleSpill)));
  EXPECT_TRUE(fileExists(dir.file(liveSpill)));
}

// The injected I/O layer: `files` is "spill" or "output", `op` "read" or
// "write"; `at` > 0 fails that watched call with `error`, `shorten` makes
// every watched call partial. The count of watched calls goes to `countFile`.
RunLimits injected(const std::string& files, const std::string& op, uint64_t at,
                   const std::string& error = "EIO", bool shorten = false,
                   const std::string& countFile = "") {
  RunLimits limits;
  limits.environment = {"LD_PRELOAD=" + kIoFaults, "LSVDAG_FAULT_FILES=" + files,
                        "LSVDAG_FAULT_OP=" + op, "LSVDAG_FAULT_AT=" + std::to_string(at),
                        "LSVDAG_FAULT_ERRNO=" + error,
                        std::string("LSVDAG_FAULT_SHORT=") + (shorten ? "1" : "0"),
                        // An instrumented tool: the layer is loaded before the runtime.
                        "ASAN_OPTIONS=verify_asan_link_order=0"};
  if (!countFile.empty()) limits.environment.push_back("LSVDAG_FAULT_COUNT=" + countFile);
  return limits;
}

// Options that make a conversion of the sample spill thousands of times
// (2,808 spill reads, 1,632 writes: every table is spilled), --levels first.
std::vector<std::string> spillingOptions() {
  return {"--levels", "8", "--memory-limit", "1K", "--chunk-levels", "5"};
}

// How many watched calls a run makes (with none failing); the run succeeds.
uint64_t watchedCalls(const std::vector<std::string>& args, const std::string& files,
                      const std::string& op) {
  TempDir counts;
  const std::string countFile = counts.file("count");
  const AppRun r = runApp(kConvert, args, injected(files, op, 0, "EIO", false, countFile));
  EXPECT_EQ(r.exitCode, 0) << r.err;
  return std::stoull("0" + readBytes(countFile));
}

// Call numbers from 1 to n: all of them when there are few, else the first
// ones, the last ones and `spread` evenly between (with 0: the first, the
// middle one and the last).
std::vector<uint64_t> failurePoints(uint64_t n, uint64_t spread) {
  std::vector<uint64_t> k;
  if (n <= spread + 4) {
    for (uint64_t i = 1; i <= n; ++i) k.push_back(i);
    return k;
  }
  if (spread == 0) return {1, n / 2, n};
  k = {1, 2, n - 1, n};
  for (uint64_t i = 1; i <= spread; ++i) k.push_back(1 + (n - 1) * i / (spread + 1));
  std::sort(k.begin(), k.end());
  k.erase(std::unique(k.begin(), k.end()), k.end());
  return k;
}

const char* errorText(const std::string& error) {
  return std::strerror(error == "ENOSPC" ? ENOSPC : EIO);
}

// A spill file whose read or write fails at any point of the build, of the
// external sorts and of the lossy pass: exit 1 with the spill file, the call
// and the reason named, no output, and no spill file left.
TEST(ConvertFaults, SpillReadsAndWritesFailingAtAnyCallLeaveNothing) {
  TempDir dir;
  const std::string spill = dir.file("spill");
  ASSERT_EQ(runApp("/bin/mkdir", {spill}).exitCode, 0);
  const std::string out = dir.file("out.lsvdag");
  int runs = 0;
  for (const char* lossy : {"", "--lossy"}) {
    std::vector<std::string> args = {kSample, out, "-q", "-f", "--tmpdir", spill};
    const std::vector<std::string> spilling = spillingOptions();
    args.insert(args.end(), spilling.begin(), spilling.end());
    if (*lossy) args.push_back(lossy);
    for (const std::string op : {"read", "write"}) {
      if (kSanitized && *lossy && op == "write") continue;
      const uint64_t n = watchedCalls(args, "spill", op);
      ASSERT_GT(n, 100u) << "the run must spill: " << op;
      ASSERT_EQ(::unlink(out.c_str()), 0);
      for (const uint64_t k : failurePoints(n, kSanitized ? 0 : 8)) {
        const std::string error = k % 2 ? "EIO" : "ENOSPC";
        SCOPED_TRACE(std::string(lossy) + " spill " + op + " " + std::to_string(k) + " of " +
                     std::to_string(n) + ": " + error);
        const AppRun r = runApp(kConvert, args, injected("spill", op, k, error));
        ++runs;
        EXPECT_EQ(r.exitCode, 1) << r.err;
        EXPECT_TRUE(has(r.err, "spill file " + spill + "/lsvdag-spill-")) << r.err;
        EXPECT_TRUE(has(r.err, op + " failed: " + errorText(error))) << r.err;
        EXPECT_TRUE(listDir(spill).empty()) << "left: " << listDir(spill).size();
        EXPECT_FALSE(fileExists(out));
        EXPECT_EQ(listDir(dir.path()), std::vector<std::string>{"spill"});
      }
    }
  }
  EXPECT_GE(runs, kSanitized ? 9 : 40);
}

// A write of the output failing at each call (all of them for the small
// outputs, a spread for the big ones), in every output format: exit 1 with
// the output and the reason named, and no file left.
TEST(ConvertFaults, OutputWritesFailingAtAnyCallOfEveryFormatLeaveNothing) {
  for (const Output& o : outputs()) {
    TempDir dir;
    const std::string out = dir.file(o.name);
    const uint64_t n = watchedCalls(convertArgs(out, o), "output", "write");
    ASSERT_GE(n, 1u) << o.name;
    ASSERT_EQ(::unlink(out.c_str()), 0);
    for (const uint64_t k : failurePoints(n, kSanitized ? 0 : 6)) {
      const std::string error = k % 2 ? "ENOSPC" : "EIO";
      SCOPED_TRACE(o.name + ": write " + std::to_string(k) + " of " + std::to_string(n) + ": " +
                   error);
      const AppRun r = runApp(kConvert, convertArgs(out, o), injected("output", "write", k, error));
      EXPECT_EQ(r.exitCode, 1) << r.err;
      EXPECT_TRUE(has(r.err, o.name)) << r.err;
      EXPECT_TRUE(has(r.err, errorText(error))) << r.err;
      EXPECT_TRUE(listDir(dir.path()).empty()) << "left: " << listDir(dir.path()).size();
    }
  }
}

// Reads and writes that move fewer bytes than asked (as after a signal, or
// on some file systems) change nothing: the same bytes as an undisturbed run.
TEST(ConvertFaults, PartialReadsAndWritesGiveTheSameFile) {
  TempDir dir;
  const std::string spill = dir.file("spill");
  ASSERT_EQ(runApp("/bin/mkdir", {spill}).exitCode, 0);
  // Spill files bigger than a read's buffer (the calls are cut only then).
  const std::string levels = "11";
  const std::vector<std::string> spilling = {"--memory-limit", "8M", "--chunk-levels", "6",
                                             "--tmpdir",       spill};
  struct Case {
    Output output;
    std::string files, op;
  };
  std::vector<Case> cases = {{{"spilled.lsvdag", spilling, levels.c_str()}, "spill", "read"}};
  if (!kSanitized) {
    cases.push_back({{"spilled.lsvdag", spilling, levels.c_str()}, "spill", "write"});
    std::vector<std::string> lossySpilling = spilling;
    lossySpilling.push_back("--lossy");
    cases.push_back({{"lossy.lsvdag", lossySpilling, levels.c_str()}, "spill", "read"});
  }
  for (const Output& o : outputs()) {
    const bool few = o.name == "raw.lsvdag" || o.name == "scene.vdb" || o.name == "scene.nvdb";
    if (!kSanitized || few) cases.push_back({o, "output", "write"});
  }
  // A .vdb file holds a random UUID at bytes 21 to 56: it is left out.
  const auto content = [](const std::string& path) {
    std::string bytes = readBytes(path);
    if (path.size() > 4 && path.compare(path.size() - 4, 4, ".vdb") == 0 && bytes.size() > 57) {
      bytes.replace(21, 36, 36, '\0');
    }
    return bytes;
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    SCOPED_TRACE(c.output.name + ": partial " + c.files + " " + c.op + "s");
    const std::string plain = dir.file(std::to_string(i) + "-plain-" + c.output.name);
    const std::string partial = dir.file(std::to_string(i) + "-partial-" + c.output.name);
    const std::string plainCount = dir.file("plain-count"), partialCount = dir.file("count");
    AppRun r = runApp(kConvert, convertArgs(plain, c.output),
                      injected(c.files, c.op, 0, "EIO", false, plainCount));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    r = runApp(kConvert, convertArgs(partial, c.output),
               injected(c.files, c.op, 0, "EIO", true, partialCount));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    // The calls were cut short: more of them moved the same bytes.
    EXPECT_GT(std::stoull(readBytes(partialCount)), std::stoull(readBytes(plainCount)));
    EXPECT_FALSE(readBytes(plain).empty());
    EXPECT_TRUE(content(plain) == content(partial));
    EXPECT_TRUE(listDir(spill).empty());
  }
}

}  // namespace
}  // namespace lsvdag::testing
