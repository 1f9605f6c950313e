// lsvdag-render's output: 8-bit RGB rows as a PNG file, written atomically.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lsvdag/status.h"

namespace lsvdag::render {

/// Writes the PNG through the library's atomic replacement (a temporary file
/// next to `path`, renamed into place): on failure nothing is left behind and
/// an existing `path` is kept. No time or text chunks, so the bytes depend on
/// the pixels only.
Status writePng(const std::string& path, const std::vector<uint8_t>& rgb, int width, int height);

}  // namespace lsvdag::render
