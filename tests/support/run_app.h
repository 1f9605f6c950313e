// Runs a built app as a separate process and captures what it did.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace lsvdag::testing {

struct AppRun {
  int exitCode = -1;  // -1 if the process did not exit normally
  std::string out, err;
};

/// Limits the run is given by the shell (`ulimit`); 0: none.
struct RunLimits {
  uint64_t fileSizeKiB = 0;              // ulimit -f: a bigger file write fails with EFBIG
  uint64_t addressSpaceKiB = 0;          // ulimit -v: allocations past it fail
  std::vector<std::string> environment;  // "NAME=value" set for the run
};

/// Runs `exe args...` with no stdin; stdout and stderr are captured.
AppRun runApp(const std::string& exe, const std::vector<std::string>& args,
              const RunLimits& limits = {});

/// The whole file as bytes ("" if it cannot be read).
std::string readBytes(const std::string& path);

bool fileExists(const std::string& path);

/// Names of the entries of a directory, sorted.
std::vector<std::string> listDir(const std::string& path);

}  // namespace lsvdag::testing
