// lsvdag::mpi — a Communicator over MPI (docs/distributed.md), for building
// a scene across processes with buildDag(): every rank of the MPI
// communicator calls buildDag() with the same source and options and
// BuildOptions::communicator pointing at its MpiCommunicator.
//
// The program initializes MPI (MPI_Init_thread with at least
// MPI_THREAD_FUNNELED: only the thread that called buildDag() talks to MPI)
// and finalizes it after the MpiCommunicator is gone. MPI's own error
// handler stays in place: a lost rank or link ends the job, as MPI jobs end.
#pragma once

#include <mpi.h>

#include <cstdint>
#include <vector>

#include "lsvdag/api.h"
#include "lsvdag/communicator.h"

namespace lsvdag {

class LSVDAG_API MpiCommunicator final : public Communicator {
 public:
  /// Duplicates `comm` (collective over it), so that the build's messages
  /// never meet the program's own.
  explicit MpiCommunicator(MPI_Comm comm = MPI_COMM_WORLD);
  ~MpiCommunicator() override;
  MpiCommunicator(const MpiCommunicator&) = delete;
  MpiCommunicator& operator=(const MpiCommunicator&) = delete;

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  Status exchange(const std::vector<uint8_t>& send, const std::vector<uint64_t>& sendCounts,
                  std::vector<uint8_t>& recv, std::vector<uint64_t>& recvCounts) override;
  Status allGather(const std::vector<uint8_t>& send, std::vector<uint8_t>& recv,
                   std::vector<uint64_t>& recvCounts) override;
  Status gather(int root, const std::vector<uint8_t>& send, std::vector<uint8_t>& recv,
                std::vector<uint64_t>& recvCounts) override;

  /// Collectives made so far (each call above counts one).
  uint64_t calls() const { return calls_; }

 private:
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  uint64_t calls_ = 0;
};

}  // namespace lsvdag
