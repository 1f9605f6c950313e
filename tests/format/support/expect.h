// Assertion helpers for Status and Result values.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "lsvdag/status.h"

namespace lsvdag::test {

inline Status statusOf(const Status& s) { return s; }
template <typename T>
Status statusOf(const Result<T>& r) {
  return r.isOk() ? Status::ok() : r.status();
}

/// Passes iff `s` failed with `code` and its message contains `substring`.
inline ::testing::AssertionResult failsWith(const Status& s, StatusCode code,
                                            const std::string& substring) {
  if (s.isOk()) return ::testing::AssertionFailure() << "succeeded; expected a failure";
  if (s.code() != code) {
    return ::testing::AssertionFailure()
           << "code is '" << statusCodeName(s.code()) << "', expected '" << statusCodeName(code)
           << "': " << s.message();
  }
  if (s.message().find(substring) == std::string::npos) {
    return ::testing::AssertionFailure()
           << "message \"" << s.message() << "\" lacks \"" << substring << "\"";
  }
  return ::testing::AssertionSuccess();
}

template <typename T>
::testing::AssertionResult failsWith(const Result<T>& r, StatusCode code,
                                     const std::string& substring) {
  return failsWith(statusOf(r), code, substring);
}

}  // namespace lsvdag::test
