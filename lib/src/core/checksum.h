// XXH64 checksums (the 64-bit xxHash algorithm), as used by the .lsvdag format
// for its header and section checksums.
#pragma once

#include <cstddef>
#include <cstdint>

namespace lsvdag {

/// XXH64 of `size` bytes at `data` with `seed`. `data` may be null when size is 0.
uint64_t xxh64(const void* data, size_t size, uint64_t seed = 0);

}  // namespace lsvdag
