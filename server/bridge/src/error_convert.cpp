// Core Status -> wire Error.
#include "tensepose/bridge/error_convert.h"

#include <utility>

namespace tp::bridge {

protocol::ErrorCode to_error_code(StatusCode code) {
  using protocol::ErrorCode;
  switch (code) {
    case StatusCode::kOk:
    case StatusCode::kInternal:
      return ErrorCode::kInternal;
    case StatusCode::kInvalidArgument:
    case StatusCode::kCancelled:
      return ErrorCode::kInvalidArgument;
    case StatusCode::kNotFound:
      return ErrorCode::kUnknownId;
    case StatusCode::kParseError:
      return ErrorCode::kParseError;
    case StatusCode::kUnsupported:
      return ErrorCode::kUnsupportedFormat;
    case StatusCode::kLimitExceeded:
      return ErrorCode::kLimitExceeded;
  }
  return ErrorCode::kInternal;
}

protocol::Error to_error(const Status& status, std::string path) {
  return protocol::Error{to_error_code(status.code()), status.message(), std::move(path)};
}

protocol::Error ray_error(const Status& status, std::string path) {
  protocol::Error error = to_error(status, std::move(path));
  if (status.code() == StatusCode::kNotFound) error.code = protocol::ErrorCode::kRayMiss;
  return error;
}

}  // namespace tp::bridge
