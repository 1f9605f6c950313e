// The container of format-spec/lsvdag-format.md: the header and table of
// contents (§3, §4), section checksums and payloads (§5), padding (§5.2).
#include <algorithm>
#include <cstring>
#include <unordered_set>

#include "core/checksum.h"
#include "core/endian.h"
#include "core/text.h"
#include "format/compact/layout.h"
#include "format/decoder.h"
#include "format/layout.h"
#include "format/zstd_codec.h"

namespace lsvdag::detail {

namespace {

std::string num(uint64_t v) { return std::to_string(v); }

bool isTagByte(uint8_t c) { return c >= 0x21 && c <= 0x7E; }

constexpr uint64_t kPaddingChunk = uint64_t{1} << 20;

// What a file that is not an .lsvdag file looks like, from its first bytes
// (`n` of them, at most 64) and its size: a known format's name, "text", or
// the first bytes in hexadecimal.
std::string describeForeignBytes(const uint8_t* p, size_t n, uint64_t size) {
  auto starts = [&](const char* magic, size_t len) {
    return n >= len && std::memcmp(p, magic, len) == 0;
  };
  if (starts("\x89PNG", 4)) return "it is a PNG image";
  if (starts("\x28\xB5\x2F\xFD", 4)) return "it is zstd-compressed (decompress it first)";
  if (starts("\x1F\x8B", 2)) return "it is gzip-compressed (decompress it first)";
  if (starts("\x20\x42\x44\x56\0\0\0\0", 8)) return "it is an OpenVDB file (name it .vdb)";
  if (starts("ply\n", 4) || starts("ply\r", 4)) return "it is a PLY mesh (name it .ply)";
  if (starts("DRACO", 5)) return "it is a Draco mesh (name it .drc)";
  // The paper tool's .svdag: a 44-byte header whose last field is the
  // number of 32-bit words that follow.
  if (n >= 44 && size >= 44 && (size - 44) % 4 == 0 &&
      (uint64_t{p[40]} | uint64_t{p[41]} << 8 | uint64_t{p[42]} << 16 | uint64_t{p[43]} << 24) ==
          (size - 44) / 4) {
    return "it looks like the paper tool's .svdag (name it .svdag)";
  }
  bool text = n > 0;
  for (size_t i = 0; i < n && text; ++i) {
    text = (p[i] >= 0x20 && p[i] < 0x7F) || p[i] == '\n' || p[i] == '\r' || p[i] == '\t';
  }
  if (text) return "it is text";
  static const char* kHex = "0123456789abcdef";
  std::string hex;
  for (size_t i = 0; i < std::min<size_t>(n, 8); ++i) {
    hex += (i ? " " : "");
    hex += kHex[p[i] >> 4];
    hex += kHex[p[i] & 15];
  }
  return "no known format starts with bytes " + hex;
}

}  // namespace

// ---------------------------------------------------------------------------
// Header and table of contents (spec §3, §4, §5)

Status FileDecoder::decodeHeader() {
  const uint64_t size = src_.size();
  info_.fileBytes = size;
  if (size == 0) return corrupt("file is empty (a .lsvdag file starts with a 32-byte header)");
  std::vector<uint8_t> scratch;
  const uint8_t* h = nullptr;
  const uint64_t have = std::min<uint64_t>(size, kFixedHeaderSize);
  LSVDAG_RETURN_IF_ERROR(src_.view(0, have, scratch, &h));

  const size_t magicHave = static_cast<size_t>(std::min<uint64_t>(have, kMagicSize));
  if (std::memcmp(h, kMagic, magicHave) != 0) {
    static const uint8_t kMangled[7] = {'L', 'S', 'V', 'D', 'A', 'G', '\n'};
    if (have >= 7 && std::memcmp(h, kMangled, 7) == 0) {
      return unsupported(
          "not an .lsvdag file: bad magic at byte 0 (\"\\r\\n\" became \"\\n\": was the file "
          "transferred in text mode?)");
    }
    // Say what the file looks like instead of showing its bytes.
    std::vector<uint8_t> head;
    const uint8_t* b = nullptr;
    const uint64_t look = std::min<uint64_t>(size, 64);
    LSVDAG_RETURN_IF_ERROR(src_.view(0, look, head, &b));
    return unsupported(
        "not an .lsvdag file: bad magic at byte 0, where \"LSVDAG\\r\\n\" belongs; " +
        describeForeignBytes(b, static_cast<size_t>(look), size));
  }
  if (have < kHeaderMajorAt + 2) {
    return corrupt("file is truncated: " + num(size) + " bytes, shorter than the " +
                   num(kFixedHeaderSize) + "-byte header");
  }
  const uint16_t major = loadLE16(h + kHeaderMajorAt);
  if (major != kFormatVersion.major) {
    return unsupported("unsupported major version " + num(major) + " (this reader supports " +
                       num(kFormatVersion.major) + ")");
  }
  if (have < kFixedHeaderSize) {
    return corrupt("file is truncated: " + num(size) + " bytes, shorter than the " +
                   num(kFixedHeaderSize) + "-byte header");
  }
  const uint16_t minor = loadLE16(h + kHeaderMinorAt);
  const uint32_t headerSize = loadLE32(h + kHeaderSizeAt);
  const uint32_t count = loadLE32(h + kHeaderSectionCountAt);
  const uint16_t entrySize = loadLE16(h + kHeaderTocEntrySizeAt);
  const uint16_t headerFlags = loadLE16(h + kHeaderFlagsAt);
  const uint64_t fileSize = loadLE64(h + kHeaderFileSizeAt);
  info_.version = FormatVersion{major, minor};
  const bool exactMinor = minor <= kFormatVersion.minor;  // a version this reader knows

  // Sizes first: they say how many bytes the header checksum covers.
  if (exactMinor ? entrySize != kTocEntrySize : (entrySize < kTocEntrySize || entrySize % 8 != 0)) {
    return corrupt("header: table-of-contents entry size " + num(entrySize) + " at byte " +
                   num(kHeaderTocEntrySizeAt) + " is not " + num(kTocEntrySize));
  }
  if (count == 0) {
    return corrupt("header: section count 0 at byte " + num(kHeaderSectionCountAt) +
                   " (GRID, LVLS and NODE are required)");
  }
  const uint64_t tocBytes = uint64_t{count} * entrySize;
  if (uint64_t{headerSize} < kFixedHeaderSize + tocBytes + kHeaderChecksumSize) {
    return corrupt("header: header size " + num(headerSize) + " at byte " + num(kHeaderSizeAt) +
                   " is too small for " + num(count) + " table-of-contents entries");
  }
  const uint64_t fixedSize = headerSize - tocBytes - kHeaderChecksumSize;
  if (exactMinor ? fixedSize != kFixedHeaderSize : fixedSize % 8 != 0) {
    return corrupt("header: header size " + num(headerSize) + " at byte " + num(kHeaderSizeAt) +
                   " does not match " + num(count) + " table-of-contents entries (expected " +
                   num(kFixedHeaderSize + tocBytes + kHeaderChecksumSize) + ")");
  }
  if (headerSize > size) {
    return corrupt("file is truncated: " + num(size) + " bytes, but the header and table of " +
                   "contents take " + num(headerSize) + " bytes");
  }
  LSVDAG_RETURN_IF_ERROR(src_.view(0, headerSize, scratch, &h));
  const uint64_t checksumAt = headerSize - kHeaderChecksumSize;
  const uint64_t stored = loadLE64(h + checksumAt);
  const uint64_t computed = xxh64(h, static_cast<size_t>(checksumAt));
  if (stored != computed) {
    return corrupt("header checksum mismatch at byte " + num(checksumAt) + ": stored " +
                   hexText(stored) + ", computed " + hexText(computed) + " over bytes 0.." +
                   num(checksumAt - 1));
  }
  if (headerFlags != 0) {
    return corrupt("header: reserved header flags " + hexShortText(headerFlags) + " at byte " +
                   num(kHeaderFlagsAt) + " are not zero");
  }
  if (fileSize != size) {
    if (fileSize > size) {
      return corrupt("file is truncated: " + num(size) + " bytes, but the header at byte " +
                     num(kHeaderFileSizeAt) + " says " + num(fileSize));
    }
    return corrupt("file has " + num(size) + " bytes, but the header at byte " +
                   num(kHeaderFileSizeAt) + " says " + num(fileSize) + " (trailing data)");
  }
  headerSize_ = headerSize;

  // The table may be long (its size is bounded only by the file's): linear
  // work per entry, messages built only on failure.
  uint64_t prevEnd = headerSize;
  int prev = -1;
  std::unordered_set<uint32_t> tags;
  info_.sections.clear();
  info_.sections.reserve(count);
  for (uint32_t i = 0; i < count; ++i) {
    const uint64_t entryAt = fixedSize + uint64_t{i} * entrySize;
    const uint8_t* e = h + entryAt;
    auto where = [i, entryAt] {
      return "(table-of-contents entry " + num(i) + " at byte " + num(entryAt) + ")";
    };
    for (size_t k = 0; k < 4; ++k) {
      if (!isTagByte(e[kEntryTagAt + k])) {
        return corrupt("table of contents: tag " + detail::quoted(e + kEntryTagAt, 4) + " " +
                       where() + " is not 4 printable ASCII characters");
      }
    }
    SectionInfo s;
    s.tag.assign(reinterpret_cast<const char*>(e + kEntryTagAt), 4);
    const uint32_t flags = loadLE32(e + kEntryFlagsAt);
    s.required = (flags & kFlagRequired) != 0;
    s.compression = static_cast<uint8_t>((flags & kCompressionMask) >> kCompressionShift);
    s.offset = loadLE64(e + kEntryOffsetAt);
    s.storedLength = loadLE64(e + kEntryStoredLengthAt);
    s.rawLength = loadLE64(e + kEntryRawLengthAt);
    s.checksum = loadLE64(e + kEntryChecksumAt);
    auto name = [&s, &where] { return "section '" + s.tag + "' " + where(); };
    const uint64_t flagsAt = entryAt + kEntryFlagsAt;
    if ((flags & kReservedFlagsMask) != 0) {
      return corrupt(name() + ": reserved flag bits " + hexShortText(flags & kReservedFlagsMask) +
                     " at byte " + num(flagsAt) + " are set");
    }
    if (!tags.insert(loadLE32(e + kEntryTagAt)).second) {
      return corrupt(name() + ": a second section with this tag");
    }
    s.known = s.tag == kTagGrid || s.tag == kTagLevels || s.tag == kTagNodes || s.tag == kTagMeta ||
              (info_.version >= kFormatFeatureCompactNodes &&
               (s.tag == compact::kTagNodes || s.tag == compact::kTagLevels)) ||
              (info_.version >= kFormatFeatureCrossLevel && s.tag == compact::kTagCross);
    if (!s.known && s.required) {
      return unsupported("unknown required section '" + s.tag + "' " + where() +
                         ": the file needs a newer reader");
    }
    if (s.known) {
      const bool mustBeRequired = s.tag != kTagMeta;
      if (s.required != mustBeRequired) {
        return corrupt(name() + ": flags " + hexShortText(flags) + " at byte " + num(flagsAt) +
                       (mustBeRequired ? " do not mark it required" : " mark it required"));
      }
    }
    const bool knownCompression =
        s.compression == kCompressionRaw || s.compression == kCompressionZstd;
    if (!knownCompression && s.required) {
      return unsupported(name() + ": unknown compression method " + num(s.compression) +
                         " in the flags at byte " + num(flagsAt));
    }
    if (s.offset % kSectionAlignment != 0) {
      return corrupt(name() + ": offset " + num(s.offset) + " at byte " +
                     num(entryAt + kEntryOffsetAt) + " is not a multiple of 8");
    }
    if (s.offset < prevEnd) {
      return corrupt(name() + ": offset " + num(s.offset) + " at byte " +
                     num(entryAt + kEntryOffsetAt) + " overlaps " +
                     (prev < 0
                          ? std::string("the header")
                          : "section '" + info_.sections[static_cast<size_t>(prev)].tag + "'") +
                     " (which ends at byte " + num(prevEnd) + ")");
    }
    if (s.offset > size || s.storedLength > size - s.offset) {
      return corrupt(name() + ": stored length " + num(s.storedLength) + " at byte " +
                     num(entryAt + kEntryStoredLengthAt) + " runs past the end of the file (" +
                     num(size) + " bytes)");
    }
    if (s.compression == kCompressionRaw && s.rawLength != s.storedLength) {
      return corrupt(name() + ": raw length " + num(s.rawLength) + " at byte " +
                     num(entryAt + kEntryRawLengthAt) + " differs from the stored length " +
                     num(s.storedLength) + " of an uncompressed section");
    }
    prevEnd = s.offset + s.storedLength;
    prev = static_cast<int>(i);
    info_.sections.push_back(std::move(s));
  }
  grid_ = findSection(kTagGrid);
  meta_ = findSection(kTagMeta);
  if (grid_ < 0) return corrupt(std::string("missing required section '") + kTagGrid + "'");
  // Exactly one node encoding with its level table (spec §12).
  const bool svdag = findSection(kTagNodes) >= 0 || findSection(kTagLevels) >= 0;
  const bool compact =
      findSection(compact::kTagNodes) >= 0 || findSection(compact::kTagLevels) >= 0;
  if (svdag && compact) {
    return corrupt("the file holds two node encodings (NODE/LVLS and XNOD/XLVL); it may hold one");
  }
  const char* nodesTag = compact ? compact::kTagNodes : kTagNodes;
  const char* levelsTag = compact ? compact::kTagLevels : kTagLevels;
  for (const char* tag : {levelsTag, nodesTag}) {
    if (findSection(tag) < 0) return corrupt(std::string("missing required section '") + tag + "'");
  }
  levels_ = findSection(levelsTag);
  nodes_ = findSection(nodesTag);
  cross_ = findSection(compact::kTagCross);
  if (cross_ >= 0 && !compact) {
    return corrupt(std::string("section '") + compact::kTagCross +
                   "' (cross-level entries) in a file without XNOD/XLVL");
  }
  info_.encoding = compact ? NodeEncoding::kCompact : NodeEncoding::kSvdag;
  verified_.assign(info_.sections.size(), false);
  return Status::ok();
}

// ---------------------------------------------------------------------------
// Sections

Status FileDecoder::verifySection(size_t index, std::vector<uint8_t>& scratch,
                                  const uint8_t** stored) {
  const SectionInfo& s = info_.sections[index];
  LSVDAG_RETURN_IF_ERROR(src_.view(s.offset, s.storedLength, scratch, stored));
  const uint64_t computed = xxh64(*stored, static_cast<size_t>(s.storedLength));
  if (computed != s.checksum) {
    return corrupt(sectionName(index) + ": checksum mismatch: stored " + hexText(s.checksum) +
                   ", computed " + hexText(computed) + " over bytes " + num(s.offset) + ".." +
                   num(s.offset + s.storedLength) + " (exclusive)");
  }
  verified_[index] = true;
  return Status::ok();
}

Status FileDecoder::loadSection(size_t index, Payload& out) {
  const SectionInfo& s = info_.sections[index];
  std::vector<uint8_t> scratch;
  const uint8_t* stored = nullptr;
  LSVDAG_RETURN_IF_ERROR(verifySection(index, scratch, &stored));
  if (s.compression == kCompressionRaw) {
    if (scratch.empty()) {
      out.data = stored;
    } else {
      out.owned = std::move(scratch);
      out.data = out.owned.data();
    }
    out.size = s.storedLength;
    return Status::ok();
  }
  std::string why;
  if (!zstdDecompress(stored, static_cast<size_t>(s.storedLength), s.rawLength, out.owned, why)) {
    return corrupt(sectionName(index) + " (zstd, stored at byte " + num(s.offset) + "): " + why);
  }
  out.data = out.owned.data();
  out.size = out.owned.size();
  return Status::ok();
}

// ---------------------------------------------------------------------------
// Unread sections and padding (spec §5)

Status FileDecoder::checkUnreadBytes() {
  std::vector<uint8_t> scratch;
  for (size_t i = 0; i < info_.sections.size(); ++i) {
    if (verified_[i]) continue;
    const uint8_t* stored = nullptr;
    LSVDAG_RETURN_IF_ERROR(verifySection(i, scratch, &stored));
  }
  // Padding before section `next` (or after the last one when next == n).
  const size_t n = info_.sections.size();
  auto checkZero = [&](uint64_t from, uint64_t to, size_t next) -> Status {
    for (uint64_t chunk = from; chunk < to; chunk += kPaddingChunk) {
      const uint64_t len = std::min(kPaddingChunk, to - chunk);
      const uint8_t* b = nullptr;
      LSVDAG_RETURN_IF_ERROR(src_.view(chunk, len, scratch, &b));
      for (uint64_t k = 0; k < len; ++k) {
        if (b[k] == 0) continue;
        const std::string before =
            next == 0 ? "the header" : "section '" + info_.sections[next - 1].tag + "'";
        const std::string where =
            next == n ? "after " + before
                      : "between " + before + " and section '" + info_.sections[next].tag + "'";
        return corrupt("padding byte " + hexShortText(b[k]) + " at byte " + num(chunk + k) + " " +
                       where + " is not zero");
      }
    }
    return Status::ok();
  };
  uint64_t prevEnd = headerSize_;
  for (size_t i = 0; i < n; ++i) {
    LSVDAG_RETURN_IF_ERROR(checkZero(prevEnd, info_.sections[i].offset, i));
    prevEnd = info_.sections[i].offset + info_.sections[i].storedLength;
  }
  return checkZero(prevEnd, info_.fileBytes, n);
}

}  // namespace lsvdag::detail
