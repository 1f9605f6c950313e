#include "lossy/leaf_similarity.h"

#include <algorithm>

namespace lsvdag::detail {

std::vector<std::pair<uint32_t, uint32_t>> oneBitFlipPairs(const std::vector<uint64_t>& words) {
  std::vector<std::pair<uint32_t, uint32_t>> pairs;
  oneBitFlipPairs(words, 0, words.size(), pairs);
  return pairs;
}

void oneBitFlipPairs(const std::vector<uint64_t>& words, size_t begin, size_t end,
                     std::vector<std::pair<uint32_t, uint32_t>>& pairs) {
  for (size_t i = begin; i < end; ++i) {
    const uint64_t w = words[i];
    for (int b = 0; b < 64; ++b) {
      const uint64_t flipped = w ^ (uint64_t{1} << b);
      if (flipped <= w) continue;  // each pair once, from its smaller word
      const auto it = std::lower_bound(words.begin() + static_cast<std::ptrdiff_t>(i) + 1,
                                       words.end(), flipped);
      if (it != words.end() && *it == flipped) {
        pairs.emplace_back(static_cast<uint32_t>(i), static_cast<uint32_t>(it - words.begin()));
      }
    }
  }
}

}  // namespace lsvdag::detail
