// An independent, trusting model of the .lsvdag container for building test
// inputs: parse a valid file into sections, change anything (versions, tags,
// flags, payloads), and assemble it again with fresh offsets and checksums.
// Written from the spec, separately from lib/src/format, so the tests do not
// just mirror the encoder.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "lsvdag/dag.h"

namespace lsvdag::test {

struct RawSection {
  std::string tag;
  uint32_t flags = 0;
  std::vector<uint8_t> stored;
  uint64_t rawLength = 0;
};

struct RawFile {
  uint16_t major = 1;
  uint16_t minor = 0;
  uint16_t tocEntrySize = 40;
  uint16_t headerFlags = 0;
  uint32_t fixedHeaderSize = 32;  // more than 32 only for newer minors
  std::vector<RawSection> sections;

  RawSection* find(const std::string& tag);
  size_t indexOf(const std::string& tag) const;
};

/// Parses a valid file (test input only: aborts the test on nonsense).
RawFile parseRaw(const std::vector<uint8_t>& bytes);

/// Assembles `file`: offsets at 8-byte boundaries, zero padding, lengths and
/// checksums computed. `extraPadding` zero bytes go before every section.
std::vector<uint8_t> assembleRaw(const RawFile& file, uint64_t extraPadding = 0);

/// The decoded bytes of a section (zstd frames are decompressed).
std::vector<uint8_t> payloadOf(const RawSection& section);
/// Replaces a section's bytes with `payload`, stored raw.
void setRawPayload(RawSection& section, std::vector<uint8_t> payload);
/// Replaces a section's bytes with `payload`, stored as a zstd frame.
void setZstdPayload(RawSection& section, const std::vector<uint8_t>& payload, int level = 3);

/// Offset of TOC entry `i` of an assembled file (fixed header of 32 bytes).
inline size_t tocEntryAt(size_t i) { return 32 + 40 * i; }
/// Recomputes the header checksum of an assembled file in place.
void resealHeader(std::vector<uint8_t>& bytes);

uint32_t getLE32(const std::vector<uint8_t>& b, size_t at);
uint64_t getLE64(const std::vector<uint8_t>& b, size_t at);
void putLE16(std::vector<uint8_t>& b, size_t at, uint16_t v);
void putLE32(std::vector<uint8_t>& b, size_t at, uint32_t v);
void putLE64(std::vector<uint8_t>& b, size_t at, uint64_t v);

/// The whole content of a file; empty if it cannot be read.
std::vector<uint8_t> readBytes(const std::string& path);

}  // namespace lsvdag::test

// Independent payload writers, for files the library's encoder refuses to
// produce (non-canonical node order, duplicates, unreachable nodes).

namespace lsvdag::test {

struct SvdagPayloads {
  std::vector<uint8_t> levels;  // LVLS
  std::vector<uint8_t> nodes;   // NODE (raw)
};

/// LVLS and NODE bytes for `dag` exactly as given (no reduction, no checks).
SvdagPayloads svdagPayloads(const Dag& dag);

/// GRID bytes.
std::vector<uint8_t> gridPayload(int levels, const GridTransform& t, uint64_t voxels);

/// META bytes for entries in the given order (not sorted, not checked).
std::vector<uint8_t> metaPayload(const std::vector<std::pair<std::string, std::string>>& entries);

}  // namespace lsvdag::test
