// Session ids and tokens: unguessable (128 and 258 bits from getrandom(2)), and a
// constant-time comparison so that a response time never tells how much of a token was right.
#pragma once

#include <string>
#include <string_view>

namespace tp::server {

std::string new_session_id();  // 32 lowercase hex characters
std::string new_token();       // 43 base64url characters
bool is_session_id(std::string_view text);
bool constant_time_equal(std::string_view a, std::string_view b);

}  // namespace tp::server
