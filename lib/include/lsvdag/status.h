// Error values for liblsvdag: every fallible function returns a Status or a
// Result<T>. The library never throws for expected failures and never prints.
#pragma once

#include <cassert>
#include <optional>
#include <string>
#include <utility>

#include "lsvdag/api.h"

namespace lsvdag {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,    // a parameter or option is out of range
  kInvalidInput,       // input data is malformed (bad mesh, bad voxel source)
  kCorruptFile,        // a file failed a structural or checksum check
  kUnsupportedFormat,  // wrong magic, unknown major version, unknown required section
  kIoError,            // open/read/write/rename failed
  kOutOfRange,         // a size exceeds what the format or the library supports
  kCancelled,          // the progress callback asked to stop
  kInternal,           // a broken invariant: a bug in liblsvdag
};

/// Short stable name of a code, e.g. "corrupt file".
LSVDAG_API const char* statusCodeName(StatusCode code);

/// The outcome of an operation: ok, or a code with a human-readable message
/// that names the file, the place and the reason.
class [[nodiscard]] LSVDAG_API Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status ok() { return Status(); }
  bool isOk() const { return code_ == StatusCode::kOk; }
  explicit operator bool() const { return isOk(); }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  /// "corrupt file: ..." style text for display.
  std::string toString() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status invalidArgument(std::string m) {
  return {StatusCode::kInvalidArgument, std::move(m)};
}
inline Status invalidInput(std::string m) { return {StatusCode::kInvalidInput, std::move(m)}; }
inline Status corruptFile(std::string m) { return {StatusCode::kCorruptFile, std::move(m)}; }
inline Status unsupportedFormat(std::string m) {
  return {StatusCode::kUnsupportedFormat, std::move(m)};
}
inline Status ioError(std::string m) { return {StatusCode::kIoError, std::move(m)}; }
inline Status outOfRange(std::string m) { return {StatusCode::kOutOfRange, std::move(m)}; }
/// An allocation failed while doing `what`: kOutOfRange, saying so.
inline Status outOfMemory(const std::string& what) {
  return {StatusCode::kOutOfRange, "out of memory while " + what};
}
inline Status cancelled(std::string m) { return {StatusCode::kCancelled, std::move(m)}; }
inline Status internalError(std::string m) { return {StatusCode::kInternal, std::move(m)}; }

/// A value or the Status that explains why there is none.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}         // NOLINT: implicit by design
  Result(Status status) : status_(std::move(status)) {  // NOLINT: implicit by design
    assert(!status_.isOk() && "a Result built from a Status must carry an error");
    if (status_.isOk()) status_ = internalError("Result constructed from an ok Status");
  }

  bool isOk() const { return value_.has_value(); }
  explicit operator bool() const { return isOk(); }
  const Status& status() const { return status_; }

  T& value() & {
    assert(isOk());
    return *value_;
  }
  const T& value() const& {
    assert(isOk());
    return *value_;
  }
  T&& value() && {
    assert(isOk());
    return std::move(*value_);
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  Status status_;
  std::optional<T> value_;
};

}  // namespace lsvdag

/// Returns the Status of `expr` from the enclosing function if it is an error.
#define LSVDAG_RETURN_IF_ERROR(expr)                   \
  do {                                                 \
    ::lsvdag::Status lsvdag_status_ = (expr);          \
    if (!lsvdag_status_.isOk()) return lsvdag_status_; \
  } while (false)

#define LSVDAG_CONCAT_INNER_(a, b) a##b
#define LSVDAG_CONCAT_(a, b) LSVDAG_CONCAT_INNER_(a, b)
/// `LSVDAG_ASSIGN_OR_RETURN(auto x, makeX());`
#define LSVDAG_ASSIGN_OR_RETURN(lhs, expr) \
  LSVDAG_ASSIGN_OR_RETURN_IMPL_(LSVDAG_CONCAT_(lsvdag_result_, __LINE__), lhs, expr)
#define LSVDAG_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                                  \
  if (!tmp.isOk()) return tmp.status();               \
  lhs = std::move(tmp).value()
