// The SPIR-V of the shaders (lib/shaders/cast_*.comp), compiled by
// glslangValidator at build time and linked in.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lsvdag/encoding.h"

namespace lsvdag::detail::gpu {

struct Spirv {
  const uint32_t* data;
  size_t words;
};

/// The SPIR-V of `encoding`'s shader.
Spirv spirvOf(NodeEncoding encoding);

}  // namespace lsvdag::detail::gpu
