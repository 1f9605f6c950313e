#include "io/vdb/trial_read.h"

#include <fcntl.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <exception>
#include <new>
#include <string>

#include "core/file_io.h"
#include "core/text.h"
#include "io/vdb/vdb_util.h"

#if defined(__SANITIZE_ADDRESS__)
#define LSVDAG_TRIAL_NO_RLIMIT 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define LSVDAG_TRIAL_NO_RLIMIT 1
#endif
#endif

namespace lsvdag::detail {
namespace {

// Touches every value and the topology of a grid of a supported type (the
// others are refused after the read anyway).
template <typename GridT>
bool touchTyped(const openvdb::GridBase::Ptr& base) {
  auto grid = openvdb::gridPtrCast<GridT>(base);
  if (!grid) return false;
  uint64_t sum = 0;
  for (auto leaf = grid->tree().cbeginLeaf(); leaf; ++leaf) {
    sum += leaf->onVoxelCount();
    for (auto v = leaf->cbeginValueAll(); v; ++v) sum += static_cast<bool>(*v) ? 1 : 0;
  }
  for (auto v = grid->cbeginValueOn(); v; ++v) sum += v.isVoxelValue() ? 0 : 1;
  volatile uint64_t sink = sum;
  (void)sink;
  return true;
}

[[noreturn]] void childRead(const std::string& path, const std::string& gridName, int out,
                            uint64_t addressSpace) {
  const int devnull = ::open("/dev/null", O_RDWR);
  if (devnull >= 0) {
    ::dup2(devnull, 1);
    ::dup2(devnull, 2);
  }
  struct rlimit none {
    0, 0
  };
  ::setrlimit(RLIMIT_CORE, &none);
#if !defined(LSVDAG_TRIAL_NO_RLIMIT)
  if (addressSpace != 0) {
    struct rlimit as {
      addressSpace, addressSpace
    };
    ::setrlimit(RLIMIT_AS, &as);
  }
#else
  (void)addressSpace;
#endif
  std::string message;
  int code = 0;
  try {
    openvdb::initialize();
    openvdb::io::File file(path);
    file.setCopyMaxBytes(0);
    file.open(/*delayLoad=*/false);
    openvdb::GridBase::Ptr grid = file.readGrid(gridName);
    file.close();
    if (grid) {
      touchTyped<openvdb::FloatGrid>(grid) || touchTyped<openvdb::DoubleGrid>(grid) ||
          touchTyped<openvdb::BoolGrid>(grid) || touchTyped<openvdb::MaskGrid>(grid);
    }
  } catch (const std::bad_alloc&) {
    message = "memory";
    code = 3;
  } catch (const std::exception& e) {
    message = shortWhat(e);
    code = 2;
  } catch (...) {
    message = "an unknown exception";
    code = 2;
  }
  if (!message.empty())
    (void)writeAllBytes(out, reinterpret_cast<const uint8_t*>(message.data()), message.size(),
                        "pipe");
  ::_exit(code);
}

std::string signalText(int sig) {
  const char* name = ::strsignal(sig);
  return "signal " + std::to_string(sig) + (name != nullptr ? std::string(", ") + name : "");
}

}  // namespace

Status trialReadVdbGrid(const std::string& path, const std::string& gridName,
                        const TrialReadLimits& limits) {
  const std::string context = path + ": grid " + detail::quoted(gridName);
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    return ioError(context + ": cannot start the checking reader: " + systemErrorText(errno));
  }
  const pid_t child = ::fork();
  if (child < 0) {
    const int err = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    return ioError(context + ": cannot start the checking reader: " + systemErrorText(err));
  }
  if (child == 0) {
    ::close(fds[0]);
    childRead(path, gridName, fds[1], limits.addressSpace);
  }
  ::close(fds[1]);

  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  std::string message;
  bool open = true, timedOut = false, stopped = false;
  while (open) {
    struct pollfd p {
      fds[0], POLLIN, 0
    };
    const int ready = ::poll(&p, 1, 100);
    if (ready > 0) {
      char buf[512];
      const ssize_t n = ::read(fds[0], buf, sizeof(buf));
      if (n > 0 && message.size() < 4096) message.append(buf, static_cast<size_t>(n));
      if (n == 0 || (n < 0 && errno != EINTR && errno != EAGAIN)) open = false;
      continue;
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    if (elapsed > limits.seconds) {
      timedOut = true;
      break;
    }
    if (limits.progress && !limits.progress(Progress{"read", 0, 0, 0})) {
      stopped = true;
      break;
    }
  }
  ::close(fds[0]);
  if (timedOut || stopped) ::kill(child, SIGKILL);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (stopped) return cancelled("reading " + context + " was cancelled");
  if (timedOut) {
    return invalidInput(context + ": OpenVDB did not finish reading the grid in " +
                        formatNumber(limits.seconds) +
                        " s; the file is damaged (or, if it is very large, raise the limit)");
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return Status::ok();
  if (WIFEXITED(status) && WEXITSTATUS(status) == 3) {
    return invalidInput(
        context + ": the file is damaged: reading the grid needs more memory than " +
        (limits.addressSpace != 0 ? std::to_string(limits.addressSpace >> 20) + " MiB"
                                  : std::string("there is")));
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 2) {
    return invalidInput(context + ": reading the grid failed: " + message);
  }
  if (WIFSIGNALED(status)) {
    return invalidInput(context + ": the file is damaged: OpenVDB's reader crashed on it (" +
                        signalText(WTERMSIG(status)) + ")");
  }
  return invalidInput(context + ": the file is damaged: OpenVDB's reader failed on it (exit " +
                      std::to_string(WEXITSTATUS(status)) + ")");
}

}  // namespace lsvdag::detail
