// Small helpers shared by the OpenVDB import and export.
#pragma once

#include <cstdint>
#include <exception>
#include <limits>
#include <string>
#include <system_error>

namespace lsvdag::detail {

/// An exception's text, bounded (OpenVDB may quote whole garbage strings),
/// control bytes replaced by '?'.
inline std::string shortWhat(const std::exception& e) {
  std::string w = e.what();
  if (w.size() > 200) w = w.substr(0, 200) + "...";
  for (char& c : w) {
    if (static_cast<unsigned char>(c) < 0x20) c = '?';
  }
  return w;
}

/// Whether `e` says that a thread could not be started: TBB (under OpenVDB
/// and NanoVDB) throws "pthread_create has failed: Resource temporarily
/// unavailable" when a worker's stack cannot be mapped, which under an
/// address-space limit is memory running out, as std::thread's
/// std::system_error is.
inline bool isThreadStartFailure(const std::exception& e) {
  if (const auto* s = dynamic_cast<const std::system_error*>(&e)) {
    return s->code() == std::errc::resource_unavailable_try_again;
  }
  return std::string(e.what()).find("pthread_create") != std::string::npos;
}

inline bool fitsInt32(int64_t v) {
  return v >= std::numeric_limits<int32_t>::min() && v <= std::numeric_limits<int32_t>::max();
}

}  // namespace lsvdag::detail
