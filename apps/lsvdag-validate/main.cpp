// lsvdag-validate: checks a .lsvdag file. Exit status 0 valid, 1 invalid or
// unreadable, 2 usage error.
#include <iostream>
#include <string>

#include "CLI/CLI.hpp"
#include "app_support.h"
#include "lsvdag/format.h"

static int mainBody(int argc, char** argv) {
  using namespace lsvdag;
  const std::string program = "lsvdag-validate";
  CLI::App app{
      "Validates a .lsvdag file. By default every byte is checked: the header and table "
      "of contents, section checksums, every section, node and pointer, padding, and "
      "canonical form. --quick checks only the header and table of contents (fast, "
      "constant time). Exit status: 0 valid, 1 invalid or cannot be read (the message says "
      "which check failed, where), 2 usage error.",
      program};
  std::string path;
  bool quick = false;
  bool full = false;
  app.add_option("file", path, "The .lsvdag file")->required();
  CLI::Option* quickFlag =
      app.add_flag("--quick", quick, "Check only the header and table of contents");
  app.add_flag("--full", full, "Check every byte of the file (the default)")->excludes(quickFlag);
  app.set_version_flag("--version", app::versionLine(program));
  if (const int rc = app::parseCommandLine(app, argc, argv); rc >= 0) return rc;
  if (const int rc = app::refuseStandardStreams(program, {path}); rc >= 0) return rc;

  Result<ValidationReport> report =
      validateFile(path, quick ? ValidationMode::kQuick : ValidationMode::kFull);
  if (!report) {
    std::cerr << program << ": " << report.status().message() << "\n";
    return app::kExitFailure;  // invalid, or cannot be read: as every tool
  }
  const ValidationReport& r = *report;
  if (r.version.minor > kFormatVersion.minor) {
    std::cerr << program << ": note: " << path << " is format " << formatVersionString(r.version)
              << ", newer than this validator (" << formatVersionString(kFormatVersion)
              << "); parts it does not know were not checked\n";
  }
  std::cout << path << ": valid (";
  if (r.mode == ValidationMode::kFull) {
    std::cout << "full check: format " << formatVersionString(r.version) << ", " << r.levels
              << " levels, " << r.nodes << " nodes, " << r.voxels << " voxels, " << r.sectionCount
              << " sections, " << r.fileBytes << " bytes";
  } else {
    std::cout << "header and table of contents: format " << formatVersionString(r.version) << ", "
              << r.sectionCount << " sections, " << r.fileBytes
              << " bytes; run without --quick to check every byte";
  }
  std::cout << ")\n";
  return app::kExitOk;
}

int main(int argc, char** argv) {
  return lsvdag::app::runGuarded("lsvdag-validate", [&] { return mainBody(argc, argv); });
}
