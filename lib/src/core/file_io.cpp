#include "core/file_io.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <system_error>

namespace lsvdag::detail {
namespace {

// Closes and removes the temporary file unless release() is called.
class TempFile {
 public:
  TempFile(std::string path, int fd) : path_(std::move(path)), fd_(fd) {}
  ~TempFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!path_.empty()) ::unlink(path_.c_str());
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;

  int fd() const { return fd_; }
  const std::string& path() const { return path_; }
  /// Closes the descriptor; returns the errno of a failed close, or 0.
  int close() {
    const int r = ::close(fd_);
    fd_ = -1;
    return r == 0 ? 0 : errno;
  }
  void release() { path_.clear(); }

 private:
  std::string path_;
  int fd_;
};

// Distinguishes temporary files of concurrent writers within one process
// (the pid distinguishes processes); it carries no other state.
std::atomic<unsigned> tempCounter{0};

}  // namespace

std::string systemErrorText(int err) { return std::generic_category().message(err); }

namespace {

std::string hostTag() {
  char name[256] = {};
  if (::gethostname(name, sizeof(name) - 1) != 0 || name[0] == '\0') return "host";
  std::string tag;
  for (const char* c = name; *c != '\0' && tag.size() < 64; ++c) {
    const bool keep = (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') ||
                      (*c >= '0' && *c <= '9') || *c == '.' || *c == '-';
    tag += keep ? *c : '_';
  }
  return tag;
}

}  // namespace

std::string processTag() { return hostTag() + "-" + std::to_string(::getpid()); }

size_t removeStaleFiles(const std::string& dir, const std::string& prefix) {
  const std::string host = hostTag();
  const std::string folder = dir.empty() ? "." : dir;
  DIR* d = ::opendir(folder.c_str());
  if (d == nullptr) return 0;
  std::vector<std::string> stale;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    // HOST-PID-SUFFIX, read from the right (HOST may hold '-').
    const std::string rest = name.substr(prefix.size());
    const size_t suffixDash = rest.rfind('-');
    if (suffixDash == std::string::npos || suffixDash == 0) continue;
    const size_t pidDash = rest.rfind('-', suffixDash - 1);
    if (pidDash == std::string::npos || rest.substr(0, pidDash) != host) continue;
    const std::string pidText = rest.substr(pidDash + 1, suffixDash - pidDash - 1);
    if (pidText.empty() || pidText.size() > 9 ||
        pidText.find_first_not_of("0123456789") != std::string::npos) {
      continue;
    }
    const long pid = std::strtol(pidText.c_str(), nullptr, 10);
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // still runs
    stale.push_back(name);
  }
  ::closedir(d);
  size_t removed = 0;
  for (const std::string& name : stale) {
    if (::unlink((folder + "/" + name).c_str()) == 0) ++removed;
  }
  return removed;
}

Result<int> openRegularFile(const std::string& path, uint64_t* size) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return ioError(path + ": cannot open: " + systemErrorText(errno));
  struct stat st;
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    return ioError(path + ": cannot stat: " + systemErrorText(err));
  }
  if (S_ISDIR(st.st_mode) || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return ioError(path + (S_ISDIR(st.st_mode) ? ": is a directory" : ": not a regular file"));
  }
  *size = static_cast<uint64_t>(st.st_size);
  return fd;
}

Result<std::vector<uint8_t>> readWholeFile(const std::string& path, const char* what) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (st.type() == std::filesystem::file_type::not_found) return ioError(path + ": no such file");
  if (ec) return ioError(path + ": cannot access: " + ec.message());
  if (std::filesystem::is_directory(st)) {
    return ioError(path + ": is a directory, not a " + std::string(what));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return ioError(path + ": cannot open file for reading");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) return ioError(path + ": cannot determine the file size");
  in.seekg(0, std::ios::beg);
  std::vector<uint8_t> data(static_cast<size_t>(size));
  if (size > 0 && !in.read(reinterpret_cast<char*>(data.data()), size)) {
    return ioError(path + ": read failed");
  }
  return data;
}

Status writeAllBytes(int fd, const uint8_t* data, size_t size, const std::string& path) {
  size_t done = 0;
  while (done < size) {
    const size_t want = std::min<size_t>(size - done, size_t{1} << 30);
    const ssize_t n = ::write(fd, data + done, want);
    if (n < 0) {
      if (errno == EINTR) continue;
      return ioError(path + ": write failed after " + std::to_string(done) + " of " +
                     std::to_string(size) + " bytes: " + systemErrorText(errno));
    }
    if (n == 0) {
      return ioError(path + ": write made no progress after " + std::to_string(done) + " bytes");
    }
    done += static_cast<size_t>(n);
  }
  return Status::ok();
}

Status writeAllBytesAt(int fd, const uint8_t* data, size_t size, uint64_t offset,
                       const std::string& path) {
  size_t done = 0;
  while (done < size) {
    const size_t want = std::min<size_t>(size - done, size_t{1} << 30);
    const ssize_t n = ::pwrite(fd, data + done, want, static_cast<off_t>(offset + done));
    if (n < 0) {
      if (errno == EINTR) continue;
      return ioError(path + ": write at offset " + std::to_string(offset + done) +
                     " failed: " + systemErrorText(errno));
    }
    if (n == 0)
      return ioError(path + ": write made no progress at offset " + std::to_string(offset + done));
    done += static_cast<size_t>(n);
  }
  return Status::ok();
}

Status replaceFileAtomically(
    const std::string& path,
    const std::function<Status(int fd, const std::string& tempPath)>& fill) {
  if (path.empty()) return ioError("cannot write a file with an empty path");
  // A link is followed: the file it names is replaced, beside itself.
  std::string target = path;
  mode_t keepMode = 0;
  bool keep = false;
  struct stat st;
  if (::lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) {
    char* resolved = ::realpath(path.c_str(), nullptr);
    if (resolved == nullptr) {
      return ioError(path + ": a symbolic link to " +
                     (errno == ENOENT ? std::string("nothing") : systemErrorText(errno)) +
                     " (the output is written to the file a link names)");
    }
    target = resolved;
    std::free(resolved);
  }
  if (::stat(target.c_str(), &st) == 0 && S_ISREG(st.st_mode)) {
    keep = true;
    keepMode = st.st_mode & 07777;
  }
  const size_t slash = target.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : target.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? target : target.substr(slash + 1);
  if (base.empty() || base == "." || base == "..") return ioError(path + ": is a directory");

  const std::string prefix = "." + base + ".tmp-";
  removeStaleFiles(dir, prefix);
  const std::string tag = processTag();
  int fd = -1;
  std::string temp;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    temp = dir + prefix + tag + "-" + std::to_string(tempCounter.fetch_add(1));
    fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) {
      return ioError(path + ": cannot create a temporary file in " +
                     (dir.empty() ? std::string("the current directory") : dir) + ": " +
                     systemErrorText(errno));
    }
  }
  if (fd < 0) return ioError(path + ": cannot create a temporary file (all names taken)");
  TempFile tmp(temp, fd);
  if (keep && ::fchmod(tmp.fd(), keepMode) != 0) {
    return ioError(path +
                   ": cannot give the new file the mode of the old: " + systemErrorText(errno));
  }

  LSVDAG_RETURN_IF_ERROR(fill(tmp.fd(), tmp.path()));
  if (::fsync(tmp.fd()) != 0 && errno != EINVAL && errno != EROFS) {
    return ioError(path + ": cannot flush to disk: " + systemErrorText(errno));
  }
  if (const int err = tmp.close(); err != 0) {
    return ioError(path + ": closing the temporary file failed: " + systemErrorText(err));
  }
  if (::rename(tmp.path().c_str(), target.c_str()) != 0) {
    return ioError(path +
                   ": cannot rename the temporary file into place: " + systemErrorText(errno));
  }
  tmp.release();
  return Status::ok();
}

}  // namespace lsvdag::detail
