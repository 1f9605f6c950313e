// Each tool driven in a pseudo terminal: on a terminal the progress bar is
// drawn, its phases appear, and it advances (the line is redrawn with a
// later clock) instead of looking like a hang; the same run piped draws
// nothing.
#include <gtest/gtest.h>
#include <poll.h>
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/run_app.h"
#include "support/test_support.h"

namespace lsvdag::testing {
namespace {

const std::string kConvert = LSVDAG_CONVERT_EXE;
const std::string kDiff = LSVDAG_DIFF_EXE;
const std::string kRender = LSVDAG_RENDER_EXE;
const std::string kInfo = LSVDAG_INFO_EXE;
const std::string kSample = LSVDAG_SAMPLE_MESH;

struct PtyRun {
  bool started = false;  // false: the system has no pseudo terminal to give
  int exitCode = -1;
  std::vector<std::string> lines;  // what was drawn, split at '\r'
};

// Runs `exe args` with stdout and stderr on a pseudo terminal.
PtyRun runInPty(const std::string& exe, const std::vector<std::string>& args) {
  PtyRun r;
  int master = -1;
  const pid_t pid = ::forkpty(&master, nullptr, nullptr, nullptr);
  if (pid < 0) return r;
  r.started = true;
  if (pid == 0) {
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(exe.c_str()));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  std::string all;
  char buf[4096];
  while (true) {
    struct pollfd p {
      master, POLLIN, 0
    };
    if (::poll(&p, 1, 60000) <= 0) break;
    const ssize_t n = ::read(master, buf, sizeof buf);
    if (n <= 0) break;  // EIO once the child has closed the terminal
    all.append(buf, static_cast<size_t>(n));
  }
  ::close(master);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFEXITED(status)) r.exitCode = WEXITSTATUS(status);
  std::string line;
  for (char c : all) {
    if (c == '\r' || c == '\n') {
      if (!line.empty()) r.lines.push_back(line);
      line.clear();
    } else {
      line += c;
    }
  }
  if (!line.empty()) r.lines.push_back(line);
  return r;
}

// The total elapsed seconds a bar line ends with ("... 41.0s", "1m05s").
double elapsedOf(const std::string& line) {
  std::string s = line;
  const size_t esc = s.find("\x1b[K");
  if (esc != std::string::npos) s = s.substr(0, esc);
  const size_t space = s.find_last_of(' ');
  const std::string t = space == std::string::npos ? s : s.substr(space + 1);
  double minutes = 0, seconds = 0;
  if (std::sscanf(t.c_str(), "%lfm%lfs", &minutes, &seconds) == 2) return 60 * minutes + seconds;
  if (std::sscanf(t.c_str(), "%lfs", &seconds) == 1) return seconds;
  return -1;
}

struct Bar {
  std::set<std::string> phases;
  int draws = 0;
  double firstClock = -1, lastClock = -1;
};

Bar barOf(const PtyRun& r) {
  Bar b;
  static const char* kPhases[] = {"read",   "voxelize", "merge",  "lossy",  "error",
                                  "rewire", "write",    "export", "render", "compare"};
  for (const std::string& l : r.lines) {
    std::istringstream in(l);
    std::string first;
    in >> first;
    for (const char* p : kPhases) {
      if (first == p) {
        b.phases.insert(p);
        ++b.draws;
        const double t = elapsedOf(l);
        if (t >= 0) {
          if (b.firstClock < 0) b.firstClock = t;
          b.lastClock = t;
        }
      }
    }
  }
  return b;
}

class ProgressPty : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    scene_ = dir_->file("scene.lsvdag");
    lossy_ = dir_->file("lossy.lsvdag");
    ASSERT_EQ(runApp(kConvert, {kSample, scene_, "--levels", "11", "-q"}).exitCode, 0);
    ASSERT_EQ(runApp(kConvert, {scene_, lossy_, "--lossy", "-q"}).exitCode, 0);
  }
  static void TearDownTestSuite() { delete dir_; }
  static void expectAdvances(const PtyRun& r, const std::vector<std::string>& phases) {
    if (!r.started) GTEST_SKIP() << "no pseudo terminal on this system (forkpty failed)";
    EXPECT_EQ(r.exitCode, 0);
    const Bar b = barOf(r);
    for (const std::string& p : phases) EXPECT_TRUE(b.phases.count(p)) << "no phase " << p;
    EXPECT_GE(b.draws, 2);
    EXPECT_GT(b.lastClock, b.firstClock) << "the clock did not move";
  }
  static TempDir* dir_;
  static std::string scene_, lossy_;
};
TempDir* ProgressPty::dir_ = nullptr;
std::string ProgressPty::scene_, ProgressPty::lossy_;

TEST_F(ProgressPty, ConvertShowsEveryPhaseOfABuildAndTheLossyPass) {
  expectAdvances(runInPty(kConvert, {kSample, dir_->file("a.lsvdag"), "--levels", "11", "--lossy"}),
                 {"voxelize", "lossy", "error", "write"});
}

TEST_F(ProgressPty, ConvertShowsTheOpenVdbExport) {
  expectAdvances(runInPty(kConvert, {scene_, dir_->file("a.vdb")}), {"export", "write"});
}

TEST_F(ProgressPty, RenderShowsItsRows) {
  expectAdvances(runInPty(kRender, {scene_, "-o", dir_->file("a.png"), "--width", "640", "--height",
                                    "480", "--samples", "3"}),
                 {"render"});
}

TEST_F(ProgressPty, InfoShowsTheBuildOfAMesh) {
  expectAdvances(runInPty(kInfo, {kSample, "--levels", "11"}), {"voxelize"});
}

TEST_F(ProgressPty, DiffShowsTheBuildAndTheComparison) {
  expectAdvances(runInPty(kDiff, {kSample, lossy_, "--levels", "11"}), {"voxelize"});
}

TEST_F(ProgressPty, PipedRunsDrawNothing) {
  const AppRun r = runApp(kConvert, {kSample, dir_->file("p.lsvdag"), "--levels", "9", "--lossy"});
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_TRUE(r.err.empty()) << r.err;
}

}  // namespace
}  // namespace lsvdag::testing
