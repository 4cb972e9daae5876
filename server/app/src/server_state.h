// What the process knows about itself for GET /health (liveness: restart me if this fails) and
// GET /ready (readiness: send me traffic), protocol/README.md section 4. main() keeps it; the
// HTTP routes read it.
#pragma once

#include <atomic>
#include <functional>

namespace tp::server {

struct ServerState {
  std::atomic<bool> http_listening{false};  // the HTTP accept loop runs
  std::atomic<bool> draining{false};        // SIGTERM received: finishing, not taking new work
  std::function<bool()> ws_listening;       // the WebSocket accept loop runs
  std::function<bool()> ws_accepting;       // ... and its last accept succeeded
};

}  // namespace tp::server
