#include "app_support.h"

#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <utility>

#include "CLI/CLI.hpp"
#include "core/file_io.h"
#include "core/text.h"
#include "lsvdag/format.h"
#include "lsvdag/version.h"

namespace lsvdag::app {

namespace {

volatile sig_atomic_t gInterrupted = 0;

extern "C" void onInterrupt(int sig) {
  gInterrupted = 1;
  // A second signal takes the default action: the process ends at once.
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  sigaction(sig, &dfl, nullptr);
}

}  // namespace

void installInterruptHandlers() {
  static bool installed = false;
  if (installed) return;
  installed = true;
  struct sigaction sa {};
  sa.sa_handler = onInterrupt;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // A file past `ulimit -f` makes write() fail with EFBIG, reported as an
  // error like a full disk, instead of killing the process.
  signal(SIGXFSZ, SIG_IGN);
}

bool interrupted() { return gInterrupted != 0; }

std::string versionLine(const std::string& program) {
  return program + " " LSVDAG_VERSION_STRING " (liblsvdag " + libraryVersion() +
         ", .lsvdag format " + formatVersionString(kFormatVersion) + ")";
}

int parseCommandLine(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    std::cout << app.help();
    return kExitOk;
  } catch (const CLI::CallForAllHelp& e) {
    std::cout << app.help("", CLI::AppFormatMode::All);
    return kExitOk;
  } catch (const CLI::CallForVersion& e) {
    std::cout << e.what() << "\n";
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    return usage(app.get_name(), e.what());
  }
  return -1;
}

std::string lodExceeds(int lod, int levels, const std::string& path) {
  return "--lod " + std::to_string(lod) + " exceeds the " + std::to_string(levels) + " levels of " +
         path;
}

int usage(const std::string& program, const std::string& message) {
  std::cerr << program << ": " << message << "\nRun with --help for more information.\n";
  return kExitUsage;
}

int runGuarded(const std::string& program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    std::cerr << program
              << ": out of memory: an allocation failed (give the process more memory, or a "
                 "--memory-limit below what it has so that more is spilled to disk); no output "
                 "was written\n";
  } catch (const std::exception& e) {
    std::cerr << program << ": internal error: " << e.what() << "\n";
  }
  return kExitFailure;
}

int refuseStandardStreams(const std::string& program, const std::vector<std::string>& paths) {
  for (const std::string& p : paths) {
    if (p == "-") {
      return usage(program,
                   "'-' (standard input or output) is not supported: scene files are mapped "
                   "and seeked, and outputs are written beside their path and renamed into "
                   "place; give a file path (a pipe can go through a temporary file)");
    }
  }
  return -1;
}

int refuseExistingOutputs(const std::string& program,
                          const std::vector<std::pair<std::string, std::string>>& outputs,
                          bool force) {
  if (force) return -1;
  for (const auto& [path, what] : outputs) {
    std::error_code ec;
    if (!path.empty() && std::filesystem::exists(std::filesystem::symlink_status(path, ec))) {
      return usage(program,
                   what + " '" + path + "' exists; it is kept. Give --force (-f) to overwrite it");
    }
  }
  return -1;
}

int fail(const std::string& program, const Status& status) {
  if (status.code() == StatusCode::kCancelled && interrupted()) {
    std::cerr << program << ": interrupted\n";
    return kExitInterrupted;
  }
  std::cerr << program << ": " << status.message() << "\n";
  return kExitFailure;
}

namespace {

std::string formatRate(double perSecond) {
  static const char* const kSuffix[] = {"", " K", " M", " G"};
  int i = 0;
  while (i < 3 && perSecond >= 1000.0) {
    perSecond /= 1000.0;
    ++i;
  }
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.1f%s", perSecond, kSuffix[i]);
  return buf;
}

}  // namespace

std::string formatDuration(double seconds) {
  const long long s = seconds > 0 ? std::llround(seconds) : 0;
  char buf[48];
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%llds", s);
  } else if (s < 3600) {
    std::snprintf(buf, sizeof buf, "%lldm%02llds", s / 60, s % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", s / 3600, (s / 60) % 60);
  }
  return buf;
}

std::string formatProgress(const Progress& p, double phaseSeconds, double totalSeconds) {
  const char* phase = p.phase ? p.phase : "";
  const auto done = static_cast<unsigned long long>(p.done);
  const auto total = static_cast<unsigned long long>(p.total);
  char buf[96];
  std::string line;
  if (p.total > 0) {
    double f = static_cast<double>(p.done) / static_cast<double>(p.total);
    if (f > 1.0) f = 1.0;
    const int width = 30;
    const int filled = static_cast<int>(f * width);
    std::string bar(static_cast<size_t>(filled), '#');
    bar.resize(width, '.');
    std::snprintf(buf, sizeof buf, "%-10s [%s] %5.1f%% ", phase, bar.c_str(), 100.0 * f);
    line += buf;
    if (std::strcmp(phase, "voxelize") == 0) line += "chunk ";
    std::snprintf(buf, sizeof buf, "%llu/%llu", done, total);
    line += buf;
  } else {
    std::snprintf(buf, sizeof buf, "%-10s %llu", phase, done);
    line += buf;
  }
  if (p.voxels > 0 && phaseSeconds > 0) {
    line += "  " + formatRate(static_cast<double>(p.voxels) / phaseSeconds) + " voxels/s";
  }
  if (p.total > 0 && p.done > 0 && p.done < p.total && phaseSeconds >= 1.0) {
    const double eta =
        phaseSeconds * static_cast<double>(p.total - p.done) / static_cast<double>(p.done);
    line += "  ETA " + formatDuration(eta);
  }
  std::snprintf(buf, sizeof buf, "  %.1fs", totalSeconds);
  line += buf;
  return line;
}

void returnLargeFreesPromptly() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 256 * 1024);
#endif
}

void releaseFreeMemory() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

uint64_t peakResidentBytes() {
  struct rusage u {};
  if (::getrusage(RUSAGE_SELF, &u) != 0) return 0;
  return static_cast<uint64_t>(u.ru_maxrss) * 1024;  // kilobytes on Linux
}

uint64_t residentBytes() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return 0;
  unsigned long long size = 0, resident = 0;
  const int n = std::fscanf(f, "%llu %llu", &size, &resident);
  std::fclose(f);
  if (n != 2) return 0;
  const long page = sysconf(_SC_PAGESIZE);
  return page > 0 ? resident * static_cast<uint64_t>(page) : 0;
}

ProgressBar::ProgressBar(bool enabled)
    : enabled_(enabled && isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()),
      last_(),
      phaseStart_(start_) {
  installInterruptHandlers();
}

ProgressBar::ProgressBar(ProgressCallback forward)
    : enabled_(false),
      forward_(std::move(forward)),
      start_(std::chrono::steady_clock::now()),
      last_(),
      phaseStart_(start_) {}

ProgressBar::~ProgressBar() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (ticker_.joinable()) ticker_.join();
  finish();
}

void ProgressBar::tick() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    wake_.wait_for(lock, std::chrono::milliseconds(500));
    if (stop_) break;
    const auto now = std::chrono::steady_clock::now();
    if (drawn_ && now - last_ >= std::chrono::milliseconds(450)) draw(lastProgress_, now);
  }
}

ProgressCallback ProgressBar::callback() {
  if (forward_) return forward_;
  return [this](const Progress& p) {
    update(p);
    return !interrupted();
  };
}

void ProgressBar::update(const Progress& p) {
  if (forward_) {
    forward_(p);  // a phase's start: cancellation is seen at its next report
    return;
  }
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (!ticker_.joinable()) ticker_ = std::thread([this] { tick(); });
  const auto now = std::chrono::steady_clock::now();
  const char* phase = p.phase ? p.phase : "";
  const bool newPhase = std::strcmp(phase, phase_.c_str()) != 0;
  if (newPhase) {
    phase_ = phase;
    phaseStart_ = now;
  }
  if (drawn_ && !newPhase && p.done != p.total && now - last_ < std::chrono::milliseconds(100)) {
    return;
  }
  lastProgress_ = p;
  lastProgress_.phase = phase_.c_str();
  draw(lastProgress_, now);
}

void ProgressBar::draw(const Progress& p, std::chrono::steady_clock::time_point now) {
  last_ = now;
  const double phaseSeconds = std::chrono::duration<double>(now - phaseStart_).count();
  const double totalSeconds = std::chrono::duration<double>(now - start_).count();
  std::string line = formatProgress(p, phaseSeconds, totalSeconds);
  if (line.size() > 158) line.resize(158);  // keep it to one terminal line's worth
  std::fputs("\r", stderr);
  std::fputs(line.c_str(), stderr);
  std::fputs("\x1b[K", stderr);
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!drawn_) return;
  std::fputs("\r\x1b[K", stderr);
  std::fflush(stderr);
  drawn_ = false;
}

std::string jsonEscape(const std::string& s) {
  std::string out;
  out.reserve(s.size() + 2);
  for (unsigned char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out;
}

void JsonWriter::separate() {
  if (afterKey_) {
    afterKey_ = false;
    return;
  }
  if (!first_.empty()) {
    if (!first_.back()) out_ += ", ";
    first_.back() = false;
  }
}

JsonWriter& JsonWriter::beginObject() {
  separate();
  out_ += "{";
  first_.push_back(true);
  return *this;
}
JsonWriter& JsonWriter::endObject() {
  out_ += "}";
  first_.pop_back();
  return *this;
}
JsonWriter& JsonWriter::beginArray() {
  separate();
  out_ += "[";
  first_.push_back(true);
  return *this;
}
JsonWriter& JsonWriter::endArray() {
  out_ += "]";
  first_.pop_back();
  return *this;
}
JsonWriter& JsonWriter::key(const std::string& k) {
  separate();
  out_ += "\"" + jsonEscape(k) + "\": ";
  afterKey_ = true;
  return *this;
}
JsonWriter& JsonWriter::value(const std::string& v) {
  separate();
  out_ += "\"" + jsonEscape(v) + "\"";
  return *this;
}
JsonWriter& JsonWriter::value(uint64_t v) {
  separate();
  out_ += std::to_string(v);
  return *this;
}
JsonWriter& JsonWriter::value(int64_t v) {
  separate();
  out_ += std::to_string(v);
  return *this;
}
JsonWriter& JsonWriter::value(double v) {
  separate();
  if (!std::isfinite(v)) {
    out_ += "null";
    return *this;
  }
  out_ += detail::formatNumber(v);
  return *this;
}
JsonWriter& JsonWriter::value(bool v) {
  separate();
  out_ += v ? "true" : "false";
  return *this;
}
JsonWriter& JsonWriter::null() {
  separate();
  out_ += "null";
  return *this;
}

Status writeTextFile(const std::string& path, const std::string& text) {
  return detail::replaceFileAtomically(path, [&](int fd, const std::string&) {
    return detail::writeAllBytes(fd, reinterpret_cast<const uint8_t*>(text.data()), text.size(),
                                 path);
  });
}

}  // namespace lsvdag::app
