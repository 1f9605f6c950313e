// lsvdag-convert started by mpirun or srun: the build across the job's ranks
// (docs/distributed.md). Rank 0 does the rest of the conversion and writes
// the output; the other ranks build their share of the chunks and exit.
#pragma once

#include <memory>
#include <string>

#include "lsvdag/communicator.h"

namespace lsvdag::convert {

/// This process's place in a job, from the launcher's environment (Open
/// MPI's OMPI_COMM_WORLD_*, PMI_RANK/PMI_SIZE of MPICH's Hydra and Slurm's
/// PMI, PMIX_RANK with SLURM_NTASKS), known before MPI starts. Outside a job:
/// rank 0 of 1, and launched false.
struct JobPlace {
  bool launched = false;
  int rank = 0, size = 1;
};
JobPlace jobPlace();

/// MPI for the lifetime of the object: initialized by start(), finalized
/// when it is destroyed.
class Ranks {
 public:
  /// Starts MPI; "" on success, else why this build cannot (built without MPI).
  static std::unique_ptr<Ranks> start(int& argc, char**& argv, std::string& error);
  virtual ~Ranks() = default;
  virtual Communicator& communicator() = 0;
  /// Collectives made so far: after the first, every rank reaches the same
  /// outcome, so a failure needs saying by rank 0 only.
  virtual uint64_t collectives() const = 0;
  /// Ends every rank of the job (a failure of this rank alone, before the
  /// ranks could agree on it: the others would wait for it forever).
  [[noreturn]] virtual void abortJob(int code) = 0;
};

}  // namespace lsvdag::convert
