// Core Status -> wire Error. Core codes map one to one (status.h) but for kCancelled; the
// caller adds the path when it knows which field the status is about.
#pragma once

#include <string>

#include "tensepose/core/status.h"
#include "tensepose/protocol/error.h"

namespace tp::bridge {

// kInvalidArgument and kCancelled -> invalid_argument, kNotFound -> unknown_id,
// kParseError -> parse_error, kUnsupported -> unsupported_format, kLimitExceeded ->
// limit_exceeded, kInternal -> internal.
protocol::ErrorCode to_error_code(StatusCode code);
protocol::Error to_error(const Status& status, std::string path = "");
// A failed placement of a joint by ray (picking.h): a ray that meets no face (kNotFound) is
// ray_miss, other failures map as to_error.
protocol::Error ray_error(const Status& status, std::string path = "");

}  // namespace tp::bridge
