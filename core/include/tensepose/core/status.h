// Status and Result<T>: how core reports failures caused by user input.
//
// Result<T> is core's name for "a value or the reason there is none": common::Result<T, Status>,
// the template protocol's Result<T> instantiates with its wire Error.
//
// Core never throws across its public API for bad input (malformed files, unknown joint ids,
// degenerate skeletons): it returns a Status with a machine-readable code and a human message.
// Exceptions are reserved for programming errors (violated preconditions in internal code).
// The codes map onto the wire error codes in protocol/ (server/bridge does the mapping; the wire
// has no code for kCancelled, which goes out as invalid_argument).
#pragma once

#include <string>
#include <utility>

#include "tensepose/common/result.h"

namespace tp {

enum class StatusCode {
  kOk,
  kInvalidArgument,  // a value is out of range, not finite, or inconsistent
  kNotFound,         // an unknown id or a missing file
  kParseError,       // a file or document could not be parsed
  kUnsupported,      // a format or configuration we do not handle
  kLimitExceeded,    // a configured bound (faces, joints, ...) is exceeded
  kCancelled,        // the caller asked the computation to stop (WeightOptions::cancel)
  kInternal,         // a bug: should never reach a user
};

const char* to_string(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status ok() { return {}; }
  bool is_ok() const { return code_ == StatusCode::kOk; }
  explicit operator bool() const { return is_ok(); }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  std::string to_string() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status invalid_argument(std::string m) {
  return {StatusCode::kInvalidArgument, std::move(m)};
}
inline Status not_found(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
inline Status parse_error(std::string m) { return {StatusCode::kParseError, std::move(m)}; }
inline Status unsupported(std::string m) { return {StatusCode::kUnsupported, std::move(m)}; }
inline Status limit_exceeded(std::string m) { return {StatusCode::kLimitExceeded, std::move(m)}; }
inline Status cancelled(std::string m) { return {StatusCode::kCancelled, std::move(m)}; }

// Either a value or a non-ok Status (common/result.h: the one value-or-error template, which
// protocol's Result<T> shares with its own error type).
template <typename T>
using Result = common::Result<T, Status>;

}  // namespace tp
