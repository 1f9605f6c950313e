// The library's version (the file format has its own: see format.h).
#pragma once

namespace lsvdag {

/// "major.minor.patch" of the liblsvdag build in use.
const char* libraryVersion();

}  // namespace lsvdag
