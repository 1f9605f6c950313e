// A Communicator over threads of one process, for tests of the build across
// ranks without MPI: runOnRanks(n, fn) calls fn(comm) on n threads, one rank
// each, and returns when all have returned.
#pragma once

#include <functional>

#include "lsvdag/communicator.h"

namespace lsvdag::testing {

/// Calls fn on `ranks` threads, each with the Communicator of its rank.
void runOnRanks(int ranks, const std::function<void(Communicator&)>& fn);

}  // namespace lsvdag::testing
