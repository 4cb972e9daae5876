// Session ids and tokens: unguessable (128 and 258 bits from getrandom(2)), and a
// constant-time comparison so that a response time never tells how much of a token was right.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace tp::server {

// 32 lowercase hex characters; the first one is `prefix` when given (--id-prefix: the routing
// key of a cluster, protocol/README.md).
std::string new_session_id(std::optional<char> prefix = std::nullopt);
std::string new_token();  // 43 base64url characters
bool is_session_id(std::string_view text);
bool constant_time_equal(std::string_view a, std::string_view b);

}  // namespace tp::server
