// Wire error codes and the error body (README section 2).
#include "tensepose/protocol/error.h"

#include <array>
#include <utility>

namespace tp::protocol {
namespace {

struct CodeName {
  ErrorCode code;
  const char* name;
};

constexpr std::array<CodeName, 21> kNames = {{
    {ErrorCode::kParseError, "parse_error"},
    {ErrorCode::kInvalidField, "invalid_field"},
    {ErrorCode::kUnknownId, "unknown_id"},
    {ErrorCode::kInvalidArgument, "invalid_argument"},
    {ErrorCode::kRayMiss, "ray_miss"},
    {ErrorCode::kUnsupportedFormat, "unsupported_format"},
    {ErrorCode::kPayloadTooLarge, "payload_too_large"},
    {ErrorCode::kLimitExceeded, "limit_exceeded"},
    {ErrorCode::kTooManySessions, "too_many_sessions"},
    {ErrorCode::kUnauthorized, "unauthorized"},
    {ErrorCode::kNotFound, "not_found"},
    {ErrorCode::kMethodNotAllowed, "method_not_allowed"},
    {ErrorCode::kConflict, "conflict"},
    {ErrorCode::kProtocolVersion, "protocol_version"},
    {ErrorCode::kTimeout, "timeout"},
    {ErrorCode::kStoreUnavailable, "store_unavailable"},
    {ErrorCode::kServerBusy, "server_busy"},
    {ErrorCode::kRateLimited, "rate_limited"},
    {ErrorCode::kMemoryBudget, "memory_budget"},
    {ErrorCode::kSessionMoving, "session_moving"},
    {ErrorCode::kInternal, "internal"},
}};

}  // namespace

const char* to_string(ErrorCode code) {
  for (const auto& entry : kNames) {
    if (entry.code == code) return entry.name;
  }
  return "internal";
}

std::optional<ErrorCode> error_code_from_string(std::string_view name) {
  for (const auto& entry : kNames) {
    if (name == entry.name) return entry.code;
  }
  return std::nullopt;
}

nlohmann::json to_json(const Error& error) {
  return {{"error",
           {{"code", to_string(error.code)}, {"message", error.message}, {"path", error.path}}}};
}

std::optional<Error> error_from_json(const nlohmann::json& body) {
  if (!body.is_object() || !body.contains("error") || !body["error"].is_object())
    return std::nullopt;
  const auto& e = body["error"];
  if (!e.contains("code") || !e["code"].is_string()) return std::nullopt;
  auto code = error_code_from_string(e["code"].get<std::string>());
  if (!code) return std::nullopt;
  Error out{*code, e.value("message", std::string()), e.value("path", std::string())};
  return out;
}

Result<nlohmann::json> parse_json(std::string_view text) {
  try {
    return nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& e) {
    return Error{ErrorCode::kParseError, "malformed JSON at byte " + std::to_string(e.byte), ""};
  } catch (const nlohmann::json::exception&) {
    // out_of_range.406: a number too large for a double (1e999) is not finite.
    return Error{ErrorCode::kParseError, "a number in the JSON is out of range", ""};
  }
}

}  // namespace tp::protocol
