// An open-addressing hash set of node ids whose keys live elsewhere (in a
// level's node arrays). A slot is 8 bytes: the id and the hash's upper 32
// bits, which both pick the slot (its top bits) and reject most unequal
// keys before they are compared; deduplicating N nodes costs 11 to 21
// bytes per node.
#pragma once

#include <cstdint>
#include <vector>

#include "core/bits.h"

namespace lsvdag::detail {

class IdHashSet {
 public:
  static constexpr uint32_t kEmpty = UINT32_MAX;

  explicit IdHashSet(size_t expected = 16) { rehash(capacityFor(expected)); }

  size_t size() const { return size_; }

  /// Finds an id whose key equals the probe (eq(id) == true) among ids with
  /// hash `h`; if none, inserts `newId` and returns it.
  template <typename Eq>
  uint32_t findOrInsert(uint64_t h, uint32_t newId, Eq&& eq) {
    if ((size_ + 1) * 4 > slots_.size() * 3 && slots_.size() < kMaxCapacity) grow();
    const uint32_t tag = static_cast<uint32_t>(h >> 32);
    size_t i = home(tag);
    while (true) {
      const Slot& s = slots_[i];
      if (s.id == kEmpty) break;
      if (s.tag == tag && eq(s.id)) return s.id;
      i = (i + 1) & mask_;
    }
    slots_[i] = Slot{tag, newId};
    ++size_;
    return newId;
  }

  /// Returns the id equal to the probe, or kEmpty.
  template <typename Eq>
  uint32_t find(uint64_t h, Eq&& eq) const {
    const uint32_t tag = static_cast<uint32_t>(h >> 32);
    size_t i = home(tag);
    while (true) {
      const Slot& s = slots_[i];
      if (s.id == kEmpty) return kEmpty;
      if (s.tag == tag && eq(s.id)) return s.id;
      i = (i + 1) & mask_;
    }
  }

  void clear() {
    for (Slot& s : slots_) s.id = kEmpty;
    size_ = 0;
  }

 private:
  struct Slot {
    uint32_t tag = 0;
    uint32_t id = kEmpty;
  };
  // The slot's index comes from the tag's top bits, so growing needs no keys.
  // Past 2^32 slots the set fills up further instead (ids are 32-bit anyway).
  static constexpr size_t kMaxCapacity = size_t{1} << 32;

  static size_t capacityFor(size_t n) {
    size_t c = 16;
    while (c * 3 < n * 4 + 4 && c < kMaxCapacity) c <<= 1;
    return c;
  }
  size_t home(uint32_t tag) const { return static_cast<size_t>(tag) >> shift_; }
  void rehash(size_t capacity) {
    std::vector<Slot> old;
    old.swap(slots_);
    slots_.assign(capacity, Slot{});
    mask_ = capacity - 1;
    shift_ = 32;
    for (size_t c = capacity; c > 1; c >>= 1) --shift_;
    for (const Slot& s : old) {
      if (s.id == kEmpty) continue;
      size_t i = home(s.tag);
      while (slots_[i].id != kEmpty) i = (i + 1) & mask_;
      slots_[i] = s;
    }
  }
  void grow() { rehash(slots_.size() * 2); }

  std::vector<Slot> slots_;
  size_t mask_ = 0;
  int shift_ = 32;  // 32 - log2(capacity)
  size_t size_ = 0;
};

/// Hash of an interior node's content (mask and child ids).
inline uint64_t hashInterior(uint8_t mask, const uint32_t* kids, int n) {
  uint64_t h = 0x9e3779b97f4a7c15ULL ^ mask;
  for (int i = 0; i < n; ++i) h = (h ^ kids[i]) * 0xff51afd7ed558ccdULL + 0x632be59bd9b4e019ULL;
  return mix64(h);
}

}  // namespace lsvdag::detail
