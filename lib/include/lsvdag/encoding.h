// Node encodings and their sizes (docs/architecture.md §Sizes).
//
// A node encoding lays a Dag's nodes out as 32-bit words. The svdag encoding
// is the NODE section of a .lsvdag file (format-spec/lsvdag-format.md §8),
// with its level table, the LVLS section (§7); the paper tool's `.svdag`
// files (lsvdag/io/svdag_io.h) are another. Each encoding reports its own
// size here. A later format version adds an encoding as a section of its own
// with a level table of its own (format-spec §12).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lsvdag/api.h"
#include "lsvdag/dag.h"
#include "lsvdag/status.h"

namespace lsvdag {

/// The node encodings a .lsvdag file can hold (format-spec/lsvdag-format.md
/// §8 and §12.1). Each is traversed in place by DagView.
enum class NodeEncoding : uint8_t {
  /// NODE + LVLS (format 1.0): 32-bit words, a header word per node and one
  /// word per child pointer.
  kSvdag = 0,
  /// XNOD + XLVL (format 1.1) without transforms: pointer compression only.
  /// Nodes ordered by reference count, variable-width pointers, a table of
  /// the most used pointers per height.
  kCompact = 1,
  /// XNOD + XLVL with transforms: subtrees equal up to one of the 48
  /// symmetries of the cube are stored once, pointers carry the symmetry,
  /// then pointer compression as kCompact.
  kSymmetric = 2,
  /// kCompact after cross-level merging (XNOD + XLVL + XCRL, format 1.2): a
  /// subtree equal to the top of a subtree of a greater height is stored
  /// once, and pointers to it reach the greater one through XCRL.
  kCompactCross = 3,
  /// kSymmetric after cross-level merging (the top of a subtree up to a
  /// symmetry), then the pointer compression.
  kSymmetricCross = 4,
};

/// Every encoding, in the order tools list them.
constexpr NodeEncoding kNodeEncodings[] = {NodeEncoding::kSvdag, NodeEncoding::kCompact,
                                           NodeEncoding::kSymmetric, NodeEncoding::kCompactCross,
                                           NodeEncoding::kSymmetricCross};

/// "svdag", "compact", "symmetric", "compact-cross", "symmetric-cross": the
/// names lsvdag-convert --encoding takes.
LSVDAG_API const char* encodingName(NodeEncoding encoding);
/// The encoding with `name`; false when there is none.
LSVDAG_API bool parseEncoding(const std::string& name, NodeEncoding* encoding);

/// One row of a node encoding's level table (in a file: of LVLS): where a
/// height's nodes sit in the encoding's words.
struct LevelInfo {
  int height = 0;
  uint32_t nodeCount = 0;
  uint64_t wordOffset = 0;  // in 32-bit words from the start of the node words
  uint64_t wordCount = 0;
};

/// A Dag's size in the svdag encoding.
struct SvdagEncodingSize {
  /// The level table, top-down: levels[0] is the root's height.
  std::vector<LevelInfo> levels;
  /// Words of the node section: the sum of the rows' word counts.
  uint64_t words = 0;
  uint64_t bytes() const { return 4 * words; }
};

/// The size of `dag`, as it is, in the svdag encoding: an interior node is a
/// header word plus one word per child, a leaf two words. For a canonical Dag
/// these are exactly the LVLS rows and the raw NODE length that writeFile()
/// writes (it writes a non-canonical Dag reduced: see reduce()). It may
/// exceed the 2^32 words a file can address (writeFile() refuses those).
/// An empty or malformed Dag (see checkStructure()) has no rows and no words.
LSVDAG_API SvdagEncodingSize svdagEncodingSize(const Dag& dag);

/// The paper tool's accounting (docs/architecture.md §Sizes): the bytes of
/// the words of the `.svdag` file that io::encodeSvdag() writes for a
/// canonical `dag`, without its 44-byte header. The tool stores one height
/// lower: a leaf is a header word and one pointer per non-empty 2³ block, and
/// each distinct non-empty block is a one-word node. 0 for an empty Dag; for a
/// malformed Dag, a number of no meaning (but no failure).
LSVDAG_API uint64_t paperToolBytes(const Dag& dag);

/// The bytes `dag` takes in `encoding`: its node section plus its level
/// table (plus XCRL for the cross variants), without writing a file (bytes_by_encoding in
/// lsvdag-info --json). The Dag is taken in canonical form (reduced when it is not), as a file
/// would hold it. Runs the encoding's passes (the symmetry search for
/// kSymmetric) on `threads` threads (0: all cores); the result does not
/// depend on the count. Fails with kInvalidArgument for an empty or
/// malformed Dag, kOutOfRange when the encoding cannot address it.
/// Part of lsvdag::lsvdag (not of lsvdag::reader).
LSVDAG_API Result<uint64_t> encodedBytes(const Dag& dag, NodeEncoding encoding, int threads = 0);

/// The symmetry pass alone, without pointer compression: the bytes of the
/// svdag layout (a header word per interior node, one word per pointer, two
/// per leaf, plus LVLS) of `dag` reduced up to the 48 symmetries of the cube,
/// each pointer word also carrying its transform (as the paper tool's
/// USSVDAG does with its reflections). An accounting figure, not an encoding
/// a file holds. Fails as encodedBytes(). Part of lsvdag::lsvdag.
LSVDAG_API Result<uint64_t> symmetryAloneBytes(const Dag& dag, int threads = 0);

/// The cross-level pass alone, without symmetry or pointer compression: the
/// bytes of the svdag layout (as symmetryAloneBytes() counts it) of `dag`
/// merged across heights exactly (the kCompactCross merge), each pointer a
/// word wherever its target is, as the paper tool's `-c` counts it. An
/// accounting figure, not an encoding a file holds. Fails as encodedBytes().
/// Part of lsvdag::lsvdag.
LSVDAG_API Result<uint64_t> crossLevelAloneBytes(const Dag& dag, int threads = 0);

/// Both accountings, as lsvdag-info and lsvdag-convert --stats-json print them.
struct DagSizes {
  uint64_t svdagWords = 0;  // svdagEncodingSize().words
  uint64_t paperBytes = 0;  // paperToolBytes()
  uint64_t svdagBytes() const { return svdagWords * 4; }
};
/// svdagEncodingSize() and paperToolBytes() of `dag`; zeros for an empty or
/// malformed Dag.
LSVDAG_API DagSizes dagSizes(const Dag& dag);

}  // namespace lsvdag
