// lsvdag-convert: meshes, OpenVDB grids and the paper tool's .svdag files to
// .lsvdag, and .lsvdag back to .vdb and .svdag. The command line is cli.cpp,
// the conversion pipeline.cpp, the summary and --stats-json report.cpp, and
// the build across MPI ranks under mpirun ranks.cpp.
#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>

#include "app_support.h"
#include "cli.h"
#include "pipeline.h"
#include "ranks.h"
#include "report.h"

namespace {

// Standard output and error sent to /dev/null while it lives (when `on`).
class Silenced {
 public:
  explicit Silenced(bool on) {
    if (!on) return;
    std::fflush(nullptr);
    out_ = ::dup(1);
    err_ = ::dup(2);
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) {
      ::dup2(null, 1);
      ::dup2(null, 2);
      ::close(null);
    }
  }
  ~Silenced() {
    std::cout.flush();
    std::cerr.flush();
    std::fflush(nullptr);
    if (out_ >= 0) ::dup2(out_, 1), ::close(out_);
    if (err_ >= 0) ::dup2(err_, 2), ::close(err_);
  }
  Silenced(const Silenced&) = delete;
  Silenced& operator=(const Silenced&) = delete;

 private:
  int out_ = -1, err_ = -1;
};

}  // namespace

static int mainBody(int argc, char** argv) {
  using namespace lsvdag;
  const std::string program = "lsvdag-convert";
  const convert::JobPlace place = convert::jobPlace();
  convert::Options o;
  // Every rank finds the same mistakes and says the same notes: rank 0 says
  // them. The others speak only of a failure of their own.
  auto quiet = std::make_unique<Silenced>(place.rank != 0);
  if (int rc = convert::parseCommandLine(argc, argv, o); rc >= 0) {
    // Rank 0 says the mistake and gives the job its exit code. Another rank
    // that failed first would make the launcher end the job, rank 0 with it,
    // before rank 0 could say why: the others end quietly with success.
    return place.rank == 0 ? rc : app::kExitOk;
  }
  std::unique_ptr<convert::Ranks> ranks;
  if (place.launched) {
    std::string error;
    ranks = convert::Ranks::start(argc, argv, error);
    if (!ranks && place.size > 1) {
      if (place.rank == 0) std::cerr << program << ": " << error << "\n";
      return app::kExitFailure;
    }
    if (ranks) {
      // A launcher of another MPI (mpiexec of MPICH under an Open MPI build)
      // starts N processes that each see a world of one: N whole conversions
      // writing the same output. The launcher's place and MPI's must agree.
      const Communicator& c = ranks->communicator();
      if (c.size() != place.size || c.rank() != place.rank) {
        if (place.rank == 0) {
          std::cerr << program << ": the launcher started this process as rank " << place.rank
                    << " of " << place.size << ", but MPI sees rank " << c.rank() << " of "
                    << c.size()
                    << ": start lsvdag-convert with the mpirun or srun of the MPI it was built "
                       "with\n";
        }
        return app::kExitFailure;
      }
      o.in.communicator = &ranks->communicator();
    }
    if (place.rank != 0) o.quiet = true;
  }

  app::ProgressBar bar(!o.quiet);
  std::string usage;
  Result<convert::Run> r = convert::run(o, bar, &usage);
  if (!r) {
    if (!usage.empty()) return app::usage(program, usage);
    if (ranks && ranks->collectives() == 0 && place.size > 1) {
      // This rank failed before the ranks could agree: the others would
      // wait for it.
      quiet.reset();
      std::cerr << program << ": rank " << place.rank << ": " << r.status().message() << "\n";
      ranks->abortJob(app::kExitFailure);
    }
    if (place.rank != 0) return app::kExitFailure;  // rank 0 says why
    return app::fail(program, r.status());
  }
  if (place.rank != 0) return app::kExitOk;  // its share is built; rank 0 writes
  if (Status s = convert::writeStatsJsonOrDropOutput(o, *r); !s.isOk())
    return app::fail(program, s);
  if (!o.quiet) convert::printSummary(o, *r);
  // A limit the run could not hold is said, with the figure that would hold.
  const uint64_t peak = app::peakResidentBytes();
  if (!o.in.memoryLimit.empty() && peak > o.in.memoryLimitBytes) {
    std::cerr << program << ": warning: the run took " << (peak >> 20)
              << " MiB at its peak, more than --memory-limit " << (o.in.memoryLimitBytes >> 20)
              << " MiB: the input and the scene's Dag must fit in memory, so this input needs "
                 "a limit of at least "
              << (peak >> 20) << " MiB\n";
  }
  return app::kExitOk;
}

int main(int argc, char** argv) {
  return lsvdag::app::runGuarded("lsvdag-convert", [&] { return mainBody(argc, argv); });
}
