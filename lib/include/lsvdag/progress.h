// Progress reporting from long-running library calls to the caller (apps draw bars).
#pragma once

#include <cstdint>
#include <functional>

namespace lsvdag {

struct Progress {
  const char* phase = "";  // e.g. "voxelize", "merge", "write"; static storage
  uint64_t done = 0;       // units finished in this phase
  uint64_t total = 0;      // units in this phase (0 when unknown)
  // voxels produced so far in this phase (0 when the phase does not count them)
  uint64_t voxels = 0;
};

/// Called from the thread that started the operation. Return false to cancel:
/// the operation then stops soon and returns StatusCode::kCancelled.
using ProgressCallback = std::function<bool(const Progress&)>;

}  // namespace lsvdag
