// One-line structured logs: each line one JSON object on stderr with a timestamp, a level and
// an event name. Tokens never go into a log (callers pass paths without query strings).
#pragma once

#include <nlohmann/json.hpp>
#include <string_view>

namespace tp::server {

void log_event(std::string_view level, std::string_view event, nlohmann::json fields = {});

}  // namespace tp::server
