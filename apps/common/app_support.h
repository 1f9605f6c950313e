// Shared pieces of the command-line apps: exit codes, a terminal progress
// bar, a small JSON writer and CLI11 parsing with the project's exit codes.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "lsvdag/progress.h"
#include "lsvdag/status.h"

namespace CLI {
class App;
}

namespace lsvdag::app {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;
constexpr int kExitInterrupted = 130;  // 128 + SIGINT, as shells report it

/// Makes SIGINT and SIGTERM ask the running operation to stop: progress
/// callbacks from ProgressBar then return false, the library cancels and
/// cleans up (no partial output, no temporary or spill files) and fail()
/// reports "interrupted" with kExitInterrupted. A second signal ends the
/// process at once. Idempotent; ProgressBar installs it.
void installInterruptHandlers();
bool interrupted();

/// "lsvdag-convert 0.1.0 (liblsvdag 0.1.0, .lsvdag format 1.0)"
std::string versionLine(const std::string& program);

/// Parses argv; on --help/--version prints and returns kExitOk, on a usage
/// error prints the message and returns kExitUsage; returns -1 to go on.
int parseCommandLine(CLI::App& app, int argc, char** argv);

/// Prints "program: message" on stderr and returns kExitFailure (or
/// "program: interrupted" and kExitInterrupted after a signal).
int fail(const std::string& program, const Status& status);

/// A one-line progress bar on stderr, drawn only when stderr is a terminal
/// and not disabled; silent when piped.
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled);
  ~ProgressBar();
  /// A callback to hand to the library.
  ProgressCallback callback();
  void update(const Progress& p);
  /// Clears the bar line.
  void finish();

 private:
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

/// Minimal JSON output with correct string escaping.
class JsonWriter {
 public:
  JsonWriter& beginObject();
  JsonWriter& endObject();
  JsonWriter& beginArray();
  JsonWriter& endArray();
  JsonWriter& key(const std::string& k);
  JsonWriter& value(const std::string& v);
  JsonWriter& value(const char* v) { return value(std::string(v)); }
  JsonWriter& value(uint64_t v);
  JsonWriter& value(int64_t v);
  JsonWriter& value(int v) { return value(static_cast<int64_t>(v)); }
  JsonWriter& value(uint32_t v) { return value(static_cast<uint64_t>(v)); }
  JsonWriter& value(double v);
  JsonWriter& value(bool v);
  JsonWriter& null();
  const std::string& str() const { return out_; }

 private:
  void separate();
  std::string out_;
  std::vector<bool> first_;  // per open container: no element written yet
  bool afterKey_ = false;
};

std::string jsonEscape(const std::string& s);

/// Writes `text` to `path` (temporary file + rename). kIoError on failure.
Status writeTextFile(const std::string& path, const std::string& text);

}  // namespace lsvdag::app
