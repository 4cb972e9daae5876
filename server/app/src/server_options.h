// Command-line flags of tensepose-server, with their defaults (shown by --help).
#pragma once

#include <optional>
#include <string>

#include "service.h"

namespace tp::server {

struct ServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;
  int ws_port = 0;  // 0: port + 1
  std::string web_dir;
  std::string public_stream_url;  // e.g. wss://example.org/tp; empty: from the Host header
  std::string allowed_origins;    // WebSocket Origin allow-list (origin_check.h)
  std::size_t max_body_bytes = 64u << 20;
  std::size_t max_ws_message_bytes = 1u << 20;
  std::size_t max_ws_connections = 1024;
  int http_threads = 8;
  int heavy_workers = 2;  // work_gate.h; clamped below http_threads with heavy_queue
  int heavy_queue = 4;
  std::size_t max_http_connections = 512;
  int session_rate_per_minute = 120;  // per client address (creation_rate.h)
  int ws_threads = 1;
  int read_timeout_s = 10;
  int write_timeout_s = 10;
  int stats_interval_ms = 1000;
  int drain_grace_s = 0;     // after SIGTERM: /ready 503 while still serving, for balancers
  int drain_timeout_s = 25;  // after SIGTERM: exit(1) if the drain takes longer
  std::string log_file;      // empty: stderr
  ServiceOptions service;
};

// Parses argv. On --help, or on a bad flag, returns nullopt after printing help or the error
// to `message` (exit code 0 for --help, 2 otherwise, in `exit_code`).
std::optional<ServerOptions> parse_server_options(int argc, char** argv, std::string& message,
                                                  int& exit_code);

}  // namespace tp::server
