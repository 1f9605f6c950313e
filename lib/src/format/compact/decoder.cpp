#include "format/compact/decoder.h"

#include <algorithm>

#include "format/compact/layout.h"

namespace lsvdag::detail::compact {

namespace {

std::string num(uint64_t v) { return std::to_string(v); }

}  // namespace

Status checkCross(const uint8_t* bytes, uint64_t size, int levels,
                  const std::function<std::string(uint64_t)>& at, CrossEntries* out) {
  auto fail = [](const std::string& what) { return corruptFile("XCRL section: " + what); };
  const uint64_t heights = static_cast<uint64_t>(levels - 2);
  const uint64_t head = kCrossHeadSize + 4 * heights;
  if (size < head) {
    return fail("length " + num(size) + " is less than the " + num(head) +
                " bytes of its head for " + num(static_cast<uint64_t>(levels)) + " levels");
  }
  const uint32_t count = loadLE32(bytes + kCrossCountAt);
  if (count != heights) {
    return fail("height count " + num(count) + " " + at(kCrossCountAt) + ", expected " +
                num(heights) + " for " + num(static_cast<uint64_t>(levels)) + " levels");
  }
  if (loadLE32(bytes + kCrossReservedAt) != 0) {
    return fail("reserved field " + at(kCrossReservedAt) + " is not zero");
  }
  CrossEntries c;
  uint64_t total = 0;
  for (int g = levels; g > kLeafHeight; --g) {
    const uint64_t n = loadLE32(bytes + kCrossHeadSize + 4 * static_cast<uint64_t>(levels - g));
    c.from[static_cast<size_t>(g)] = total;
    c.inHeight[static_cast<size_t>(g)] = n;
    total += n;
  }
  c.from[kLeafHeight] = total;
  if (size != head + 4 * total) {
    return fail("length " + num(size) + ", expected " + num(head + 4 * total) + " for " +
                num(total) + " entries");
  }
  c.entries = bytes + head;
  c.count = total;
  for (int g = levels; g > kLeafHeight; --g) {
    const uint64_t b = c.from[static_cast<size_t>(g)];
    for (uint64_t j = b + 1; j < b + c.inHeight[static_cast<size_t>(g)]; ++j) {
      if (c.offset(j) <= c.offset(j - 1)) {
        return fail("entry " + num(j) + " " + at(head + 4 * j) +
                    " is not above the one before it (the entries of a height ascend)");
      }
    }
  }
  *out = c;
  return Status::ok();
}

Status decodeNodes(const uint8_t* bytes, int levels, const std::vector<LevelInfo>& rows,
                   const std::function<std::string(uint64_t)>& at, const CrossEntries* cross,
                   const std::function<std::string(uint64_t)>& crossAt, RefDag& out,
                   bool* transforms) {
  auto fail = [](const std::string& what) { return corruptFile("XNOD section: " + what); };
  RefDag r;
  r.levels = levels;
  r.interior.resize(static_cast<size_t>(levels - 2));
  // Rows are top-down: row i is height levels - i.
  auto rowOf = [&](int h) -> const LevelInfo& { return rows[static_cast<size_t>(levels - h)]; };

  {
    const LevelInfo& row = rowOf(kLeafHeight);
    const uint64_t b = row.wordOffset * 4;
    if (row.wordCount != 2 * uint64_t{row.nodeCount}) {
      return fail("the leaf height holds " + num(row.wordCount) + " words for " +
                  num(row.nodeCount) + " leaves " + at(b) + " (expected 2 per leaf)");
    }
    r.leaves.resize(row.nodeCount);
    for (uint32_t i = 0; i < row.nodeCount; ++i) {
      r.leaves[i] = loadLE64(bytes + b + uint64_t{kLeafBytes} * i);
      if (r.leaves[i] == 0) return fail("leaf " + num(i) + " " + at(b + 8 * i) + " is empty");
    }
  }

  // Node offsets of each interior height, from its node base.
  std::vector<std::vector<uint32_t>> startsOf(static_cast<size_t>(levels + 1));
  uint64_t extentBelow = r.leaves.size();  // targets of the height below
  int radix = -1;
  for (int h = kLeafHeight + 1; h <= levels; ++h) {
    const LevelInfo& row = rowOf(h);
    const uint64_t b = row.wordOffset * 4;
    const uint64_t e = b + row.wordCount * 4;
    const std::string hn = "height " + num(static_cast<uint64_t>(h));
    if (e - b < kHeadSize) return fail(hn + " " + at(b) + " is shorter than its 8-byte head");
    const Head head = Head::read(bytes + b);
    const int rdx = head.radix;
    if (rdx != kRadixPlain && rdx != kRadixTransforms) {
      return fail(hn + ": radix " + num(static_cast<uint64_t>(rdx)) + " " + at(b + kHeadRadixAt) +
                  " is neither 1 nor 48");
    }
    if (radix >= 0 && rdx != radix) {
      return fail(hn + ": radix " + num(static_cast<uint64_t>(rdx)) + " " + at(b + kHeadRadixAt) +
                  " differs from the lower heights' " + num(static_cast<uint64_t>(radix)));
    }
    radix = rdx;
    const Widths w = head.widths;
    if (!head.widthsValid()) {
      return fail(hn + ": pointer widths " + num(w.w2) + " and " + num(w.w3) + " " +
                  at(b + kHeadWidth2At) + " are not 1 <= W2 <= W3 <= 5");
    }
    if (head.reserved != 0) {
      return fail(hn + ": reserved byte " + at(b + kHeadReservedAt) + " is not zero");
    }
    const uint32_t tableCount = head.tableCount;
    if (!head.tableFits(e - b)) {
      return fail(hn + ": table count " + num(tableCount) + " " + at(b + kHeadTableCountAt) +
                  " is over 256 or runs past the height");
    }
    const uint64_t below = r.nodeCount(h - 1);
    const std::vector<uint32_t>& starts = startsOf[static_cast<size_t>(h - 1)];
    // A target into the height below (its id) or, past its extent, a
    // cross-level entry (its index, and the entry's height as level); or false.
    auto resolve = [&](uint64_t target, Ref* c) {
      uint32_t* id = &c->id;
      c->level = 0;
      if (target >= extentBelow && cross != nullptr) {
        const uint64_t j = target - extentBelow;
        if (j >= cross->usableAt(h)) return false;
        c->id = static_cast<uint32_t>(j);
        c->level = static_cast<uint8_t>(cross->heightOf(j, levels));
        return true;
      }
      if (h - 1 == kLeafHeight) {
        if (target >= below) return false;
        *id = static_cast<uint32_t>(target);
        return true;
      }
      const auto it = std::lower_bound(starts.begin(), starts.end(), target);
      if (it == starts.end() || *it != target) return false;
      *id = static_cast<uint32_t>(it - starts.begin());
      return true;
    };
    std::vector<Ref> table(tableCount);
    for (uint32_t i = 0; i < tableCount; ++i) {
      const uint64_t ea = b + kHeadSize + uint64_t{kEntrySize} * i;
      const uint8_t* en = bytes + ea;
      const uint32_t target = loadLE32(en + kEntryTargetAt);
      const uint8_t t = en[kEntryTransformAt];
      if (t >= radix) {
        return fail(hn + ": table entry " + num(i) + " " + at(ea + kEntryTransformAt) +
                    " has transform " + num(t) + ", not below " +
                    num(static_cast<uint64_t>(radix)));
      }
      const uint8_t* pad = en + kEntryTransformAt + 1;
      if (pad[0] != 0 || pad[1] != 0 || pad[2] != 0) {
        return fail(hn + ": table entry " + num(i) + " " + at(ea + kEntryTransformAt + 1) +
                    " has reserved bytes that are not zero");
      }
      if (!resolve(target, &table[i])) {
        return fail(hn + ": table entry " + num(i) + " " + at(ea) + " points to " + num(target) +
                    ", not a node of height " + num(static_cast<uint64_t>(h - 1)) +
                    (cross != nullptr ? " nor a cross-level entry" : ""));
      }
      table[i].transform = t;
    }
    const uint64_t base = b + head.nodesAt();
    RefLevel& lv = r.level(h);
    std::vector<uint32_t> here;
    here.reserve(row.nodeCount);
    lv.masks.reserve(row.nodeCount);
    uint64_t p = base;
    for (uint32_t i = 0; i < row.nodeCount; ++i) {
      if (e - p < kHeaderBytes) {
        return fail(hn + ": node " + num(i) + " " + at(p) + " runs past the end of the height");
      }
      const uint16_t header = loadLE16(bytes + p);
      if (header == 0) return fail(hn + ": node " + num(i) + " " + at(p) + " has no children");
      const uint32_t size = nodeBytes(header, w);
      if (size > e - p) {
        return fail(hn + ": node " + num(i) + " " + at(p) + " runs past the end of the height");
      }
      here.push_back(static_cast<uint32_t>(p - base));
      lv.masks.push_back(maskOf(header));
      uint64_t q = p + kHeaderBytes;
      for (int o = 0; o < 8; ++o) {
        const int code = codeOf(header, o);
        if (code == kCodeNone) continue;
        Ref c;
        if (code == kCodeTable) {
          const uint8_t idx = bytes[q];
          if (idx >= tableCount) {
            return fail(hn + ": pointer " + at(q) + " uses table entry " + num(idx) + " of " +
                        num(tableCount));
          }
          c = table[idx];
        } else {
          const int n = code == kCodeShort ? w.w2 : w.w3;
          const uint64_t v = loadLE(bytes + q, n);
          const uint64_t target = v / static_cast<uint64_t>(radix);
          c.transform = static_cast<uint8_t>(v % static_cast<uint64_t>(radix));
          if (!resolve(target, &c)) {
            return fail(hn + ": pointer " + at(q) + " points to " + num(target) +
                        ", not a node of height " + num(static_cast<uint64_t>(h - 1)) +
                        (cross != nullptr ? " nor a cross-level entry" : ""));
          }
        }
        q += w.of(code);
        lv.children.push_back(c);
      }
      lv.firstChild.push_back(static_cast<uint32_t>(lv.children.size()));
      p += size;
    }
    if (e - p >= 4) {
      return fail(hn + " " + at(p) + " has " + num(e - p) + " bytes after its last node");
    }
    for (; p < e; ++p) {
      if (bytes[p] != 0) return fail("padding byte " + at(p) + " is not zero");
    }
    extentBelow = e - base;
    startsOf[static_cast<size_t>(h)] = std::move(here);
  }
  if (cross != nullptr) {
    // Each entry the first byte of a node of its height; cross-level
    // references from entry indices to node ids.
    std::vector<uint32_t> idOf(static_cast<size_t>(cross->count));
    for (uint64_t j = 0; j < cross->count; ++j) {
      const int g = cross->heightOf(j, levels);
      const std::vector<uint32_t>& s = startsOf[static_cast<size_t>(g)];
      const uint32_t o = cross->offset(j);
      const auto it = std::lower_bound(s.begin(), s.end(), o);
      if (it == s.end() || *it != o) {
        return corruptFile("XCRL section: entry " + num(j) + " " +
                           crossAt(kCrossHeadSize + 4 * static_cast<uint64_t>(levels - 2) + 4 * j) +
                           " is " + num(o) + ", not a node of height " +
                           num(static_cast<uint64_t>(g)));
      }
      idOf[static_cast<size_t>(j)] = static_cast<uint32_t>(it - s.begin());
    }
    for (int h = kLeafHeight + 1; h <= levels; ++h) {
      for (Ref& c : r.level(h).children) {
        if (c.level != 0) c.id = idOf[c.id];
      }
    }
  }
  *transforms = radix == kRadixTransforms;
  out = std::move(r);
  return Status::ok();
}

}  // namespace lsvdag::detail::compact
