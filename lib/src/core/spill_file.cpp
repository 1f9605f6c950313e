#include "core/spill_file.h"

#include <fcntl.h>
#include <unistd.h>
#include <zstd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "core/file_io.h"

namespace lsvdag::detail {
namespace {

// Spill files are written once and read back soon: favour speed.
constexpr int kSpillZstdLevel = 1;

// lsvdag-spill-HOST-PID-XXXXXX (processTag()): a later run removes those of
// processes that are gone.
constexpr const char* kSpillPrefix = "lsvdag-spill-";

struct CCtxDeleter {
  void operator()(ZSTD_CCtx* c) const { ZSTD_freeCCtx(c); }
};
struct DCtxDeleter {
  void operator()(ZSTD_DCtx* d) const { ZSTD_freeDCtx(d); }
};

std::string inDir(const std::string& dir) {
  return dir.empty() || dir.back() == '/' ? dir : dir + "/";
}

}  // namespace

std::string spillDirectory(const std::string& dir) {
  if (!dir.empty()) return dir;
  const char* env = std::getenv("TMPDIR");
  return env != nullptr && *env != '\0' ? std::string(env) : std::string("/tmp");
}

Status probeSpillDirectory(const std::string& dir) {
  removeStaleFiles(dir, kSpillPrefix);
  SpillWriter w;
  return w.open(dir, nullptr);  // the unfinished file is removed with `w`
}

void SpillFile::remove() {
  if (!path_.empty()) ::unlink(path_.c_str());
  path_.clear();
}

// ---------------------------------------------------------------------------

struct SpillWriter::Impl {
  SpillFile file;  // removed unless finish() hands it over
  int fd = -1;
  std::unique_ptr<ZSTD_CCtx, CCtxDeleter> cctx;
  std::vector<uint8_t> in, out;
  size_t inUsed = 0;
  SpillCounters* counters = nullptr;

  ~Impl() {
    if (fd >= 0) ::close(fd);
  }

  Status fail(const std::string& what) const {
    return ioError("spill file " + file.path() + ": " + what);
  }

  Status writeOut(size_t n) {
    size_t done = 0;
    while (done < n) {
      const ssize_t w = ::write(fd, out.data() + done, n - done);
      if (w < 0) {
        if (errno == EINTR) continue;
        return fail("write failed: " + systemErrorText(errno));
      }
      if (w == 0) return fail("write made no progress");
      done += static_cast<size_t>(w);
    }
    if (counters != nullptr) counters->bytes += n;
    return Status::ok();
  }

  Status compress(ZSTD_EndDirective mode) {
    ZSTD_inBuffer ib{in.data(), inUsed, 0};
    while (true) {
      ZSTD_outBuffer ob{out.data(), out.size(), 0};
      const size_t left = ZSTD_compressStream2(cctx.get(), &ob, &ib, mode);
      if (ZSTD_isError(left)) return fail(std::string("zstd: ") + ZSTD_getErrorName(left));
      LSVDAG_RETURN_IF_ERROR(writeOut(ob.pos));
      if (mode == ZSTD_e_end ? left == 0 : ib.pos == ib.size) break;
    }
    inUsed = 0;
    return Status::ok();
  }
};

SpillWriter::SpillWriter() = default;
SpillWriter::~SpillWriter() = default;
SpillWriter::SpillWriter(SpillWriter&&) noexcept = default;
SpillWriter& SpillWriter::operator=(SpillWriter&&) noexcept = default;

Status SpillWriter::open(const std::string& dir, SpillCounters* counters) {
  impl_ = std::make_unique<Impl>();
  std::string pattern = inDir(dir) + kSpillPrefix + processTag() + "-XXXXXX";
  const int fd = ::mkstemp(pattern.data());
  if (fd < 0) {
    const int err = errno;
    impl_.reset();
    return ioError("cannot create a spill file in " + (dir.empty() ? std::string(".") : dir) +
                   ": " + systemErrorText(err));
  }
  impl_->fd = fd;
  impl_->file.path_ = pattern;
  ::fcntl(fd, F_SETFD, FD_CLOEXEC);
  impl_->counters = counters;
  if (counters != nullptr) ++counters->files;
  impl_->cctx.reset(ZSTD_createCCtx());
  if (!impl_->cctx ||
      ZSTD_isError(
          ZSTD_CCtx_setParameter(impl_->cctx.get(), ZSTD_c_compressionLevel, kSpillZstdLevel)) ||
      ZSTD_isError(ZSTD_CCtx_setParameter(impl_->cctx.get(), ZSTD_c_checksumFlag, 1))) {
    return impl_->fail("cannot set up zstd compression");
  }
  impl_->in.resize(ZSTD_CStreamInSize());
  impl_->out.resize(ZSTD_CStreamOutSize());
  return Status::ok();
}

Status SpillWriter::write(const void* data, size_t size) {
  if (!impl_) return internalError("spill writer used before open()");
  Impl& m = *impl_;
  const uint8_t* p = static_cast<const uint8_t*>(data);
  while (size > 0) {
    const size_t n = std::min(size, m.in.size() - m.inUsed);
    std::memcpy(m.in.data() + m.inUsed, p, n);
    m.inUsed += n;
    p += n;
    size -= n;
    if (m.inUsed == m.in.size()) LSVDAG_RETURN_IF_ERROR(m.compress(ZSTD_e_continue));
  }
  return Status::ok();
}

Status SpillWriter::finish(SpillFile& out) {
  if (!impl_) return internalError("spill writer used before open()");
  LSVDAG_RETURN_IF_ERROR(impl_->compress(ZSTD_e_end));
  const int fd = impl_->fd;
  impl_->fd = -1;
  if (::close(fd) != 0) return impl_->fail("close failed: " + systemErrorText(errno));
  out = std::move(impl_->file);
  impl_.reset();
  return Status::ok();
}

// ---------------------------------------------------------------------------

struct SpillReader::Impl {
  std::string path;
  int fd = -1;
  std::unique_ptr<ZSTD_DCtx, DCtxDeleter> dctx;
  std::vector<uint8_t> in, out;
  size_t inPos = 0, inSize = 0, outPos = 0, outSize = 0;
  bool eof = false, frameDone = false;

  ~Impl() {
    if (fd >= 0) ::close(fd);
  }

  Status fail(const std::string& what) const { return ioError("spill file " + path + ": " + what); }

  Status refill() {
    outPos = outSize = 0;
    while (true) {
      if (frameDone) return fail("ends early: more data was expected");
      if (inPos == inSize && !eof) {
        const ssize_t n = ::read(fd, in.data(), in.size());
        if (n < 0) {
          if (errno == EINTR) continue;
          return fail("read failed: " + systemErrorText(errno));
        }
        inPos = 0;
        inSize = static_cast<size_t>(n);
        eof = n == 0;
      }
      ZSTD_inBuffer ib{in.data(), inSize, inPos};
      ZSTD_outBuffer ob{out.data(), out.size(), 0};
      const size_t r = ZSTD_decompressStream(dctx.get(), &ob, &ib);
      if (ZSTD_isError(r)) return fail(std::string("damaged: zstd: ") + ZSTD_getErrorName(r));
      inPos = ib.pos;
      outSize = ob.pos;
      if (r == 0) frameDone = true;
      if (outSize > 0) return Status::ok();
      if (eof && inPos == inSize && !frameDone) return fail("truncated: the zstd frame ends early");
    }
  }
};

SpillReader::SpillReader() = default;
SpillReader::~SpillReader() = default;
SpillReader::SpillReader(SpillReader&&) noexcept = default;
SpillReader& SpillReader::operator=(SpillReader&&) noexcept = default;

Status SpillReader::open(const SpillFile& file) {
  impl_ = std::make_unique<Impl>();
  impl_->path = file.path();
  impl_->fd = ::open(file.path().c_str(), O_RDONLY | O_CLOEXEC);
  if (impl_->fd < 0) return impl_->fail("cannot open for reading: " + systemErrorText(errno));
  impl_->dctx.reset(ZSTD_createDCtx());
  if (!impl_->dctx) return impl_->fail("cannot create a zstd decompression context");
  impl_->in.resize(ZSTD_DStreamInSize());
  impl_->out.resize(ZSTD_DStreamOutSize());
  return Status::ok();
}

Status SpillReader::read(void* data, size_t size) {
  if (!impl_) return internalError("spill reader used before open()");
  Impl& m = *impl_;
  uint8_t* p = static_cast<uint8_t*>(data);
  while (size > 0) {
    if (m.outPos == m.outSize) LSVDAG_RETURN_IF_ERROR(m.refill());
    const size_t n = std::min(size, m.outSize - m.outPos);
    std::memcpy(p, m.out.data() + m.outPos, n);
    m.outPos += n;
    p += n;
    size -= n;
  }
  return Status::ok();
}

}  // namespace lsvdag::detail
