// The .lsvdag file format: writer, reader and validator.
//
// The byte layout is specified in format-spec/lsvdag-format.md. In short:
//
//   offset 0   ┌──────────────────────────────┐
//              │ fixed header (32 bytes)      │ magic "LSVDAG\r\n", version, sizes
//              │ table of contents            │ one 40-byte entry per section
//              │ header checksum (xxh64)      │ covers fixed header + table
//              ├──────────────────────────────┤ 8-byte aligned, zero padding
//              │ GRID  levels, world transform│ required
//              │ LVLS  per-height node table  │ required
//              │ META  key/value strings      │ optional
//              │ NODE  svdag 32-bit words     │ required, raw or zstd
//              └──────────────────────────────┘
//
// Every multi-byte field is little-endian; every byte of a file is covered by a
// checksum or must be zero, so full validation detects any single bit flip.
//
// The format version (major.minor) is separate from the library version.
// Readers refuse another major version, read a newer minor version as far as
// they understand it, skip unknown optional sections and refuse unknown
// required ones.
//
// Readers are safe for untrusted input: every count, offset, length and
// pointer is checked before it is used, allocations are bounded by the file
// size, and every failure is a Status whose message names the file, the check
// and the byte offset.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "lsvdag/api.h"
#include "lsvdag/dag.h"
#include "lsvdag/encoding.h"
#include "lsvdag/status.h"

namespace lsvdag {

/// A version of the file format (not of the library).
struct FormatVersion {
  uint16_t major = 0;
  uint16_t minor = 0;
};

constexpr bool operator==(FormatVersion a, FormatVersion b) {
  return a.major == b.major && a.minor == b.minor;
}
constexpr bool operator!=(FormatVersion a, FormatVersion b) { return !(a == b); }
constexpr bool operator<(FormatVersion a, FormatVersion b) {
  return a.major != b.major ? a.major < b.major : a.minor < b.minor;
}
constexpr bool operator>=(FormatVersion a, FormatVersion b) { return !(a < b); }

/// The newest version this library writes; it reads every 1.x file. A file
/// is written in the oldest version that has the features it uses: a file in
/// the svdag encoding is a 1.0 file, one in a compact encoding 1.1, one
/// merged across levels 1.2.
constexpr FormatVersion kFormatVersion{1, 2};

/// The first format version with each feature. When a later version adds a
/// feature, readers test a file's version against its constant, never against
/// bare numbers.
constexpr FormatVersion kFormatFeatureSectionTable{1, 0};  // header, TOC, xxh64 checksums
constexpr FormatVersion kFormatFeatureZstdSections{1, 0};  // compression method 1 (zstd)
constexpr FormatVersion kFormatFeatureGridSection{1, 0};   // GRID
constexpr FormatVersion kFormatFeatureLevelTable{1, 0};    // LVLS
constexpr FormatVersion kFormatFeatureSvdagNodes{1, 0};    // NODE in the svdag layout
constexpr FormatVersion kFormatFeatureMetadata{1, 0};      // META
constexpr FormatVersion kFormatFeatureCompactNodes{1, 1};  // XNOD + XLVL (compact encodings)
constexpr FormatVersion kFormatFeatureCrossLevel{1, 2};    // XCRL (cross-level merging)

/// "1.0" style text of a version.
LSVDAG_API std::string formatVersionString(FormatVersion version);

/// How a section's bytes are stored.
enum class SectionCompression : uint8_t {
  kRaw = 0,   // stored bytes are the section's bytes
  kZstd = 1,  // stored bytes are one zstd frame
};

/// Free-form key/value metadata (UTF-8). Kept sorted by key, which is also the
/// order in which it is written.
using Metadata = std::map<std::string, std::string>;

/// Well-known metadata keys (other keys are allowed).
constexpr const char* kMetaProducer = "producer";  // program and version that wrote the file
constexpr const char* kMetaOptions = "options";    // options the scene was built with
constexpr const char* kMetaSource = "source";      // input the scene was built from
constexpr const char* kMetaError = "error";        // measured error of a lossy pass
// A glTF scene's make-up (io::readMeshFile): its meshes with triangles, their
// placed copies (one per node that uses one), the triangles voxelized.
constexpr const char* kMetaSourceMeshes = "source.meshes";
constexpr const char* kMetaSourceInstances = "source.instances";
constexpr const char* kMetaSourceTriangles = "source.triangles";
// The lossy pass's options and exact outcome (see lsvdag/lossy.h); numbers as decimal text.
constexpr const char* kMetaLossyMethod = "lossy.method";  // "rate-distortion" or "paper"
constexpr const char* kMetaLossyDiffFactor = "lossy.diff_factor";
constexpr const char* kMetaLossyInflation = "lossy.inflation";  // the paper's method only
constexpr const char* kMetaLossyMaxRefCount = "lossy.max_refcount";
constexpr const char* kMetaLossyStrict = "lossy.strict";  // "true" or "false"; the paper's only
// The rate-distortion method: the gain in force (bytes saved per voxel
// changed), the least gain asked for (without a budget), the topology freedom.
constexpr const char* kMetaLossyGain = "lossy.gain";
constexpr const char* kMetaLossyMinGain = "lossy.min_gain";
constexpr const char* kMetaLossyLooseTopology = "lossy.loose_topology";
// Merges up to a symmetry: "all" or "reflections"; absent when none.
constexpr const char* kMetaLossyTransforms = "lossy.transforms";
constexpr const char* kMetaLossyMaxBytes = "lossy.max_bytes";            // only with a byte budget
constexpr const char* kMetaLossyBytesEncoding = "lossy.bytes_encoding";  // with lossy.max_bytes
constexpr const char* kMetaLossyMaxError = "lossy.max_error";  // only with an error budget
constexpr const char* kMetaLossyVoxelsChanged = "lossy.voxels_changed";
constexpr const char* kMetaLossyVoxelsInput = "lossy.voxels_input";  // voxels before the pass

/// Options of encodeFile() and writeFile().
struct WriteOptions {
  /// Storage of the NODE section. Raw (the default) keeps the file
  /// memory-mappable; zstd makes it smaller.
  SectionCompression nodeCompression = SectionCompression::kRaw;
  /// zstd level in [1, 22] when nodeCompression is kZstd; 3 is zstd's default.
  int zstdLevel = 3;
  /// The node encoding (lsvdag/encoding.h); svdag writes a 1.0 file, compact
  /// and symmetric 1.1, compact-cross and symmetric-cross 1.2.
  NodeEncoding encoding = NodeEncoding::kSvdag;
  /// Threads for the encoding's passes (0: all cores); the bytes do not
  /// depend on the count.
  int threads = 0;
};

/// One entry of a file's table of contents.
struct SectionInfo {
  std::string tag;            // 4 ASCII characters, e.g. "NODE"
  bool required = false;      // a reader that does not know the tag must refuse the file
  uint8_t compression = 0;    // 0 raw, 1 zstd (SectionCompression); others unknown to 1.0
  uint64_t offset = 0;        // byte offset of the stored bytes in the file
  uint64_t storedLength = 0;  // bytes in the file
  uint64_t rawLength = 0;     // bytes after decompression
  uint64_t checksum = 0;      // xxh64 of the stored bytes
  bool known = false;         // whether this library understands the section
};

/// Everything a file says about itself without decoding its nodes.
struct LSVDAG_API FileInfo {
  FormatVersion version;
  uint64_t fileBytes = 0;
  std::vector<SectionInfo> sections;  // in file order
  int levels = 0;
  GridTransform transform;
  uint64_t voxelCount = 0;
  /// The node encoding: NODE + LVLS (svdag), XNOD + XLVL (compact, symmetric) or
  /// XNOD + XLVL + XCRL (compact-cross, symmetric-cross).
  NodeEncoding encoding = NodeEncoding::kSvdag;
  /// The level table of the encoding (LVLS or XLVL, lsvdag/encoding.h),
  /// top-down: heights[0] is the root (height `levels`).
  std::vector<LevelInfo> heights;
  Metadata metadata;  // META (empty without it)

  /// Node count of `height`, 0 for heights outside [2, levels].
  uint32_t nodeCount(int height) const;
  uint64_t totalNodes() const;
  /// 32-bit words of the node section (NODE or XNOD).
  uint64_t nodeWords() const;
  /// The section with `tag`, or null.
  const SectionInfo* section(const std::string& tag) const;
};

/// A decoded file: its nodes, and everything else it says (the metadata is
/// info.metadata).
struct FileContents {
  Dag dag;
  FileInfo info;
};

/// How much of a file validateEncodedFile() and validateFile() check
/// (format-spec/lsvdag-format.md §11).
enum class ValidationMode {
  /// The header and table of contents only: structure, reserved fields,
  /// section bounds and the header checksum. Constant cost.
  kQuick,
  /// Every byte: also every section checksum, every section and node as
  /// decodeFile() checks them, zero padding, and canonical form.
  kFull,
};

/// The outcome of a successful validation.
struct ValidationReport {
  ValidationMode mode = ValidationMode::kQuick;  // what was checked
  FormatVersion version;
  uint64_t fileBytes = 0;
  uint32_t sectionCount = 0;
  int levels = 0;       // kFull only
  uint64_t nodes = 0;   // kFull only
  uint64_t voxels = 0;  // kFull only
};

// ---------------------------------------------------------------------------
// Writing

/// Encodes `dag` and `metadata` as a complete .lsvdag file in memory.
/// The Dag is written in canonical form (docs/architecture.md §Canonical form): when it is not
/// canonical, a reduced copy is written, so the bytes are a function of the
/// voxel set, the transform, the metadata and the options.
/// Fails with kInvalidArgument for an empty Dag, a malformed Dag (see
/// checkStructure), a non-finite origin, a voxel size that is not finite and
/// positive, metadata with an empty key or text that is not valid UTF-8, or
/// options out of range; kOutOfRange when the NODE section would exceed 2^32
/// words; kInternal when zstd fails.
LSVDAG_API Result<std::vector<uint8_t>> encodeFile(const Dag& dag, const Metadata& metadata,
                                                   const WriteOptions& options = {});

/// Encodes as encodeFile() and writes the bytes to `path`: to a temporary file
/// in the same directory first, then renamed over `path`. On any failure no
/// temporary file is left and `path` is unchanged (absent if it was absent).
/// Fails as encodeFile(), or with kIoError (naming the path and the system's
/// reason) when the directory is not writable, the disk is full, or a write,
/// flush, close or rename fails.
LSVDAG_API Status writeFile(const std::string& path, const Dag& dag, const Metadata& metadata,
                            const WriteOptions& options = {});

/// As writeFile() above, taking `dag` over, for scenes near the memory
/// budget: with a compact encoding the symmetry search frees it height by
/// height and the layout needs none of it afterwards, so the Dag and its
/// encoding are not both held whole. The file is the same. `dag` is left
/// empty, whether the write succeeds or fails.
LSVDAG_API Status writeFile(const std::string& path, Dag&& dag, const Metadata& metadata,
                            const WriteOptions& options = {});

// ---------------------------------------------------------------------------
// Reading. `name` is the file name used in error messages.

/// Decodes a complete file from memory: header, table of contents, every
/// section checksum, GRID, LVLS, META and every node (pointers, masks,
/// reserved bits, leaf words, voxel count), and zero padding. Unknown optional
/// sections are skipped. It does not require canonical node order or unique
/// nodes (validate with ValidationMode::kFull for that).
/// Fails with kUnsupportedFormat for a bad magic, another major version, an
/// unknown required section or an unknown compression method of a required
/// section; kCorruptFile for anything else that is wrong.
LSVDAG_API Result<FileContents> decodeFile(const uint8_t* data, size_t size,
                                           const std::string& name = "<memory>");

/// Reads and decodes the file at `path` as decodeFile() does.
/// Also fails with kIoError when the file cannot be opened or read.
LSVDAG_API Result<FileContents> readFile(const std::string& path);

/// Reads only the header, table of contents, GRID, LVLS and META (checking
/// their checksums) without reading or decoding the NODE section, so it costs
/// the same for any scene size. LVLS is checked against NODE's length.
/// Fails as decodeFile() for those parts.
LSVDAG_API Result<FileInfo> decodeFileInfo(const uint8_t* data, size_t size,
                                           const std::string& name = "<memory>");

/// Reads the file at `path` as decodeFileInfo() does; kIoError if unreadable.
LSVDAG_API Result<FileInfo> readFileInfo(const std::string& path);

/// Validates an encoded file. kQuick checks only the header and table of
/// contents (structure, reserved fields, section bounds and the header
/// checksum): fast, constant cost. kFull also checks every section checksum
/// and every node as decodeFile() does, zero padding, and canonical form: no
/// two identical nodes within a height and nodes in canonical first-visit
/// order, with every node reachable. Fails with kCorruptFile or
/// kUnsupportedFormat naming the check and the byte offset; kInvalidArgument
/// for a mode that is neither.
LSVDAG_API Result<ValidationReport> validateEncodedFile(const uint8_t* data, size_t size,
                                                        ValidationMode mode,
                                                        const std::string& name = "<memory>");

/// Validates the file at `path` as validateEncodedFile() does; kIoError if the
/// file cannot be opened or read.
LSVDAG_API Result<ValidationReport> validateFile(const std::string& path, ValidationMode mode);

}  // namespace lsvdag
