// An output stream buffer over a file descriptor that remembers the first
// failed write, with its reason: neither OpenVDB nor NanoVDB checks every
// write to its stream, so what the file is missing is learnt here, exactly.
// Used by the .vdb and .nvdb exports to write their temporary files.
#pragma once

#include <algorithm>
#include <cstdint>
#include <exception>
#include <ios>
#include <new>
#include <streambuf>
#include <string>
#include <utility>
#include <vector>

#include "core/file_io.h"
#include "io/vdb/vdb_util.h"
#include "lsvdag/status.h"

namespace lsvdag::detail {

/// Writes go to `fd` at the stream's position (pwrite), through a 1 MiB
/// buffer. Seeks (OpenVDB and NanoVDB go back to patch headers and offsets)
/// write out what is buffered first; a seek past the end leaves a hole that a
/// later write fills. After the first failure every write fails.
class FdWriteBuffer : public std::streambuf {
 public:
  FdWriteBuffer(int fd, std::string path) : fd_(fd), path_(std::move(path)), buffer_(1 << 20) {
    setp(buffer_.data(), buffer_.data() + buffer_.size());
  }

  /// Writes out what is buffered: the first failure of all the writes.
  Status finish() {
    flushBuffer();
    return status_;
  }

 protected:
  int_type overflow(int_type c) override {
    if (!flushBuffer()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }

  int sync() override { return flushBuffer() ? 0 : -1; }

  pos_type seekoff(off_type off, std::ios_base::seekdir dir,
                   std::ios_base::openmode which) override {
    if (!(which & std::ios_base::out) || !flushBuffer()) return pos_type(off_type(-1));
    const off_type base = dir == std::ios_base::beg   ? 0
                          : dir == std::ios_base::cur ? off_type(position_)
                                                      : off_type(end_);
    if (base + off < 0) return pos_type(off_type(-1));
    position_ = uint64_t(base + off);
    return pos_type(off_type(position_));
  }

  pos_type seekpos(pos_type pos, std::ios_base::openmode which) override {
    return seekoff(off_type(pos), std::ios_base::beg, which);
  }

 private:
  bool flushBuffer() {
    if (!status_.isOk()) return false;
    const size_t n = size_t(pptr() - pbase());
    if (n > 0) {
      status_ =
          writeAllBytesAt(fd_, reinterpret_cast<const uint8_t*>(pbase()), n, position_, path_);
      if (!status_.isOk()) return false;
      position_ += n;
      end_ = std::max(end_, position_);
    }
    setp(buffer_.data(), buffer_.data() + buffer_.size());
    return true;
  }

  int fd_;
  std::string path_;
  std::vector<char> buffer_;
  uint64_t position_ = 0, end_ = 0;
  Status status_;
};

/// The error of an export whose writer (`what`: "the OpenVDB file") threw `e`
/// while writing `path` through `buffer`: out of memory for a failed
/// allocation or a thread that could not start, else the buffer's first failed
/// write, else the exception's own text.
inline Status writerThrew(const std::string& path, const std::string& what, FdWriteBuffer& buffer,
                          const std::exception& e) {
  if (dynamic_cast<const std::bad_alloc*>(&e) != nullptr) {
    const Status oom = outOfMemory("writing " + what);
    return Status(oom.code(), path + ": " + oom.message());
  }
  if (Status s = buffer.finish(); !s.isOk()) return s;
  if (isThreadStartFailure(e)) {
    const Status oom = outOfMemory("writing " + what + " (" + shortWhat(e) + ")");
    return Status(oom.code(), path + ": " + oom.message());
  }
  return ioError(path + ": writing " + what + " failed: " + shortWhat(e));
}

}  // namespace lsvdag::detail
