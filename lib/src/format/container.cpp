#include "format/container.h"

#include <algorithm>
#include <cassert>
#include <cstddef>

#include "core/checksum.h"
#include "core/endian.h"
#include "format/layout.h"

namespace lsvdag::format {

std::vector<uint8_t> assembleFile(FormatVersion version,
                                  const std::vector<EncodedSection>& sections) {
  const uint64_t count = sections.size();
  const uint64_t headerSize = kFixedHeaderSize + count * kTocEntrySize + kHeaderChecksumSize;
  std::vector<uint64_t> offsets(sections.size());
  uint64_t end = headerSize;
  for (size_t i = 0; i < sections.size(); ++i) {
    offsets[i] = alignUp(end, kSectionAlignment);
    end = offsets[i] + sections[i].stored.size();
  }
  const uint64_t fileSize = alignUp(end, kSectionAlignment);

  std::vector<uint8_t> out(static_cast<size_t>(fileSize), 0);  // padding stays zero
  uint8_t* h = out.data();
  for (size_t i = 0; i < kMagicSize; ++i) h[i] = kMagic[i];
  storeLE16(h + kHeaderMajorAt, version.major);
  storeLE16(h + kHeaderMinorAt, version.minor);
  storeLE32(h + kHeaderSizeAt, static_cast<uint32_t>(headerSize));
  storeLE32(h + kHeaderSectionCountAt, static_cast<uint32_t>(count));
  storeLE16(h + kHeaderTocEntrySizeAt, static_cast<uint16_t>(kTocEntrySize));
  storeLE16(h + kHeaderFlagsAt, 0);
  storeLE64(h + kHeaderFileSizeAt, fileSize);
  for (size_t i = 0; i < sections.size(); ++i) {
    const EncodedSection& s = sections[i];
    assert(s.tag.size() == 4);
    uint8_t* e = h + kFixedHeaderSize + i * kTocEntrySize;
    for (size_t k = 0; k < 4; ++k) e[kEntryTagAt + k] = static_cast<uint8_t>(s.tag[k]);
    storeLE32(e + kEntryFlagsAt, s.flags);
    storeLE64(e + kEntryOffsetAt, offsets[i]);
    storeLE64(e + kEntryStoredLengthAt, s.stored.size());
    storeLE64(e + kEntryRawLengthAt, s.rawLength);
    storeLE64(e + kEntryChecksumAt, xxh64(s.stored.data(), s.stored.size()));
    if (!s.stored.empty()) {
      std::copy(s.stored.begin(), s.stored.end(), out.begin() + static_cast<ptrdiff_t>(offsets[i]));
    }
  }
  const size_t checksumAt = static_cast<size_t>(headerSize - kHeaderChecksumSize);
  storeLE64(h + checksumAt, xxh64(h, checksumAt));
  return out;
}

}  // namespace lsvdag::format
