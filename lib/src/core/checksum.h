// XXH64 checksums (the 64-bit xxHash algorithm), as used by the .lsvdag format
// for its header and section checksums.
#pragma once

#include <cstddef>
#include <cstdint>

namespace lsvdag {

/// XXH64 of `size` bytes at `data` with `seed`. `data` may be null when size is 0.
uint64_t xxh64(const void* data, size_t size, uint64_t seed = 0);

/// XXH64 over bytes given in pieces: equal to xxh64() of their concatenation.
class Xxh64Stream {
 public:
  explicit Xxh64Stream(uint64_t seed = 0);
  ~Xxh64Stream();
  Xxh64Stream(const Xxh64Stream&) = delete;
  Xxh64Stream& operator=(const Xxh64Stream&) = delete;
  void update(const void* data, size_t size);
  uint64_t digest() const;

 private:
  void* state_;  // XXH64_state_t, kept out of this header
};

}  // namespace lsvdag
