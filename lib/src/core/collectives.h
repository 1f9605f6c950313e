// Collectives built on lsvdag::Communicator that the build and the lossy pass
// across ranks share (docs/distributed.md): the ranks' agreement on a status,
// values gathered or summed over the ranks, bytes broadcast from rank 0, and
// the packing of plain arrays into the byte blocks the communicator carries.
#pragma once

#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

#include "lsvdag/communicator.h"
#include "lsvdag/status.h"

namespace lsvdag::detail {

/// Makes every rank return the same status: ok if every rank's `local` is
/// ok, else the failure of the lowest failing rank, its message prefixed with
/// "rank K: " when there is more than one rank.
Status agree(Communicator& comm, const Status& local);

/// Every rank's `values` (the same number on every rank), rank by rank.
Result<std::vector<uint64_t>> gatherValues(Communicator& comm, const std::vector<uint64_t>& values);

/// Every rank's `values` (the same number on every rank), summed over the ranks.
Result<std::vector<uint64_t>> sumOverRanks(Communicator& comm, const std::vector<uint64_t>& values);

/// Rank 0's `bytes` on every rank (the other ranks' `bytes` are replaced).
/// `sent` grows by what leaves this rank.
Status broadcastFromRoot(Communicator& comm, std::vector<uint8_t>& bytes, uint64_t& sent);

/// Appends the bytes of `values` to `out`.
template <typename T>
void appendArray(std::vector<uint8_t>& out, const std::vector<T>& values) {
  static_assert(std::is_trivially_copyable_v<T>);
  const size_t at = out.size();
  out.resize(at + values.size() * sizeof(T));
  if (!values.empty()) std::memcpy(out.data() + at, values.data(), values.size() * sizeof(T));
}

/// Reads what appendArray() wrote, checking every length against the bytes.
class ArrayReader {
 public:
  ArrayReader(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  template <typename T>
  bool read(std::vector<T>& values, size_t count) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (count > (size_ - at_) / sizeof(T)) return false;
    values.resize(count);
    if (count != 0) std::memcpy(values.data(), data_ + at_, count * sizeof(T));
    at_ += count * sizeof(T);
    return true;
  }
  template <typename T>
  bool read(T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (sizeof(T) > size_ - at_) return false;
    std::memcpy(&value, data_ + at_, sizeof(T));
    at_ += sizeof(T);
    return true;
  }
  bool done() const { return at_ == size_; }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t at_ = 0;
};

}  // namespace lsvdag::detail
