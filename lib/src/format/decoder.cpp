// FileDecoder's messages and its NODE step: the svdag node words decoded by
// format/svdag/decoder.h, the voxel count checked against GRID, and the
// canonical-form defects of dag/canonical.h placed in the file.
#include "format/decoder.h"

#include <cinttypes>
#include <cstdio>

#include "core/bits.h"
#include "format/compact/decoder.h"
#include "format/compact/encoder.h"
#include "format/compact/layout.h"
#include "format/layout.h"
#include "format/svdag/decoder.h"
#include "format/svdag/layout.h"

namespace lsvdag::detail {

namespace {

std::string num(uint64_t v) { return std::to_string(v); }

}  // namespace

std::string hexText(uint64_t v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "0x%016" PRIx64, v);
  return buf;
}

std::string hexShortText(uint64_t v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "0x%" PRIx64, v);
  return buf;
}

// ---------------------------------------------------------------------------
// Messages and places

Status FileDecoder::corrupt(const std::string& what) const {
  return corruptFile(src_.name() + ": " + what);
}

Status FileDecoder::unsupported(const std::string& what) const {
  return unsupportedFormat(src_.name() + ": " + what);
}

std::string FileDecoder::sectionName(size_t index) const {
  return info_.sections[index].tag + " section";
}

std::string FileDecoder::at(size_t index, uint64_t pos) const {
  const SectionInfo& s = info_.sections[index];
  if (s.compression == kCompressionRaw) return "at byte " + num(s.offset + pos);
  return "at byte " + num(pos) + " of the decoded " + s.tag + " section";
}

int FileDecoder::findSection(const char* tag) const {
  for (size_t i = 0; i < info_.sections.size(); ++i) {
    if (info_.sections[i].tag == tag) return static_cast<int>(i);
  }
  return -1;
}

std::string FileDecoder::nodeAt(const Dag& dag, int height, uint32_t node) const {
  const uint64_t start = info_.heights[static_cast<size_t>(info_.levels - height)].wordOffset;
  return at(static_cast<size_t>(nodes_), 4 * svdag::nodeWord(dag, start, height, node));
}

// ---------------------------------------------------------------------------
// Nodes (spec §8)

Status FileDecoder::decodeNodes(Dag& dag) {
  const size_t ni = static_cast<size_t>(nodes_);
  Payload p;
  LSVDAG_RETURN_IF_ERROR(loadSection(ni, p));
  // decodeLevels() tied the LVLS words to NODE's raw length; zstd output is
  // exactly the raw length, so every row lies inside the payload.
  Dag out;
  out.transform = info_.transform;
  if (info_.encoding == NodeEncoding::kSvdag) {
    const Status st = svdag::decodeWords(
        p.data, info_.levels, info_.heights, [&](uint64_t w) { return at(ni, 4 * w); }, out);
    if (!st.isOk()) return corrupt(st.message());
  } else {
    compact::RefDag ref;
    bool transforms = false;
    // decodeInfo() read XCRL and placed its entries.
    const compact::CrossEntries* cross = cross_ >= 0 ? &crossEntries_ : nullptr;
    const size_t ci = static_cast<size_t>(std::max(cross_, 0));
    auto crossAt = [&](uint64_t b) { return at(ci, b); };
    const Status st = compact::decodeNodes(
        p.data, info_.levels, info_.heights, [&](uint64_t b) { return at(ni, b); }, cross, crossAt,
        ref, &transforms);
    if (!st.isOk()) return corrupt(st.message());
    if (transforms != compact::hasTransforms(info_.encoding)) {
      return corrupt(std::string("XNOD section: the radix of its heights ") +
                     (transforms ? "carries" : "does not carry") +
                     " transforms, but the XLVL flags say the opposite");
    }
    out = compact::expand(ref);
    out.transform = info_.transform;
    compactNodes_ = std::move(p);  // for checkCompactCanonical()
  }
  // The voxel count, per node bottom-up (at most 8^20, no overflow), one
  // height's counts at a time.
  std::vector<uint64_t> counts(out.leaves.size());
  for (size_t i = 0; i < out.leaves.size(); ++i) {
    counts[i] = static_cast<uint64_t>(popcount64(out.leaves[i]));
  }
  for (int h = kLeafHeight + 1; h <= out.levels; ++h) {
    const InteriorLevel& lvl = out.level(h);
    std::vector<uint64_t> up(lvl.nodeCount(), 0);
    for (uint32_t i = 0; i < lvl.nodeCount(); ++i) {
      for (uint32_t k = lvl.firstChild[i]; k < lvl.firstChild[i + 1]; ++k) {
        up[i] += counts[lvl.children[k]];
      }
    }
    counts.swap(up);
  }
  const uint64_t voxels = counts.empty() ? 0 : counts[0];
  if (voxels != info_.voxelCount) {
    return corrupt("GRID section: voxel count " + num(info_.voxelCount) + " " +
                   at(static_cast<size_t>(grid_), kGridVoxelCountAt) + " does not match the " +
                   num(voxels) + " voxels of the NODE section");
  }
  dag = std::move(out);
  return Status::ok();
}

// ---------------------------------------------------------------------------
// Canonical form (docs/architecture.md §Canonical form)

Status FileDecoder::sameAsCanonical(size_t index, const Payload& p,
                                    const std::vector<uint8_t>& want) const {
  const std::string name = info_.sections[index].tag + " section";
  const uint64_t n = std::min<uint64_t>(want.size(), p.size);
  for (uint64_t i = 0; i < n; ++i) {
    if (want[static_cast<size_t>(i)] != p.data[i]) {
      return corrupt(name + ": not in canonical form: byte " + at(index, i) +
                     " differs from the canonical encoding of the same voxels (" +
                     hexShortText(p.data[i]) + ", expected " +
                     hexShortText(want[static_cast<size_t>(i)]) + ")");
    }
  }
  if (want.size() != p.size) {
    return corrupt(name + ": not in canonical form: " + num(p.size) +
                   " bytes, the canonical encoding of the same voxels has " + num(want.size()));
  }
  return Status::ok();
}

Status FileDecoder::checkCompactCanonical(const Dag& dag) const {
  Result<compact::EncodedNodes> again = compact::encodeNodes(dag, info_.encoding, 0);
  if (!again) return corrupt("XNOD section: " + again.status().message());
  if (cross_ >= 0) {
    LSVDAG_RETURN_IF_ERROR(sameAsCanonical(static_cast<size_t>(cross_), crossBytes_, again->cross));
  }
  return sameAsCanonical(static_cast<size_t>(nodes_), compactNodes_, again->bytes);
}

Status FileDecoder::canonicalDefect(const Dag& dag, const CanonicalDefect& d,
                                    const Status& why) const {
  using Kind = CanonicalDefect::Kind;
  const size_t ni = static_cast<size_t>(nodes_);
  const uint64_t h = static_cast<uint64_t>(d.height);
  switch (d.kind) {
    case Kind::kStructure:
      break;
    case Kind::kOrder: {
      const int parentHeight = d.height + 1;
      const uint64_t start =
          info_.heights[static_cast<size_t>(info_.levels - parentHeight)].wordOffset;
      const uint64_t ptrWord =
          svdag::nodeWord(dag, start, parentHeight, d.parent) + 1 + d.reference;
      return corrupt("NODE section: nodes are not in canonical order: the child pointer " +
                     at(ni, ptrWord * 4) + " reaches height-" + num(h) + " node " + num(d.node) +
                     " before node " + num(d.other) +
                     " has been reached (nodes are numbered in depth-first first-visit order)");
    }
    case Kind::kUnreachable:
      return corrupt("NODE section: height-" + num(h) + " node " + num(d.node) + " " +
                     nodeAt(dag, d.height, d.node) + " is not reachable from the root");
    case Kind::kDuplicate: {
      const std::string pair = num(d.node) + " (" + nodeAt(dag, d.height, d.node) + ") and " +
                               num(d.other) + " (" + nodeAt(dag, d.height, d.other) + ")";
      return corrupt(
          "NODE section: " +
          (d.height == kLeafHeight ? "leaves " + pair : "height-" + num(h) + " nodes " + pair) +
          " are identical (a canonical file stores each subtree once)");
    }
  }
  return corrupt("NODE section: " + why.message());
}

}  // namespace lsvdag::detail
