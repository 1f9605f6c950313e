// An injected I/O layer for the fault tests: a shared object that a test
// loads into a tool with LD_PRELOAD. It wraps read, write, pread and pwrite
// and, for the files it is told to watch, counts the calls and makes one of
// them fail, or makes every call move at most half of its bytes. The tool is
// run unchanged; what it does with the failure is what the test checks.
//
// Set in the environment:
//   LSVDAG_FAULT_FILES  spill   files named lsvdag-spill-* (the spill files)
//                       output  files named .NAME.tmp-* (temporary outputs)
//   LSVDAG_FAULT_OP     read or write: which calls are watched
//   LSVDAG_FAULT_AT     k: the k-th watched call fails (1 is the first); 0 or
//                       unset: none fails
//   LSVDAG_FAULT_ERRNO  the errno of the failure: EIO (default), ENOSPC or EFBIG
//   LSVDAG_FAULT_SHORT  1: every watched call moves at most half of its bytes
//                       (a partial read or write, as a pipe or a signal gives)
//   LSVDAG_FAULT_COUNT  a file that receives the number of watched calls at exit
// Nothing is watched unless LSVDAG_FAULT_FILES and LSVDAG_FAULT_OP are set.
#include <dlfcn.h>
#include <fcntl.h>
#include <sys/types.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

namespace {

using ReadFn = ssize_t (*)(int, void*, size_t);
using WriteFn = ssize_t (*)(int, const void*, size_t);
using PreadFn = ssize_t (*)(int, void*, size_t, off_t);
using PwriteFn = ssize_t (*)(int, const void*, size_t, off_t);

enum class Files { kNone, kSpill, kOutput };

struct Config {
  ReadFn read = nullptr;
  WriteFn write = nullptr;
  PreadFn pread = nullptr;
  PwriteFn pwrite = nullptr;
  Files files = Files::kNone;
  bool watchReads = false, watchWrites = false, shorten = false;
  unsigned long failAt = 0;
  int error = EIO;
  const char* countFile = nullptr;
};

Config config;
std::once_flag configured;
std::atomic<unsigned long> watchedCalls{0};

void configure() {
  config.read = reinterpret_cast<ReadFn>(dlsym(RTLD_NEXT, "read"));
  config.write = reinterpret_cast<WriteFn>(dlsym(RTLD_NEXT, "write"));
  config.pread = reinterpret_cast<PreadFn>(dlsym(RTLD_NEXT, "pread"));
  config.pwrite = reinterpret_cast<PwriteFn>(dlsym(RTLD_NEXT, "pwrite"));
  const char* files = std::getenv("LSVDAG_FAULT_FILES");
  const char* op = std::getenv("LSVDAG_FAULT_OP");
  if (files == nullptr || op == nullptr) return;
  if (std::strcmp(files, "spill") == 0) config.files = Files::kSpill;
  if (std::strcmp(files, "output") == 0) config.files = Files::kOutput;
  config.watchReads = std::strcmp(op, "read") == 0;
  config.watchWrites = std::strcmp(op, "write") == 0;
  if (const char* at = std::getenv("LSVDAG_FAULT_AT"))
    config.failAt = std::strtoul(at, nullptr, 10);
  if (const char* e = std::getenv("LSVDAG_FAULT_ERRNO")) {
    if (std::strcmp(e, "ENOSPC") == 0) config.error = ENOSPC;
    if (std::strcmp(e, "EFBIG") == 0) config.error = EFBIG;
  }
  const char* s = std::getenv("LSVDAG_FAULT_SHORT");
  config.shorten = s != nullptr && std::strcmp(s, "1") == 0;
  config.countFile = std::getenv("LSVDAG_FAULT_COUNT");
}

const Config& get() {
  std::call_once(configured, configure);
  return config;
}

// Whether `fd` is an open file of the watched kind, by its name.
bool watched(int fd) {
  const Config& c = get();
  if (c.files == Files::kNone) return false;
  char link[64], path[4096];
  std::snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
  const ssize_t n = readlink(link, path, sizeof path - 1);
  if (n <= 0) return false;
  path[n] = '\0';
  const char* slash = std::strrchr(path, '/');
  const char* name = slash != nullptr ? slash + 1 : path;
  if (c.files == Files::kSpill) return std::strncmp(name, "lsvdag-spill-", 13) == 0;
  return name[0] == '.' && std::strstr(name, ".tmp-") != nullptr;
}

// For a watched call: false when it is the one that fails (errno set), and
// the byte count it may move.
bool admit(bool isWrite, int fd, size_t& size) {
  const Config& c = get();
  if (!(isWrite ? c.watchWrites : c.watchReads) || !watched(fd)) return true;
  const unsigned long k = ++watchedCalls;
  if (k == c.failAt) {
    errno = c.error;
    return false;
  }
  if (c.shorten && size > 1) size /= 2;
  return true;
}

struct CountAtExit {
  ~CountAtExit() {
    const Config& c = get();
    if (c.countFile == nullptr) return;
    if (FILE* f = std::fopen(c.countFile, "w")) {
      std::fprintf(f, "%lu\n", watchedCalls.load());
      std::fclose(f);
    }
  }
} countAtExit;

}  // namespace

extern "C" {

ssize_t read(int fd, void* data, size_t size) {
  if (!admit(false, fd, size)) return -1;
  return get().read(fd, data, size);
}

ssize_t write(int fd, const void* data, size_t size) {
  if (!admit(true, fd, size)) return -1;
  return get().write(fd, data, size);
}

ssize_t pread(int fd, void* data, size_t size, off_t offset) {
  if (!admit(false, fd, size)) return -1;
  return get().pread(fd, data, size, offset);
}

ssize_t pwrite(int fd, const void* data, size_t size, off_t offset) {
  if (!admit(true, fd, size)) return -1;
  return get().pwrite(fd, data, size, offset);
}

ssize_t pread64(int fd, void* data, size_t size, off_t offset) {
  return pread(fd, data, size, offset);
}

ssize_t pwrite64(int fd, const void* data, size_t size, off_t offset) {
  return pwrite(fd, data, size, offset);
}

}  // extern "C"
