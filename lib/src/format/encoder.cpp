// Dag -> .lsvdag bytes (format-spec/lsvdag-format.md, "what an encoder MUST write"),
// in memory (encodeFile) or streamed to a file (writeFile): the small sections
// here, the node words by the svdag encoder (format/svdag/encoder.h), the
// container by format/container.h.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/checksum.h"
#include "core/endian.h"
#include "core/file_io.h"
#include "dag/canonical.h"
#include "format/compact/encoder.h"
#include "format/compact/layout.h"
#include "format/container.h"
#include "format/layout.h"
#include "format/svdag/encoder.h"
#include "format/utf8.h"
#include "format/zstd_codec.h"
#include "lsvdag/format.h"

namespace lsvdag {

namespace {

using detail::appendLE32;
using detail::appendLE64;
using detail::EncodedSection;
using detail::storeLE32;
using detail::storeLE64;
using detail::storeLEF64;

EncodedSection rawSection(const char* tag, bool required, std::vector<uint8_t> bytes) {
  EncodedSection s;
  s.tag = tag;
  s.flags = required ? detail::kFlagRequired : 0u;
  s.rawLength = bytes.size();
  s.stored = std::move(bytes);
  return s;
}

Status checkOptions(const WriteOptions& options) {
  if (options.nodeCompression != SectionCompression::kRaw &&
      options.nodeCompression != SectionCompression::kZstd) {
    return invalidArgument("write options: unknown node compression " +
                           std::to_string(static_cast<int>(options.nodeCompression)));
  }
  if (std::string(encodingName(options.encoding)) == "unknown") {
    return invalidArgument("write options: unknown node encoding " +
                           std::to_string(static_cast<int>(options.encoding)));
  }
  if (options.nodeCompression == SectionCompression::kZstd &&
      (options.zstdLevel < 1 || options.zstdLevel > 22)) {
    return invalidArgument("write options: zstd level " + std::to_string(options.zstdLevel) +
                           " is outside [1, 22]");
  }
  return Status::ok();
}

Status checkTransform(const GridTransform& t) {
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(t.origin[a])) {
      return invalidArgument("cannot write a grid whose origin is not finite");
    }
  }
  if (!std::isfinite(t.voxelSize) || !(t.voxelSize > 0.0)) {
    return invalidArgument("cannot write a grid whose voxel size is not a positive finite number");
  }
  return Status::ok();
}

Status checkMetadata(const Metadata& metadata) {
  for (const auto& [key, value] : metadata) {
    if (key.empty()) return invalidArgument("metadata: empty key");
    if (key.size() > UINT32_MAX || value.size() > UINT32_MAX) {
      return invalidArgument("metadata: entry \"" + key.substr(0, 64) + "\" is longer than 4 GiB");
    }
    if (!detail::isValidUtf8(reinterpret_cast<const uint8_t*>(key.data()), key.size())) {
      return invalidArgument("metadata: a key is not valid UTF-8");
    }
    if (!detail::isValidUtf8(reinterpret_cast<const uint8_t*>(value.data()), value.size())) {
      return invalidArgument("metadata: the value of \"" + key + "\" is not valid UTF-8");
    }
  }
  return Status::ok();
}

std::vector<uint8_t> encodeGrid(const Dag& dag, uint64_t voxels) {
  std::vector<uint8_t> b(detail::kGridSize, 0);
  storeLE32(b.data() + detail::kGridLevelsAt, static_cast<uint32_t>(dag.levels));
  storeLE32(b.data() + detail::kGridReservedAt, 0);
  for (size_t a = 0; a < 3; ++a) {
    storeLEF64(b.data() + detail::kGridOriginAt + 8 * a, dag.transform.origin[a]);
  }
  storeLEF64(b.data() + detail::kGridVoxelSizeAt, dag.transform.voxelSize);
  storeLE64(b.data() + detail::kGridVoxelCountAt, voxels);
  return b;
}

std::vector<uint8_t> encodeMeta(const Metadata& metadata) {
  std::vector<uint8_t> b;
  appendLE32(b, static_cast<uint32_t>(metadata.size()));
  appendLE32(b, 0);
  for (const auto& [key, value] : metadata) {  // std::map: sorted, unique keys
    appendLE32(b, static_cast<uint32_t>(key.size()));
    b.insert(b.end(), key.begin(), key.end());
    appendLE32(b, static_cast<uint32_t>(value.size()));
    b.insert(b.end(), value.begin(), value.end());
  }
  return b;
}

// LVLS (or XLVL, whose head's second field is its flags): the encoding's
// level table, top-down.
std::vector<uint8_t> encodeLevels(const std::vector<LevelInfo>& table, uint32_t flags = 0) {
  std::vector<uint8_t> b;
  appendLE32(b, static_cast<uint32_t>(table.size()));
  appendLE32(b, flags);
  for (const LevelInfo& row : table) {
    appendLE32(b, static_cast<uint32_t>(row.height));
    appendLE32(b, row.nodeCount);
    appendLE64(b, row.wordOffset);
    appendLE64(b, row.wordCount);
  }
  return b;
}

uint64_t totalWords(const std::vector<LevelInfo>& table) {
  uint64_t total = 0;
  for (const LevelInfo& row : table) total += row.wordCount;
  return total;
}

// Everything of a file but its NODE bytes: the checked, canonical Dag, its
// layout and the small sections in file order.
struct Prepared {
  Dag reduced;  // used when the input is not canonical
  const Dag* dag = nullptr;
  NodeEncoding encoding = NodeEncoding::kSvdag;
  std::vector<LevelInfo> table;           // the svdag level table
  detail::compact::EncodedNodes compact;  // a compact encoding's bytes and table
  std::vector<EncodedSection> sections;

  // The oldest version with the features the file uses.
  FormatVersion version() const {
    if (encoding == NodeEncoding::kSvdag) return kFormatFeatureSvdagNodes;
    return detail::compact::hasCrossLevel(encoding) ? kFormatFeatureCrossLevel
                                                    : kFormatFeatureCompactNodes;
  }
  const char* nodeTag() const {
    return encoding == NodeEncoding::kSvdag ? detail::kTagNodes : detail::compact::kTagNodes;
  }
};

// `owned`, when given, is `input` itself, which may then be taken over: a
// compact encoding frees it while encoding.
Status prepare(const Dag& input, const Metadata& metadata, const WriteOptions& options, Prepared& p,
               Dag* owned = nullptr) {
  LSVDAG_RETURN_IF_ERROR(checkOptions(options));
  if (input.empty()) {
    return invalidArgument("cannot write an empty Dag: a .lsvdag file holds at least one voxel");
  }
  if (Status st = checkStructure(input); !st.isOk()) {
    return invalidArgument("cannot write a malformed Dag: " + st.message());
  }
  LSVDAG_RETURN_IF_ERROR(checkTransform(input.transform));
  LSVDAG_RETURN_IF_ERROR(checkMetadata(metadata));
  p.dag = &detail::canonicalForm(input, p.reduced);
  if (owned != nullptr) {  // hold the canonical Dag in p.reduced, free the rest
    if (p.dag == &input) p.reduced = std::move(*owned);
    *owned = Dag{};
    p.dag = &p.reduced;
  }
  p.encoding = options.encoding;
  p.sections.push_back(rawSection(detail::kTagGrid, true, encodeGrid(*p.dag, voxelCount(*p.dag))));
  if (p.encoding == NodeEncoding::kSvdag) {
    LSVDAG_ASSIGN_OR_RETURN(p.table, detail::svdag::encodableLevelTable(*p.dag));
    p.sections.push_back(rawSection(detail::kTagLevels, true, encodeLevels(p.table)));
  } else {
    const bool transforms = detail::compact::hasTransforms(p.encoding);
    if (owned != nullptr) {
      LSVDAG_ASSIGN_OR_RETURN(p.compact, detail::compact::encodeNodes(std::move(p.reduced),
                                                                      p.encoding, options.threads));
      p.dag = nullptr;  // freed: the compact bytes are all that is needed now
    } else {
      LSVDAG_ASSIGN_OR_RETURN(p.compact,
                              detail::compact::encodeNodes(*p.dag, p.encoding, options.threads));
    }
    p.sections.push_back(rawSection(
        detail::compact::kTagLevels, true,
        encodeLevels(p.compact.table, transforms ? detail::compact::kLevelsFlagTransforms : 0u)));
    if (detail::compact::hasCrossLevel(p.encoding)) {
      p.sections.push_back(
          rawSection(detail::compact::kTagCross, true, std::move(p.compact.cross)));
    }
  }
  if (!metadata.empty()) {
    p.sections.push_back(rawSection(detail::kTagMeta, false, encodeMeta(metadata)));
  }
  return Status::ok();
}

// Writes a file with a raw node section to `fd` without holding the file's
// bytes: the sections in order, the node section (NODE encoded and
// checksummed block by block, XNOD from its laid-out bytes), then the header
// (which holds that checksum) over the zeros left for it.
Status streamFile(int fd, const std::string& path, const Prepared& p) {
  const bool svdag = p.encoding == NodeEncoding::kSvdag;
  const uint64_t nodeBytes = svdag ? totalWords(p.table) * 4 : p.compact.bytes.size();
  std::vector<uint64_t> lengths;
  std::vector<detail::SectionEntry> entries;
  for (const EncodedSection& s : p.sections) {
    lengths.push_back(s.stored.size());
    entries.push_back(
        {s.tag, s.flags, s.stored.size(), s.rawLength, xxh64(s.stored.data(), s.stored.size())});
  }
  lengths.push_back(nodeBytes);
  const detail::FileLayout layout = detail::layoutFile(lengths);

  uint64_t at = 0;
  const std::vector<uint8_t> zeros(64, 0);
  auto padTo = [&](uint64_t offset) -> Status {
    while (at < offset) {
      const size_t n = static_cast<size_t>(std::min<uint64_t>(offset - at, zeros.size()));
      LSVDAG_RETURN_IF_ERROR(detail::writeAllBytes(fd, zeros.data(), n, path));
      at += n;
    }
    return Status::ok();
  };
  LSVDAG_RETURN_IF_ERROR(padTo(layout.headerSize));  // the header comes last
  for (size_t i = 0; i < p.sections.size(); ++i) {
    LSVDAG_RETURN_IF_ERROR(padTo(layout.offsets[i]));
    const std::vector<uint8_t>& b = p.sections[i].stored;
    LSVDAG_RETURN_IF_ERROR(detail::writeAllBytes(fd, b.data(), b.size(), path));
    at += b.size();
  }
  LSVDAG_RETURN_IF_ERROR(padTo(layout.offsets.back()));

  Xxh64Stream hash;
  std::vector<uint8_t> buffer(size_t{1} << 20);
  size_t used = 0;
  Status failed;
  // After a failed write the rest is still emitted (emitWords cannot stop)
  // but dropped: the buffer is emptied on every flush either way.
  auto flush = [&] {
    if (used != 0 && failed.isOk()) {
      hash.update(buffer.data(), used);
      failed = detail::writeAllBytes(fd, buffer.data(), used, path);
      at += used;
    }
    used = 0;
  };
  if (svdag) {
    detail::svdag::emitWords(*p.dag, p.table, [&](uint32_t w) {
      storeLE32(buffer.data() + used, w);
      used += 4;
      if (used == buffer.size()) flush();
    });
    flush();
    LSVDAG_RETURN_IF_ERROR(failed);
  } else {
    // A compact encoding's bytes are laid out already (bottom-up, so they
    // cannot be emitted as they are made).
    const std::vector<uint8_t>& b = p.compact.bytes;
    hash.update(b.data(), b.size());
    LSVDAG_RETURN_IF_ERROR(detail::writeAllBytes(fd, b.data(), b.size(), path));
    at += b.size();
  }
  LSVDAG_RETURN_IF_ERROR(padTo(layout.fileSize));

  entries.push_back({p.nodeTag(), detail::kFlagRequired, nodeBytes, nodeBytes, hash.digest()});
  const std::vector<uint8_t> header = detail::encodeHeader(p.version(), entries, layout);
  return detail::writeAllBytesAt(fd, header.data(), header.size(), 0, path);
}

// The file of a prepared Dag, in memory.
Result<std::vector<uint8_t>> assemble(Prepared& p, const WriteOptions& options) {
  EncodedSection nodes =
      rawSection(p.nodeTag(), true,
                 p.encoding == NodeEncoding::kSvdag ? detail::svdag::encodeWords(*p.dag, p.table)
                                                    : std::move(p.compact.bytes));
  if (options.nodeCompression == SectionCompression::kZstd) {
    LSVDAG_ASSIGN_OR_RETURN(
        nodes.stored,
        detail::zstdCompress(nodes.stored.data(), nodes.stored.size(), options.zstdLevel));
    nodes.flags |= uint32_t{detail::kCompressionZstd} << detail::kCompressionShift;
  }
  p.sections.push_back(std::move(nodes));
  return detail::assembleFile(p.version(), p.sections);
}

// A prepared Dag to `path`: streamed when the node section is raw.
Status writePrepared(const std::string& path, Prepared& p, const WriteOptions& options) {
  if (options.nodeCompression == SectionCompression::kRaw) {
    return detail::replaceFileAtomically(
        path, [&](int fd, const std::string&) { return streamFile(fd, path, p); });
  }
  LSVDAG_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, assemble(p, options));
  return detail::replaceFileAtomically(path, [&](int fd, const std::string&) {
    return detail::writeAllBytes(fd, bytes.data(), bytes.size(), path);
  });
}

}  // namespace

Status writeFile(const std::string& path, const Dag& dag, const Metadata& metadata,
                 const WriteOptions& options) {
  Prepared p;
  LSVDAG_RETURN_IF_ERROR(prepare(dag, metadata, options, p));
  return writePrepared(path, p, options);
}

Status writeFile(const std::string& path, Dag&& dag, const Metadata& metadata,
                 const WriteOptions& options) {
  Prepared p;
  LSVDAG_RETURN_IF_ERROR(prepare(dag, metadata, options, p, &dag));
  return writePrepared(path, p, options);
}

Result<std::vector<uint8_t>> encodeFile(const Dag& input, const Metadata& metadata,
                                        const WriteOptions& options) {
  Prepared p;
  LSVDAG_RETURN_IF_ERROR(prepare(input, metadata, options, p));
  return assemble(p, options);
}

}  // namespace lsvdag
