// Shared pieces of the command-line apps: exit codes, a terminal progress
// bar, a small JSON writer and CLI11 parsing with the project's exit codes.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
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

/// Makes large allocations (256 KiB and up) come straight from the system,
/// so that freeing them returns the memory at once, instead of glibc's
/// default of raising that threshold up to 32 MiB as the program runs.
void returnLargeFreesPromptly();

/// Hands memory that was freed back to the system (glibc keeps freed heap
/// pages otherwise), so that a phase after a large temporary one starts low.
void releaseFreeMemory();

/// The process's resident memory now, in bytes (0 if unknown).
uint64_t residentBytes();

/// The most resident memory the process has had, in bytes (0 if unknown).
uint64_t peakResidentBytes();

/// "lsvdag-convert 0.1.0 (liblsvdag 0.1.0, .lsvdag format 1.0)"
std::string versionLine(const std::string& program);

/// Parses argv; on --help/--version prints and returns kExitOk, on a usage
/// error prints the message and returns kExitUsage; returns -1 to go on.
int parseCommandLine(CLI::App& app, int argc, char** argv);

/// "--lod 9 exceeds the 6 levels of PATH": the usage error of a level of
/// detail past the scene's levels, in every tool.
std::string lodExceeds(int lod, int levels, const std::string& path);

/// Prints "program: message" and the --help hint on stderr and returns
/// kExitUsage: for an option that does not fit the input, found after
/// reading it, as for one CLI11 refuses.
int usage(const std::string& program, const std::string& message);

/// Runs a tool's `body` and returns its exit status; an allocation that
/// fails anywhere (an exception past the library's own handling) ends it
/// with "program: out of memory ..." and kExitFailure instead of an abort,
/// its temporary and spill files removed as the stack unwinds.
int runGuarded(const std::string& program, const std::function<int()>& body);

/// A usage error (kExitUsage, with the reason) when one of `paths` is "-":
/// no tool reads standard input or writes standard output for a scene (a
/// .lsvdag file is mapped and seeked, an output is written beside its path
/// and renamed into place); -1 otherwise.
int refuseStandardStreams(const std::string& program, const std::vector<std::string>& paths);

/// A usage error (kExitUsage) when one of `outputs` ({path, what}: "output",
/// "--stats-json"; empty paths are skipped) exists, as a file, a folder or a
/// link, and `force` is false: an existing file is kept, as gzip and zstd
/// do, and the message says how to overwrite it; -1 otherwise.
int refuseExistingOutputs(const std::string& program,
                          const std::vector<std::pair<std::string, std::string>>& outputs,
                          bool force);

/// Prints "program: message" on stderr and returns kExitFailure (or
/// "program: interrupted" and kExitInterrupted after a signal).
int fail(const std::string& program, const Status& status);

/// The text of one progress-bar line, without the leading "\r" and the
/// clear-to-end-of-line escape. `phaseSeconds` is the time spent in the
/// current phase, `totalSeconds` the time since the bar was created.
/// With p.total > 0 (one line, split here):
///   "voxelize   [#########.....................]  31.2% chunk 1234/3956"
///   "  12.3 M voxels/s  ETA 1m05s  41.0s"
/// "chunk" only for the "voxelize" phase; the voxel rate (voxels / phaseSeconds,
/// K/M/G suffix) only when p.voxels > 0 and phaseSeconds > 0; the ETA
/// (phaseSeconds * (total - done) / done) only when 0 < done < total and
/// phaseSeconds >= 1; last the total elapsed time.
/// With p.total == 0: "write      12  3.4s" (the voxel rate before the
/// elapsed time when p.voxels > 0).
std::string formatProgress(const Progress& p, double phaseSeconds, double totalSeconds);

/// "45s", "1m05s", "1h02m".
std::string formatDuration(double seconds);

/// A one-line progress bar on stderr, drawn only when stderr is a terminal
/// and not disabled; silent when piped. While a phase reports nothing, a
/// thread redraws the line twice a second, so that its clocks keep moving.
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled);
  /// Draws nothing and installs no signal handler: each progress report goes
  /// to `forward`, whose false cancels the work (for callers such as the
  /// Python module, which handle Ctrl-C themselves).
  explicit ProgressBar(ProgressCallback forward);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  /// A callback to hand to the library.
  ProgressCallback callback();
  void update(const Progress& p);
  /// Clears the bar line.
  void finish();

 private:
  void draw(const Progress& p, std::chrono::steady_clock::time_point now);  // mutex_ held
  void tick();

  std::mutex mutex_;
  std::condition_variable wake_;
  std::thread ticker_;
  bool stop_ = false;
  Progress lastProgress_;
  bool enabled_;
  ProgressCallback forward_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_;
  std::chrono::steady_clock::time_point phaseStart_;  // start of the current phase
  std::string phase_;                                 // name of the current phase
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

/// Writes `text` to `path` through detail::replaceFileAtomically(): a
/// temporary file of a unique name beside it, flushed to disk and renamed into
/// place, so a failure leaves `path` as it was. kIoError naming the path.
Status writeTextFile(const std::string& path, const std::string& text);

}  // namespace lsvdag::app
