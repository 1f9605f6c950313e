// writeFile(): encode, write to a temporary file next to the target, rename.
#include <string>
#include <vector>

#include "core/file_io.h"
#include "lsvdag/format.h"

namespace lsvdag {

Status writeFile(const std::string& path, const Dag& dag, const Metadata& metadata,
                 const WriteOptions& options) {
  LSVDAG_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, encodeFile(dag, metadata, options));
  return detail::replaceFileAtomically(path, [&](int fd, const std::string&) {
    return detail::writeAllBytes(fd, bytes.data(), bytes.size(), path);
  });
}

}  // namespace lsvdag
