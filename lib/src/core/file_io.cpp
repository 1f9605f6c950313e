#include "core/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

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
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  if (base.empty() || base == "." || base == "..") return ioError(path + ": is a directory");

  int fd = -1;
  std::string temp;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    temp = dir + "." + base + ".tmp-" + std::to_string(::getpid()) + "-" +
           std::to_string(tempCounter.fetch_add(1));
    fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) {
      return ioError(path + ": cannot create a temporary file in " +
                     (dir.empty() ? std::string("the current directory") : dir) + ": " +
                     systemErrorText(errno));
    }
  }
  if (fd < 0) return ioError(path + ": cannot create a temporary file (all names taken)");
  TempFile tmp(temp, fd);

  LSVDAG_RETURN_IF_ERROR(fill(tmp.fd(), tmp.path()));
  if (::fsync(tmp.fd()) != 0 && errno != EINVAL && errno != EROFS) {
    return ioError(path + ": cannot flush to disk: " + systemErrorText(errno));
  }
  if (const int err = tmp.close(); err != 0) {
    return ioError(path + ": closing the temporary file failed: " + systemErrorText(err));
  }
  if (::rename(tmp.path().c_str(), path.c_str()) != 0) {
    return ioError(path +
                   ": cannot rename the temporary file into place: " + systemErrorText(errno));
  }
  tmp.release();
  return Status::ok();
}

}  // namespace lsvdag::detail
