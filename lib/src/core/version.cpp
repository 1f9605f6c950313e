#include "lsvdag/version.h"

namespace lsvdag {

const char* libraryVersion() { return LSVDAG_VERSION_STRING; }

}  // namespace lsvdag
