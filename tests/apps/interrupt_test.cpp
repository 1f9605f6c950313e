// lsvdag-convert stopped by SIGINT or SIGTERM: a clean exit, no output, no
// temporary files.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <string>
#include <vector>

#include "support/run_app.h"
#include "support/test_support.h"

namespace lsvdag::testing {
namespace {

const std::string kConvert = LSVDAG_CONVERT_EXE;
const std::string kSample = LSVDAG_SAMPLE_MESH;

struct Stopped {
  int exitCode = -1;  // -1: did not exit normally
  std::string err;
};

// Runs the converter, sends `sig` after `delayMs`, waits for it.
Stopped runAndSignal(const std::vector<std::string>& args, int sig, int delayMs,
                     const std::string& errPath) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    dup2(fd, STDERR_FILENO);
    std::vector<char*> argv{const_cast<char*>(kConvert.c_str())};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(kConvert.c_str(), argv.data());
    _exit(127);
  }
  usleep(static_cast<useconds_t>(delayMs) * 1000);
  kill(pid, sig);
  int status = 0;
  waitpid(pid, &status, 0);
  Stopped s;
  if (WIFEXITED(status)) s.exitCode = WEXITSTATUS(status);
  s.err = readBytes(errPath);
  return s;
}

TEST(ConvertInterrupt, SignalStopsCleanlyAndLeavesNothing) {
  for (int sig : {SIGINT, SIGTERM}) {
    TempDir out, logs;
    const std::string target = out.file("k.lsvdag");
    // About 3 s of work on one thread: voxelizing, then the lossy pass.
    const Stopped s = runAndSignal({kSample, target, "--levels", "12", "-j", "1", "--lossy"}, sig,
                                   500, logs.file("err.txt"));
    ASSERT_NE(s.exitCode, 0) << "the run ended before the signal; make the job longer";
    EXPECT_EQ(s.exitCode, 130) << s.err;
    EXPECT_NE(s.err.find("lsvdag-convert: interrupted"), std::string::npos) << s.err;
    EXPECT_TRUE(listDir(out.path()).empty()) << "left: " << listDir(out.path()).front();
  }
}

}  // namespace
}  // namespace lsvdag::testing
