// The sizes of lsvdag/encoding.h that the format module computes.
#include "lsvdag/encoding.h"

#include <string>

#include "dag/canonical.h"
#include "format/compact/cross_level.h"
#include "format/compact/encoder.h"
#include "format/compact/symmetry.h"
#include "format/layout.h"
#include "format/svdag/layout.h"

namespace lsvdag {

SvdagEncodingSize svdagEncodingSize(const Dag& dag) {
  SvdagEncodingSize s;
  if (dag.empty() || !checkStructure(dag).isOk()) return s;
  s.levels = detail::svdag::levelTable(dag);
  for (const LevelInfo& row : s.levels) s.words += row.wordCount;
  return s;
}

DagSizes dagSizes(const Dag& dag) {
  DagSizes s;
  s.svdagWords = svdagEncodingSize(dag).words;  // 0 only when empty or malformed
  if (s.svdagWords != 0) s.paperBytes = paperToolBytes(dag);
  return s;
}

const char* encodingName(NodeEncoding encoding) {
  switch (encoding) {
    case NodeEncoding::kSvdag:
      return "svdag";
    case NodeEncoding::kCompact:
      return "compact";
    case NodeEncoding::kSymmetric:
      return "symmetric";
    case NodeEncoding::kCompactCross:
      return "compact-cross";
    case NodeEncoding::kSymmetricCross:
      return "symmetric-cross";
  }
  return "unknown";
}

bool parseEncoding(const std::string& name, NodeEncoding* encoding) {
  for (const NodeEncoding e : kNodeEncodings) {
    if (name == encodingName(e)) {
      *encoding = e;
      return true;
    }
  }
  return false;
}

namespace {

// A sizing function's input: checked, in canonical form (kept in `storage`
// when it is not).
Result<const Dag*> sizable(const Dag& input, const char* what, Dag& storage) {
  if (input.empty()) return invalidArgument(std::string(what) + ": the Dag is empty");
  if (Status st = checkStructure(input); !st.isOk()) {
    return invalidArgument(std::string(what) + ": malformed Dag: " + st.message());
  }
  return &detail::canonicalForm(input, storage);
}

// Bytes of a level table (LVLS or XLVL) of `levels` levels.
uint64_t levelTableBytes(int levels) {
  return detail::kLevelsHeadSize + detail::kLevelRowSize * static_cast<uint64_t>(levels - 1);
}

// Bytes of the svdag layout of `d` (a RefDag, or a Dag merged across levels),
// each reference a word wherever it goes, plus the level table: the
// accounting of the passes alone.
template <class D>
uint64_t svdagLayoutBytes(const D& d) {
  uint64_t words = 2 * uint64_t{d.nodeCount(kLeafHeight)};
  for (int h = kLeafHeight + 1; h <= d.levels; ++h) {
    words += d.nodeCount(h) + d.level(h).children.size();
  }
  return 4 * words + levelTableBytes(d.levels);
}

}  // namespace

Result<uint64_t> symmetryAloneBytes(const Dag& input, int threads) {
  Dag reduced;
  LSVDAG_ASSIGN_OR_RETURN(const Dag* dag, sizable(input, "symmetryAloneBytes", reduced));
  return svdagLayoutBytes(detail::compact::reduceSymmetric(*dag, threads));
}

Result<uint64_t> crossLevelAloneBytes(const Dag& input, int threads) {
  Dag reduced;
  LSVDAG_ASSIGN_OR_RETURN(const Dag* dag, sizable(input, "crossLevelAloneBytes", reduced));
  Dag merged = dag == &reduced ? std::move(reduced) : *dag;
  std::vector<std::vector<detail::compact::Ref>> cross;
  detail::compact::mergeAcrossLevels(merged, cross, threads, /*everyMatch=*/true);
  return svdagLayoutBytes(merged);
}

Result<uint64_t> encodedBytes(const Dag& input, NodeEncoding encoding, int threads) {
  Dag reduced;
  LSVDAG_ASSIGN_OR_RETURN(const Dag* dag, sizable(input, "encodedBytes", reduced));
  const uint64_t table = levelTableBytes(dag->levels);
  if (encoding == NodeEncoding::kSvdag) return svdagEncodingSize(*dag).bytes() + table;
  if (std::string(encodingName(encoding)) == "unknown") {
    return invalidArgument("encodedBytes: unknown encoding " +
                           std::to_string(static_cast<int>(encoding)));
  }
  LSVDAG_ASSIGN_OR_RETURN(detail::compact::EncodedNodes nodes,
                          detail::compact::encodeNodes(*dag, encoding, threads));
  return nodes.bytes.size() + table + nodes.cross.size();
}

}  // namespace lsvdag
