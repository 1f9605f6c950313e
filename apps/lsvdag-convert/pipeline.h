// lsvdag-convert's run: load the input, the lossy pass, coarsening to --lod,
// and the write of the output file.
#pragma once

#include <optional>
#include <vector>

#include "app_support.h"
#include "cli.h"
#include "lsvdag/dag.h"
#include "lsvdag/encoding.h"
#include "lsvdag/format.h"
#include "lsvdag/io/scene_io.h"
#include "lsvdag/lossy.h"

namespace lsvdag::convert {

/// What a conversion did, for the summary and --stats-json.
struct Run {
  /// The scene as written (after the lossy pass and --lod), summed up before
  /// the write, which takes the Dag over.
  struct Written {
    int levels = 0;
    uint64_t voxels = 0, nodes = 0;
    std::vector<uint32_t> nodesPerHeight;  // heights 0..levels
    DagSizes sizes;
  } written;
  Metadata meta;         // as written
  io::SceneStats input;  // reading and building the input
  std::optional<LossyStats> lossy;
  double loadSeconds = 0, lossySeconds = 0, writeSeconds = 0, totalSeconds = 0;
};

/// Converts o.input to o.output, drawing progress on `bar` and printing the
/// input's notes on stderr (unless quiet). On failure no file is left at
/// o.output; the status names the file.
/// On an option that does not fit the input (found after reading it, such
/// as --lod past its levels) `*usage` is set to the message and an error
/// returned: the caller exits as for a usage error.
Result<Run> run(Options& o, app::ProgressBar& bar, std::string* usage);

}  // namespace lsvdag::convert
