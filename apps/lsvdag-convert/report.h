// What lsvdag-convert tells about a run: the summary on stdout and the
// statistics of --stats-json.
#pragma once

#include <string>

#include "cli.h"
#include "lsvdag/status.h"
#include "pipeline.h"

namespace lsvdag::convert {

/// The statistics as one JSON object: counts, sizes, timings and, after the
/// lossy pass, its statistics per height.
std::string statsJson(const Options& o, const Run& r);

/// Writes o.statsPath (atomically): counts, sizes, timings and, after the
/// lossy pass, its statistics per height. kIoError naming the file.
Status writeStatsJson(const Options& o, const Run& r);

/// With o.statsPath: writes it, and when that fails removes o.output too
/// (all outputs or none), the status saying so. OK without o.statsPath.
Status writeStatsJsonOrDropOutput(const Options& o, const Run& r);

/// The one-line summary (and a line on the lossy pass) on stdout.
void printSummary(const Options& o, const Run& r);

}  // namespace lsvdag::convert
