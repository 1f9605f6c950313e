// A JSON value and a checked parser of RFC 8259 JSON text (glTF's
// container, gltf_scan.cpp): a depth limit, a limit on the number of
// values, and errors that name the file and the byte.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "lsvdag/status.h"

namespace lsvdag::detail {

struct Json {
  enum class Kind : uint8_t { kNull, kBool, kNumber, kString, kArray, kObject };
  Kind kind = Kind::kNull;
  bool boolean = false;
  double number = 0;
  std::string text;
  std::vector<Json> items;                            // an array's
  std::vector<std::pair<std::string, Json>> members;  // an object's, in file order

  // The first member named `key`, or null.
  const Json* get(std::string_view key) const {
    for (const auto& m : members) {
      if (m.first == key) return &m.second;
    }
    return nullptr;
  }
};

/// Parses `size` bytes at `data` as one JSON value into `out`. `fileOffset`
/// is where the text starts in the file named `name`, for the messages.
Status parseJson(const char* data, size_t size, size_t fileOffset, const std::string& name,
                 Json* out);

}  // namespace lsvdag::detail
