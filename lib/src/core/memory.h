// The machine's memory, for the defaults of memory limits.
#pragma once

#include <unistd.h>

#include <cstdint>

namespace lsvdag::detail {

/// Half of the physical memory, the default of every memory limit; 0 (no
/// limit) when the system does not say.
inline uint64_t halfPhysicalMemory() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return 0;
  return static_cast<uint64_t>(pages) * static_cast<uint64_t>(page) / 2;
}

}  // namespace lsvdag::detail
