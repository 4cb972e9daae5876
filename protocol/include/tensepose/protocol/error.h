// Wire errors: a stable code, a human message and the JSON pointer of the bad field
// (protocol/README.md section 2), and Result<T>, the result of reading untrusted input.
//
// Only the transport maps codes to HTTP statuses; the codes themselves are transport-neutral
// so the same Error travels in an HTTP body and in a WebSocket "error" message.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "tensepose/common/result.h"

namespace tp::protocol {

enum class ErrorCode {
  kParseError,
  kInvalidField,
  kUnknownId,
  kInvalidArgument,
  kRayMiss,
  kUnsupportedFormat,
  kPayloadTooLarge,
  kLimitExceeded,
  kTooManySessions,
  kUnauthorized,
  kNotFound,
  kMethodNotAllowed,
  kConflict,
  kProtocolVersion,
  kTimeout,
  kStoreUnavailable,  // a durable write failed: the change is not (yet) saved
  kServerBusy,        // every heavy-work slot and its queue are taken: retry later
  kRateLimited,       // this client created sessions faster than allowed: retry later
  kMemoryBudget,      // the session would not fit in the server's memory budget
  kSessionMoving,     // another replica holds the session: it is being handed over, retry
  kInternal,
};

// "parse_error", "invalid_field", ... (the `code` member on the wire).
const char* to_string(ErrorCode code);
std::optional<ErrorCode> error_code_from_string(std::string_view name);

struct Error {
  ErrorCode code = ErrorCode::kInternal;
  std::string message;
  std::string path;  // JSON pointer into the request document, "?name" for a query parameter
};

// {"error":{"code":...,"message":...,"path":...}}
nlohmann::json to_json(const Error& error);
// Reads the body above (for clients and tests).
std::optional<Error> error_from_json(const nlohmann::json& body);

// Either a value read from untrusted input or the Error saying what is wrong with it (the
// template core's Result<T> shares, common/result.h).
template <typename T>
using Result = common::Result<T, Error>;

// Parses JSON text; non-UTF-8 or malformed text is kParseError with path "".
Result<nlohmann::json> parse_json(std::string_view text);

}  // namespace tp::protocol
