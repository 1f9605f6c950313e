// A first read of a .vdb grid in a child process. OpenVDB trusts the bytes
// inside a grid: a damaged file can make it abort on an assertion, crash,
// allocate gigabytes or loop. The child reads the whole grid (every value
// buffer) under a memory and a time limit, so that such a file is an error
// of the caller's process, not its end; only after the child succeeded does
// the caller read the grid itself.
#pragma once

#include <cstdint>
#include <string>

#include "lsvdag/progress.h"
#include "lsvdag/status.h"

namespace lsvdag::detail {

struct TrialReadLimits {
  /// The child's address space (RLIMIT_AS), in bytes; 0: none. Not applied
  /// in AddressSanitizer builds, whose shadow memory needs more (there the
  /// sanitizer's own allocation limits apply).
  uint64_t addressSpace = 0;
  /// Wall-clock seconds before the child is killed.
  double seconds = 60;
  /// Called about ten times a second while the child reads ("read" phase,
  /// no total); returning false kills the child and the read is cancelled.
  ProgressCallback progress;
};

/// Reads grid `gridName` of the .vdb file at `path` in a forked child, with
/// its output and error streams closed. Ok when the child read every value
/// of the grid; kInvalidInput naming the path and the grid when the reader
/// threw (its message), crashed (the signal), ran past the memory limit
/// (std::bad_alloc) or the time limit; kCancelled when `progress` said stop;
/// kIoError when no child could be started.
Status trialReadVdbGrid(const std::string& path, const std::string& gridName,
                        const TrialReadLimits& limits);

}  // namespace lsvdag::detail
