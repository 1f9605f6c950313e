// lsvdag-validate: checks a .lsvdag file. Exit status 0 valid, 1 invalid,
// 2 unreadable file or usage error.
#include <iostream>
#include <string>

#include "CLI/CLI.hpp"
#include "app_support.h"
#include "lsvdag/format.h"

int main(int argc, char** argv) {
  using namespace lsvdag;
  const std::string program = "lsvdag-validate";
  CLI::App app{
      "Validates a .lsvdag file. By default only the header and table of contents are "
      "checked (fast, constant time); --full checks every byte: section checksums, "
      "every node and pointer, padding, and canonical form.",
      program};
  std::string path;
  bool full = false;
  app.add_option("file", path, "The .lsvdag file")->required();
  app.add_flag("--full", full, "Check every byte of the file, not only the header");
  app.set_version_flag("--version", app::versionLine(program));
  if (const int rc = app::parseCommandLine(app, argc, argv); rc >= 0) return rc;

  Result<ValidationReport> report = validateFile(path, full);
  if (!report) {
    std::cerr << program << ": " << report.status().message() << "\n";
    return report.status().code() == StatusCode::kIoError ? app::kExitUsage : app::kExitFailure;
  }
  const ValidationReport& r = *report;
  if (r.version.minor > kFormatVersion.minor) {
    std::cerr << program << ": note: " << path << " is format " << formatVersionString(r.version)
              << ", newer than this validator (" << formatVersionString(kFormatVersion)
              << "); parts it does not know were not checked\n";
  }
  std::cout << path << ": valid (";
  if (r.full) {
    std::cout << "full check: format " << formatVersionString(r.version) << ", " << r.levels
              << " levels, " << r.nodes << " nodes, " << r.voxels << " voxels, " << r.sectionCount
              << " sections, " << r.fileBytes << " bytes";
  } else {
    std::cout << "header and table of contents: format " << formatVersionString(r.version) << ", "
              << r.sectionCount << " sections, " << r.fileBytes
              << " bytes; --full checks every byte";
  }
  std::cout << ")\n";
  return app::kExitOk;
}
