// The .lsvdag decoder: checks every field of an untrusted file before using it
// (format-spec/lsvdag-format.md, "what a decoder MUST check").
//
//   decoder.cpp            messages, NODE (through format/svdag/decoder.h),
//                          canonical defects placed in the file
//   container_decoder.cpp  header, table of contents, section checksums, padding
//   section_decoder.cpp    GRID, LVLS, META
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/byte_source.h"
#include "dag/canonical.h"
#include "format/compact/layout.h"
#include "lsvdag/format.h"

namespace lsvdag::detail {

/// Decodes a file step by step; each step needs the ones before it.
class FileDecoder {
 public:
  explicit FileDecoder(const ByteSource& source) : src_(source) {}

  /// Header and table of contents, including the header checksum.
  Status decodeHeader();
  /// GRID, LVLS and META (with their checksums); LVLS against NODE's length.
  Status decodeInfo();
  /// NODE into `dag`: every word, pointer and mask; the voxel count.
  Status decodeNodes(Dag& dag);
  /// Checksums of sections not decoded (unknown ones) and zero padding.
  Status checkUnreadBytes();
  /// `defect` of a Dag decoded by decodeNodes() (found by checkCanonical()
  /// in dag/canonical.h, which said `why`) as kCorruptFile naming its place
  /// in the NODE section.
  Status canonicalDefect(const Dag& dag, const CanonicalDefect& defect, const Status& why) const;
  /// For a compact encoding: whether the XNOD bytes (kept by decodeNodes())
  /// are the canonical encoding of `dag`, decoded from them, byte for byte.
  Status checkCompactCanonical(const Dag& dag) const;

  const FileInfo& info() const { return info_; }
  FileInfo& info() { return info_; }

 private:
  struct Payload {
    const uint8_t* data = nullptr;
    uint64_t size = 0;
    std::vector<uint8_t> owned;
  };

  Status corrupt(const std::string& what) const;
  Status unsupported(const std::string& what) const;
  std::string sectionName(size_t index) const;
  /// "at byte N" for a position inside a section's decoded bytes.
  std::string at(size_t index, uint64_t pos) const;
  Status loadSection(size_t index, Payload& out);
  // Views section `index`'s stored bytes and checks them against its checksum.
  Status verifySection(size_t index, std::vector<uint8_t>& scratch, const uint8_t** stored);
  Status decodeGrid(const Payload& p);
  Status decodeLevels(const Payload& p);
  Status decodeMeta(const Payload& p);
  /// kOk when the decoded bytes `p` of section `index` are `want`, else the
  /// first differing byte as a canonical-form defect.
  Status sameAsCanonical(size_t index, const Payload& p, const std::vector<uint8_t>& want) const;
  int findSection(const char* tag) const;
  /// "at byte N" of node `node` of height `height` of a decoded `dag`.
  std::string nodeAt(const Dag& dag, int height, uint32_t node) const;

  const ByteSource& src_;
  FileInfo info_;
  uint32_t headerSize_ = 0;
  int grid_ = -1, levels_ = -1, nodes_ = -1, meta_ = -1, cross_ = -1;
  std::vector<bool> verified_;          // per section: checksum checked
  Payload compactNodes_;                // XNOD's bytes, once decodeNodes() has read them
  Payload crossBytes_;                  // XCRL's bytes, once decodeInfo() has read them
  compact::CrossEntries crossEntries_;  // and its entries, placed and checked there
};

/// Message text shared by the decoder's files.
std::string hexText(uint64_t v);       // 0x%016x
std::string hexShortText(uint64_t v);  // 0x%x

}  // namespace lsvdag::detail
