#include "gpu/spirv.h"

#include <cstdint>

// glslangValidator --vn: one `const uint32_t name[]` per shader.
#include "cast_compact.h"
#include "cast_compact_cross.h"
#include "cast_svdag.h"
#include "cast_symmetric.h"
#include "cast_symmetric_cross.h"

namespace lsvdag::detail::gpu {

namespace {
template <size_t N>
Spirv of(const uint32_t (&words)[N]) {
  return Spirv{words, N};
}
}  // namespace

Spirv spirvOf(NodeEncoding encoding) {
  switch (encoding) {
    case NodeEncoding::kCompact:
      return of(lsvdag_spirv_compact);
    case NodeEncoding::kSymmetric:
      return of(lsvdag_spirv_symmetric);
    case NodeEncoding::kCompactCross:
      return of(lsvdag_spirv_compact_cross);
    case NodeEncoding::kSymmetricCross:
      return of(lsvdag_spirv_symmetric_cross);
    case NodeEncoding::kSvdag:
      break;
  }
  return of(lsvdag_spirv_svdag);
}

}  // namespace lsvdag::detail::gpu
