// Bearer tokens are kept only as their SHA-256 (in memory and in sessions.db): a copy of the
// database, or of the process's memory, does not open anyone's session. A token has 258 random
// bits (ids.h), so an unsalted fast hash is enough: there is no dictionary to try.
#pragma once

#include <string>
#include <string_view>

namespace tp::server {

// 64 lowercase hex characters.
std::string token_hash(std::string_view token);

}  // namespace tp::server
