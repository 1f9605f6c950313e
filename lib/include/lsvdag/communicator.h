// The collectives a build across processes needs (docs/distributed.md). The
// library uses no transport of its own: lsvdag/mpi.h adapts an MPI
// communicator to this interface, and a program may adapt any other.
#pragma once

#include <cstdint>
#include <vector>

#include "lsvdag/api.h"
#include "lsvdag/status.h"

namespace lsvdag {

/// A fixed group of ranks 0 .. size()-1 that call the same collectives in the
/// same order, each with its own data. Every call is collective: every rank
/// makes it, and it returns when this rank's part is done. An implementation
/// is used by one thread at a time.
class LSVDAG_API Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;

  /// All to all: `send` holds one block per rank, back to back, of
  /// sendCounts[j] bytes for rank j (sendCounts has size() entries). On return
  /// `recv` holds the blocks the ranks sent to this one, in rank order, of
  /// recvCounts[j] bytes from rank j.
  virtual Status exchange(const std::vector<uint8_t>& send, const std::vector<uint64_t>& sendCounts,
                          std::vector<uint8_t>& recv, std::vector<uint64_t>& recvCounts) = 0;

  /// Every rank's `send`, on every rank: `recv` holds them in rank order,
  /// recvCounts[j] bytes from rank j.
  virtual Status allGather(const std::vector<uint8_t>& send, std::vector<uint8_t>& recv,
                           std::vector<uint64_t>& recvCounts) = 0;

  /// Every rank's `send` on rank `root` only, as allGather() gives them;
  /// the other ranks' `recv` and `recvCounts` are left empty.
  virtual Status gather(int root, const std::vector<uint8_t>& send, std::vector<uint8_t>& recv,
                        std::vector<uint64_t>& recvCounts) = 0;
};

}  // namespace lsvdag
