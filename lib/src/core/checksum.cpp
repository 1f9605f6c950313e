#include "core/checksum.h"

// Header-only use of xxHash: no link dependency on libxxhash.
#define XXH_INLINE_ALL
#include <xxhash.h>

namespace lsvdag {

uint64_t xxh64(const void* data, size_t size, uint64_t seed) {
  static const unsigned char kEmpty = 0;
  return XXH64(size == 0 ? &kEmpty : data, size, seed);
}

}  // namespace lsvdag
