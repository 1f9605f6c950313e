// Temporary files for out-of-core work: zstd-compressed streams of bytes in
// files named lsvdag-spill-XXXXXX, removed when their owner goes away (on
// success, on failure and on cancellation alike), and an external merge sort
// of fixed-size records built on them.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "lsvdag/status.h"

namespace lsvdag::detail {

/// What the spill files of one owner cost on disk.
struct SpillCounters {
  uint64_t bytes = 0;  // compressed bytes written
  uint64_t files = 0;
};

/// `dir`, or $TMPDIR, or /tmp when both are empty.
std::string spillDirectory(const std::string& dir);

/// Creates and removes one spill file in `dir`: kIoError naming the directory
/// when spill files cannot be created there.
Status probeSpillDirectory(const std::string& dir);

/// A finished spill file; the file is removed when this object is destroyed.
class SpillFile {
 public:
  SpillFile() = default;
  ~SpillFile() { remove(); }
  SpillFile(SpillFile&& o) noexcept : path_(std::move(o.path_)) { o.path_.clear(); }
  SpillFile& operator=(SpillFile&& o) noexcept {
    if (this != &o) {
      remove();
      path_ = std::move(o.path_);
      o.path_.clear();
    }
    return *this;
  }
  SpillFile(const SpillFile&) = delete;
  SpillFile& operator=(const SpillFile&) = delete;

  bool valid() const { return !path_.empty(); }
  const std::string& path() const { return path_; }
  void remove();

 private:
  friend class SpillWriter;
  std::string path_;
};

/// Writes one zstd frame into a new spill file.
class SpillWriter {
 public:
  SpillWriter();
  ~SpillWriter();  // an unfinished file is removed
  SpillWriter(SpillWriter&&) noexcept;
  SpillWriter& operator=(SpillWriter&&) noexcept;

  /// Creates the file in `dir` (already resolved by spillDirectory()).
  /// Compressed bytes are added to `counters` as they are written.
  Status open(const std::string& dir, SpillCounters* counters);
  Status write(const void* data, size_t size);
  template <typename T>
  Status put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    return write(&value, sizeof value);
  }
  /// Ends the frame and closes the file, which then belongs to `out`.
  Status finish(SpillFile& out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reads back what a SpillWriter wrote. Reading past the end is an error.
class SpillReader {
 public:
  SpillReader();
  ~SpillReader();
  SpillReader(SpillReader&&) noexcept;
  SpillReader& operator=(SpillReader&&) noexcept;

  Status open(const SpillFile& file);
  /// Exactly `size` bytes, or kIoError naming the file (truncated, damaged, unreadable).
  Status read(void* data, size_t size);
  template <typename T>
  Status get(T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    return read(&value, sizeof value);
  }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Sorts records of a trivially copyable type by `Less` (a strict total
/// order: no two records compare equal) in at most about `memoryBytes` of
/// buffer, spilling sorted runs and merging at most `fanIn` files at a time.
/// Usage: add() all records, finish(), then next() until it yields nothing.
template <typename Rec, typename Less>
class ExternalSorter {
  static_assert(std::is_trivially_copyable_v<Rec> && std::has_unique_object_representations_v<Rec>,
                "records are written as raw bytes: no padding");

 public:
  ExternalSorter(std::string dir, uint64_t memoryBytes, size_t fanIn, SpillCounters* counters)
      : dir_(std::move(dir)),
        capacity_(static_cast<size_t>(std::max<uint64_t>(memoryBytes / sizeof(Rec), 256))),
        fanIn_(std::max<size_t>(fanIn, 2)),
        counters_(counters) {}

  Status add(const Rec& r) {
    buffer_.push_back(r);
    if (buffer_.size() >= capacity_) return spillBuffer();
    return Status::ok();
  }

  Status finish() {
    if (runs_.empty()) {
      std::sort(buffer_.begin(), buffer_.end(), Less{});
      return Status::ok();
    }
    if (!buffer_.empty()) LSVDAG_RETURN_IF_ERROR(spillBuffer());
    std::vector<Rec>().swap(buffer_);
    while (runs_.size() > fanIn_) {
      std::vector<Run> merged;
      for (size_t i = 0; i < runs_.size(); i += fanIn_) {
        const size_t end = std::min(runs_.size(), i + fanIn_);
        if (end - i == 1) {
          merged.push_back(std::move(runs_[i]));
          continue;
        }
        Merger m;
        LSVDAG_RETURN_IF_ERROR(m.open(runs_, i, end));
        SpillWriter w;
        LSVDAG_RETURN_IF_ERROR(w.open(dir_, counters_));
        Run out;
        Rec r;
        bool have = false;
        while (true) {
          LSVDAG_RETURN_IF_ERROR(m.next(r, have));
          if (!have) break;
          LSVDAG_RETURN_IF_ERROR(w.put(r));
          ++out.count;
        }
        LSVDAG_RETURN_IF_ERROR(w.finish(out.file));
        for (size_t j = i; j < end; ++j) runs_[j].file.remove();
        merged.push_back(std::move(out));
      }
      runs_.swap(merged);
    }
    return final_.open(runs_, 0, runs_.size());
  }

  /// The next record in order; `have` is false once all were returned.
  Status next(Rec& out, bool& have) {
    if (runs_.empty()) {
      have = pos_ < buffer_.size();
      if (have) out = buffer_[pos_++];
      return Status::ok();
    }
    return final_.next(out, have);
  }

 private:
  struct Run {
    SpillFile file;
    uint64_t count = 0;
  };

  // Merges sorted runs through a binary heap of their current heads.
  class Merger {
   public:
    Status open(const std::vector<Run>& runs, size_t begin, size_t end) {
      sources_.clear();
      heap_.clear();
      sources_.resize(end - begin);
      for (size_t i = begin; i < end; ++i) {
        Source& s = sources_[i - begin];
        s.left = runs[i].count;
        LSVDAG_RETURN_IF_ERROR(s.reader.open(runs[i].file));
        if (s.left > 0) {
          LSVDAG_RETURN_IF_ERROR(s.reader.get(s.head));
          --s.left;
          heap_.push_back(i - begin);
        }
      }
      std::make_heap(heap_.begin(), heap_.end(), Greater{&sources_});
      return Status::ok();
    }

    Status next(Rec& out, bool& have) {
      have = !heap_.empty();
      if (!have) return Status::ok();
      std::pop_heap(heap_.begin(), heap_.end(), Greater{&sources_});
      Source& s = sources_[heap_.back()];
      out = s.head;
      if (s.left > 0) {
        LSVDAG_RETURN_IF_ERROR(s.reader.get(s.head));
        --s.left;
        std::push_heap(heap_.begin(), heap_.end(), Greater{&sources_});
      } else {
        s.reader = SpillReader();  // frees its buffers early
        heap_.pop_back();
      }
      return Status::ok();
    }

   private:
    struct Source {
      SpillReader reader;
      uint64_t left = 0;
      Rec head{};
    };
    struct Greater {
      const std::vector<Source>* s;
      bool operator()(size_t a, size_t b) const { return Less{}((*s)[b].head, (*s)[a].head); }
    };
    std::vector<Source> sources_;
    std::vector<size_t> heap_;
  };

  Status spillBuffer() {
    std::sort(buffer_.begin(), buffer_.end(), Less{});
    SpillWriter w;
    LSVDAG_RETURN_IF_ERROR(w.open(dir_, counters_));
    LSVDAG_RETURN_IF_ERROR(w.write(buffer_.data(), buffer_.size() * sizeof(Rec)));
    Run run;
    run.count = buffer_.size();
    LSVDAG_RETURN_IF_ERROR(w.finish(run.file));
    runs_.push_back(std::move(run));
    buffer_.clear();
    return Status::ok();
  }

  std::string dir_;
  size_t capacity_;
  size_t fanIn_;
  SpillCounters* counters_;
  std::vector<Rec> buffer_;
  size_t pos_ = 0;
  std::vector<Run> runs_;
  Merger final_;
};

}  // namespace lsvdag::detail
