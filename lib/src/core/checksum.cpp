#include "core/checksum.h"

// Header-only use of xxHash: no link dependency on libxxhash.
#define XXH_INLINE_ALL
#include <xxhash.h>

namespace lsvdag {

uint64_t xxh64(const void* data, size_t size, uint64_t seed) {
  static const unsigned char kEmpty = 0;
  return XXH64(size == 0 ? &kEmpty : data, size, seed);
}

Xxh64Stream::Xxh64Stream(uint64_t seed) : state_(new XXH64_state_t) {
  XXH64_reset(static_cast<XXH64_state_t*>(state_), seed);
}

Xxh64Stream::~Xxh64Stream() { delete static_cast<XXH64_state_t*>(state_); }

void Xxh64Stream::update(const void* data, size_t size) {
  if (size > 0) XXH64_update(static_cast<XXH64_state_t*>(state_), data, size);
}

uint64_t Xxh64Stream::digest() const {
  return XXH64_digest(static_cast<const XXH64_state_t*>(state_));
}

}  // namespace lsvdag
