// Assembly of a complete file from encoded sections: header, table of
// contents, header checksum, sections at 8-byte boundaries with zero padding.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lsvdag/format.h"

namespace lsvdag::format {

struct EncodedSection {
  std::string tag;              // exactly 4 printable ASCII characters
  uint32_t flags = 0;           // kFlagRequired | compression << kCompressionShift
  std::vector<uint8_t> stored;  // the bytes as they go into the file
  uint64_t rawLength = 0;       // decoded length (== stored.size() when raw)
};

/// The file bytes for `sections`, in the given order, with minimal padding.
std::vector<uint8_t> assembleFile(FormatVersion version,
                                  const std::vector<EncodedSection>& sections);

}  // namespace lsvdag::format
