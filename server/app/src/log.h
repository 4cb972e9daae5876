// One-line structured logs: each line one JSON object on stderr (or --log-file) with a
// timestamp, a level and an event name. Tokens never go into a log (callers pass paths without
// query strings). Lines are queued and written by a background thread: log_event never waits
// for the output; when the queue is full the line is dropped and counted (log_dropped_lines).
#pragma once

#include <chrono>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string_view>

namespace tp::server {

void log_event(std::string_view level, std::string_view event, nlohmann::json fields = {});

// Logs go to `path` (appending) instead of stderr; empty: stderr. Throws when it cannot open.
void set_log_file(const std::string& path);
// Opens the log file again (after logrotate moved it: SIGHUP). No-op on stderr.
void reopen_log();
// Waits until every queued line is written, at most `within`; false when time ran out.
bool flush_log(std::chrono::milliseconds within);
// Lines dropped because the queue was full, since start.
std::size_t log_dropped_lines();

}  // namespace tp::server
