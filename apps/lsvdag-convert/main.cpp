// lsvdag-convert: meshes, OpenVDB grids and the paper tool's .svdag files to
// .lsvdag, and .lsvdag back to .vdb and .svdag. The command line is cli.cpp,
// the conversion pipeline.cpp, the summary and --stats-json report.cpp.
#include <iostream>

#include "app_support.h"
#include "cli.h"
#include "pipeline.h"
#include "report.h"

static int mainBody(int argc, char** argv) {
  using namespace lsvdag;
  const std::string program = "lsvdag-convert";
  convert::Options o;
  if (int rc = convert::parseCommandLine(argc, argv, o); rc >= 0) return rc;

  app::ProgressBar bar(!o.quiet);
  std::string usage;
  Result<convert::Run> r = convert::run(o, bar, &usage);
  if (!r) return usage.empty() ? app::fail(program, r.status()) : app::usage(program, usage);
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
