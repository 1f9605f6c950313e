#include "ranks.h"

#include <cstdlib>
#include <string>

#if LSVDAG_CONVERT_MPI
#include "lsvdag/mpi.h"
#endif

namespace lsvdag::convert {
namespace {

bool envInt(const char* name, int& out) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return false;
  char* end = nullptr;
  const long n = std::strtol(v, &end, 10);
  if (*end != '\0' || n < 0 || n > 1 << 24) return false;
  out = static_cast<int>(n);
  return true;
}

#if LSVDAG_CONVERT_MPI
class MpiRanks final : public Ranks {
 public:
  MpiRanks() : comm_(std::make_unique<MpiCommunicator>(MPI_COMM_WORLD)) {}
  ~MpiRanks() override {
    comm_.reset();
    MPI_Finalize();
  }
  Communicator& communicator() override { return *comm_; }
  uint64_t collectives() const override { return comm_->calls(); }
  [[noreturn]] void abortJob(int code) override {
    MPI_Abort(MPI_COMM_WORLD, code);
    std::_Exit(code);
  }

 private:
  std::unique_ptr<MpiCommunicator> comm_;
};
#endif

}  // namespace

JobPlace jobPlace() {
  JobPlace p;
  if (envInt("OMPI_COMM_WORLD_SIZE", p.size) && envInt("OMPI_COMM_WORLD_RANK", p.rank)) {
    p.launched = true;
  } else if (envInt("PMI_SIZE", p.size) && envInt("PMI_RANK", p.rank)) {
    p.launched = true;
  } else if (envInt("SLURM_NTASKS", p.size) && envInt("PMIX_RANK", p.rank)) {
    p.launched = true;
  } else {
    p = JobPlace{};
  }
  if (p.size < 1 || p.rank >= p.size) p = JobPlace{};
  return p;
}

std::unique_ptr<Ranks> Ranks::start(int& argc, char**& argv, std::string& error) {
#if LSVDAG_CONVERT_MPI
  int provided = 0;
  if (MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
    error = "MPI could not be initialized";
    return nullptr;
  }
  return std::make_unique<MpiRanks>();
#else
  (void)argc;
  (void)argv;
  error =
      "this lsvdag-convert was built without MPI (LSVDAG_BUILD_MPI, libopenmpi-dev): run it "
      "without mpirun, or rebuild it with MPI";
  return nullptr;
#endif
}

}  // namespace lsvdag::convert
