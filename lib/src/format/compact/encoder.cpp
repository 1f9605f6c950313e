#include "format/compact/encoder.h"

#include <algorithm>
#include <functional>
#include <numeric>
#include <queue>
#include <string>
#include <utility>

#include "format/compact/cross_level.h"
#include "format/compact/layout.h"

namespace lsvdag::detail::compact {

namespace {

constexpr uint64_t kMinTableUses = 4;

// A reference's order: (level, id, transform), level 0 (the height below)
// first.
uint64_t keyOf(Ref r) {
  return ((uint64_t{r.level} << 32) | r.id) * kRadixTransforms + r.transform;
}
Ref refOfKey(uint64_t k) {
  const uint64_t rest = k / kRadixTransforms;
  return Ref{static_cast<uint32_t>(rest & UINT32_MAX), static_cast<uint8_t>(k % kRadixTransforms),
             static_cast<uint8_t>(rest >> 32)};
}

// A child entry of a RefDag (a reference) or of a Dag (an id, the identity,
// or with kCrossBit and the Dag's cross-level side table `side` of the
// height, one of its entries).
Ref refOf(Ref r, const std::vector<Ref>* /*side*/ = nullptr) { return r; }
Ref refOf(uint32_t id, const std::vector<Ref>* side = nullptr) {
  if (side != nullptr && (id & kCrossBit) != 0) return (*side)[id & ~kCrossBit];
  return Ref{id, 0};
}

// The table of the pointers of `parents` (into a height of `below` nodes):
// the most used (target, transform) pairs, at least kMinTableUses uses each,
// most used first and ties by key; and each target's uses outside the table.
struct TableChoice {
  std::vector<Ref> entries;
  std::vector<uint64_t> sortedKeys;  // entries' keys, ascending, for lookup
  std::vector<uint8_t> indexOfSorted;
  std::vector<uint32_t> directUses;  // per target

  int find(Ref r) const {
    const uint64_t k = keyOf(r);
    const auto it = std::lower_bound(sortedKeys.begin(), sortedKeys.end(), k);
    if (it == sortedKeys.end() || *it != k) return -1;
    return indexOfSorted[static_cast<size_t>(it - sortedKeys.begin())];
  }
};

template <class Level>
TableChoice chooseTable(const Level& parents, uint32_t below, const std::vector<Ref>* side) {
  TableChoice c;
  // Only targets with many uses can hold a pair of the table: a target used
  // T times has a pair used at least T / 48 times, so the 256th most used pair
  // has at least t / 48 uses, t the 256th largest target total. Sorting the
  // pairs of those targets alone finds the same table.
  // Cross-level references (few) are all candidates.
  std::vector<uint32_t> total(below, 0);
  for (const auto& child : parents.children) {
    const Ref r = refOf(child, side);
    if (r.level == 0) ++total[r.id];
  }
  uint64_t bound = kMinTableUses;
  if (below > kMaxTableEntries) {
    std::priority_queue<uint32_t, std::vector<uint32_t>, std::greater<uint32_t>> top;
    for (const uint32_t t : total) {
      if (top.size() < kMaxTableEntries) {
        top.push(t);
      } else if (t > top.top()) {
        top.pop();
        top.push(t);
      }
    }
    bound = std::max<uint64_t>(bound, top.top() / kRadixTransforms);
  }
  std::vector<uint64_t> keys;
  for (const auto& child : parents.children) {
    const Ref r = refOf(child, side);
    if (r.level != 0 || total[r.id] >= bound) keys.push_back(keyOf(r));
  }
  std::sort(keys.begin(), keys.end());
  std::vector<std::pair<uint64_t, uint64_t>> runs;  // (uses, key)
  for (size_t i = 0; i < keys.size();) {
    size_t j = i;
    while (j < keys.size() && keys[j] == keys[i]) ++j;
    if (j - i >= kMinTableUses) runs.emplace_back(j - i, keys[i]);
    i = j;
  }
  const size_t n = std::min<size_t>(runs.size(), kMaxTableEntries);
  std::partial_sort(runs.begin(), runs.begin() + static_cast<std::ptrdiff_t>(n), runs.end(),
                    [](const auto& a, const auto& b) {
                      return a.first != b.first ? a.first > b.first : a.second < b.second;
                    });
  std::vector<std::pair<uint64_t, uint8_t>> sorted;
  for (size_t i = 0; i < n; ++i) {
    const uint64_t k = runs[i].second;
    c.entries.push_back(refOfKey(k));
    sorted.emplace_back(k, static_cast<uint8_t>(i));
  }
  std::sort(sorted.begin(), sorted.end());
  for (const auto& [k, i] : sorted) {
    c.sortedKeys.push_back(k);
    c.indexOfSorted.push_back(i);
  }
  c.directUses.assign(below, 0);
  for (const auto& child : parents.children) {
    const Ref r = refOf(child, side);
    if (r.level == 0 && c.find(r) < 0) ++c.directUses[r.id];
  }
  return c;
}

// The stored order of a height: most direct uses first, ties by id.
std::vector<uint32_t> storedOrder(const std::vector<uint32_t>& uses) {
  std::vector<uint32_t> order(uses.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(),
                   [&](uint32_t a, uint32_t b) { return uses[a] > uses[b]; });
  return order;
}

// The layout of a RefDag or, without transforms, of a Dag (D has levels,
// leaves, level(h) with masks, firstChild and children, and nodeCount(h)).
// With `cross`, references may be cross-level (Ref::level) and the XCRL
// bytes are laid out too.
template <class D>
Result<EncodedNodes> layOut(const D& r, bool transforms, bool cross,
                            const std::vector<std::vector<Ref>>* sides = nullptr) {
  // The cross-level side table of height h (a Dag merged across levels).
  auto sideOf = [&](int h) -> const std::vector<Ref>* {
    return sides != nullptr ? &(*sides)[static_cast<size_t>(h)] : nullptr;
  };
  const int L = r.levels;
  const uint64_t radix = transforms ? kRadixTransforms : kRadixPlain;
  const size_t H = static_cast<size_t>(L + 1);
  std::vector<std::vector<uint32_t>> pos(H);    // per height, per id: target
  std::vector<std::vector<uint32_t>> order(H);  // per height: ids in stored order
  std::vector<TableChoice> tables(H);           // per parent height
  std::vector<Widths> widths(H);
  std::vector<uint64_t> nodeBytesOf(H, 0);  // bytes of the nodes of a height
  std::vector<uint64_t> extent(H, 0);       // a height's targets: leaves, or node bytes padded

  // Tables and orders depend on the references alone, not on positions.
  for (int h = kLeafHeight; h < L; ++h) {
    const size_t hs = static_cast<size_t>(h);
    tables[hs + 1] = chooseTable(r.level(h + 1), r.nodeCount(h), sideOf(h + 1));
    order[hs] = storedOrder(tables[hs + 1].directUses);
  }
  order[static_cast<size_t>(L)] = {0};

  // Cross-level entries: per height, the nodes a cross-level reference
  // reaches, in stored order; numbered top-down over the heights.
  // Per height, the reached ids ascending with their entry indices (few:
  // looked up by binary search).
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> entryOf(H);
  std::vector<std::vector<uint32_t>> entries(H);  // per height: ids, in stored order
  std::vector<uint64_t> entriesFrom(H + 1, 0);    // entries of heights above h: [h] = first of h
  if (cross) {
    std::vector<std::vector<uint32_t>> reached(H);
    for (int h = kLeafHeight + 1; h <= L; ++h) {
      for (const auto& child : r.level(h).children) {
        const Ref c = refOf(child, sideOf(h));
        if (c.level != 0) reached[c.level].push_back(c.id);
      }
    }
    uint64_t next = 0;
    for (int g = L; g > kLeafHeight; --g) {
      const size_t gs = static_cast<size_t>(g);
      entriesFrom[gs] = next;
      std::vector<uint32_t>& ids = reached[gs];
      if (ids.empty()) continue;
      std::sort(ids.begin(), ids.end());
      ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
      for (const uint32_t id : order[gs]) {
        if (!std::binary_search(ids.begin(), ids.end(), id)) continue;
        entryOf[gs].emplace_back(id, static_cast<uint32_t>(next++));
        entries[gs].push_back(id);
      }
      std::sort(entryOf[gs].begin(), entryOf[gs].end());
    }
    entriesFrom[kLeafHeight] = next;
  }
  auto entryIndex = [&](Ref c) -> uint64_t {
    const auto& e = entryOf[c.level];
    return std::lower_bound(e.begin(), e.end(), std::make_pair(c.id, uint32_t{0}))->second;
  };

  // The target of `c` held at height h: an offset into height h - 1, or past
  // its extent the cross-level entry's index.
  auto targetOf = [&](int h, Ref c) {
    if (c.level == 0) return uint64_t{pos[static_cast<size_t>(h - 1)][c.id]};
    return extent[static_cast<size_t>(h - 1)] + entryIndex(c);
  };
  auto valueOf = [&](int h, Ref c) { return targetOf(h, c) * radix + c.transform; };
  // The code of pointer `c` held at height h (whose table and widths are
  // chosen), and its table index when it has one.
  auto pointerCode = [&](int h, Ref c, int* index) -> uint8_t {
    const size_t hs = static_cast<size_t>(h);
    *index = tables[hs].find(c);
    if (*index >= 0) return kCodeTable;
    return bytesFor(valueOf(h, c)) <= widths[hs].w2 ? kCodeShort : kCodeLong;
  };
  auto nodeSize = [&](int h, uint32_t id) {
    const auto& lv = r.level(h);
    uint64_t size = kHeaderBytes;
    int index = 0;
    for (uint32_t k = lv.firstChild[id]; k < lv.firstChild[id + 1]; ++k) {
      size += widths[static_cast<size_t>(h)].of(
          pointerCode(h, refOf(lv.children[k], sideOf(h)), &index));
    }
    return size;
  };

  for (int h = kLeafHeight; h <= L; ++h) {
    const size_t hs = static_cast<size_t>(h);
    if (h > kLeafHeight) {
      // Widths of the direct pointers of height h.
      uint64_t hist[9] = {};
      for (const auto& child : r.level(h).children) {
        const Ref c = refOf(child, sideOf(h));
        if (tables[hs].find(c) < 0) ++hist[bytesFor(valueOf(h, c))];
      }
      for (const Ref e : tables[hs].entries) {
        if (targetOf(h, e) > UINT32_MAX) {
          return outOfRange("compact encoding: a table entry at height " + std::to_string(h) +
                            " needs a target over 2^32");
        }
      }
      int w3 = 1;
      for (int b = 1; b <= 8; ++b) {
        if (hist[b] != 0) w3 = b;
      }
      if (w3 > kMaxPointerBytes) {
        return outOfRange("compact encoding: a pointer at height " + std::to_string(h) +
                          " needs more than " + std::to_string(kMaxPointerBytes) + " bytes");
      }
      int w2 = w3;
      uint64_t best = UINT64_MAX;
      for (int w = 1; w <= w3; ++w) {
        uint64_t s = 0;
        for (int b = 1; b <= w3; ++b) s += hist[b] * static_cast<uint64_t>(b <= w ? w : w3);
        if (s < best) {
          best = s;
          w2 = w;
        }
      }
      widths[hs] = Widths{static_cast<uint8_t>(w2), static_cast<uint8_t>(w3)};
    }
    pos[hs].assign(r.nodeCount(h), 0);
    if (h == kLeafHeight) {
      for (size_t i = 0; i < order[hs].size(); ++i) {
        pos[hs][order[hs][i]] = static_cast<uint32_t>(i);
      }
      nodeBytesOf[hs] = uint64_t{kLeafBytes} * order[hs].size();
      extent[hs] = order[hs].size();
      continue;
    }
    uint64_t at = 0;
    for (const uint32_t id : order[hs]) {
      if (at > uint64_t{UINT32_MAX}) {
        return outOfRange("compact encoding: the nodes of height " + std::to_string(h) +
                          " take more than 2^32 bytes");
      }
      pos[hs][id] = static_cast<uint32_t>(at);
      at += nodeSize(h, id);
    }
    nodeBytesOf[hs] = at;
    extent[hs] = (at + 3) / 4 * 4;
  }

  // Level table, then the bytes top-down.
  EncodedNodes out;
  uint64_t words = 0;
  for (int h = L; h >= kLeafHeight; --h) {
    const size_t hs = static_cast<size_t>(h);
    uint64_t bytes = nodeBytesOf[hs];
    if (h > kLeafHeight) bytes += kHeadSize + uint64_t{kEntrySize} * tables[hs].entries.size();
    const uint64_t w = (bytes + 3) / 4;
    out.table.push_back(LevelInfo{h, r.nodeCount(h), words, w});
    words += w;
  }
  if (words > (uint64_t{1} << 32)) {
    return outOfRange("compact encoding: the node section would have " + std::to_string(words) +
                      " 32-bit words; at most 2^32");
  }
  out.bytes.assign(static_cast<size_t>(words * 4), 0);
  for (const LevelInfo& row : out.table) {
    const int h = row.height;
    const size_t hs = static_cast<size_t>(h);
    uint8_t* p = out.bytes.data() + row.wordOffset * 4;
    if (h == kLeafHeight) {
      for (const uint32_t id : order[hs]) {
        storeLE64(p, r.leaves[id]);
        p += kLeafBytes;
      }
      continue;
    }
    const TableChoice& table = tables[hs];
    const Widths wd = widths[hs];
    p[kHeadRadixAt] = static_cast<uint8_t>(radix);
    p[kHeadWidth2At] = wd.w2;
    p[kHeadWidth3At] = wd.w3;
    storeLE32(p + kHeadTableCountAt, static_cast<uint32_t>(table.entries.size()));
    p += kHeadSize;
    for (const Ref e : table.entries) {
      storeLE32(p + kEntryTargetAt, static_cast<uint32_t>(targetOf(h, e)));
      p[kEntryTransformAt] = e.transform;
      p += kEntrySize;
    }
    const auto& lv = r.level(h);
    for (const uint32_t id : order[hs]) {
      uint8_t* node = p;
      uint16_t header = 0;
      p += kHeaderBytes;
      int o = 0;
      const uint8_t m = lv.masks[id];
      for (uint32_t k = lv.firstChild[id]; k < lv.firstChild[id + 1]; ++k) {
        while (!(m >> o & 1)) ++o;
        const Ref c = refOf(lv.children[k], sideOf(h));
        int index = 0;
        const uint8_t code = pointerCode(h, c, &index);
        header = static_cast<uint16_t>(header | code << (2 * o));
        const int n = static_cast<int>(wd.of(code));
        storeLE(p, code == kCodeTable ? static_cast<uint64_t>(index) : valueOf(h, c), n);
        p += n;
        ++o;
      }
      storeLE16(node, header);
    }
  }
  if (cross) {
    // XCRL: head, one count per height from the root down to 3, the entries.
    const uint64_t count = entriesFrom[kLeafHeight];
    out.cross.assign(static_cast<size_t>(kCrossHeadSize + 4 * uint64_t(L - 2) + 4 * count), 0);
    uint8_t* p = out.cross.data();
    storeLE32(p + kCrossCountAt, static_cast<uint32_t>(L - 2));
    p += kCrossHeadSize;
    for (int g = L; g > kLeafHeight; --g) {
      storeLE32(p, static_cast<uint32_t>(entries[static_cast<size_t>(g)].size()));
      p += 4;
    }
    for (int g = L; g > kLeafHeight; --g) {
      for (const uint32_t id : entries[static_cast<size_t>(g)]) {
        storeLE32(p, pos[static_cast<size_t>(g)][id]);
        p += 4;
      }
    }
  }
  return out;
}

}  // namespace

Result<EncodedNodes> encodeNodes(const Dag& dag, NodeEncoding encoding, int threads) {
  const bool transforms = hasTransforms(encoding);
  if (!hasCrossLevel(encoding)) {
    if (transforms) return layOut(reduceSymmetric(dag, threads), true, false);
    return layOut(dag, false, false);
  }
  if (!transforms) {
    Dag copy = dag;
    return encodeNodes(std::move(copy), encoding, threads);
  }
  RefDag r = reduceSymmetric(dag, threads);
  mergeAcrossLevels(r, true, threads);
  return layOut(r, true, true);
}

Result<EncodedNodes> encodeNodes(Dag&& dag, NodeEncoding encoding, int threads) {
  const bool transforms = hasTransforms(encoding);
  if (!hasCrossLevel(encoding)) {
    if (transforms) return layOut(reduceSymmetric(std::move(dag), threads), true, false);
    Result<EncodedNodes> out = layOut(dag, false, false);
    dag = Dag{};
    return out;
  }
  if (!transforms) {
    // On the Dag itself: its references stay 4-byte ids, the few cross-level
    // ones in side tables.
    for (int h = kLeafHeight; h <= dag.levels; ++h) {
      if (dag.nodeCount(h) >= kCrossBit) {
        return outOfRange("compact encoding: height " + std::to_string(h) +
                          " has 2^31 nodes or more");
      }
    }
    std::vector<std::vector<Ref>> sides;
    mergeAcrossLevels(dag, sides, threads);
    Result<EncodedNodes> out = layOut(dag, false, true, &sides);
    dag = Dag{};
    return out;
  }
  RefDag r = reduceSymmetric(std::move(dag), threads);
  mergeAcrossLevels(r, true, threads);
  return layOut(r, true, true);
}

}  // namespace lsvdag::detail::compact
