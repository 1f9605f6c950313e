// What lsvdag-info prints about a scene, as text or as JSON (info_report.cpp).
#pragma once

#include <string>

#include "lsvdag/encoding.h"
#include "lsvdag/format.h"
#include "lsvdag/io/scene_io.h"

namespace lsvdag::info {

/// The JSON object `lsvdag-info --json` prints for a .lsvdag file.
std::string toJson(const std::string& path, const FileContents& file, const DagSizes& sizes);
/// The text `lsvdag-info` prints for it, on stdout.
void printText(const std::string& path, const FileContents& file, const DagSizes& sizes);
/// The JSON object for a scene built in memory from a mesh, .vdb or .svdag file.
std::string builtJson(const std::string& path, const io::Scene& scene, const DagSizes& sizes);
/// The text for it, on stdout.
void printBuilt(const std::string& path, const io::Scene& scene, const DagSizes& sizes);

}  // namespace lsvdag::info
