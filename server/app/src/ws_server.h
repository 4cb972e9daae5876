// WebSocket transport (protocol/README.md section 5) on its own port: cpp-httplib 0.11 has no
// WebSocket. The Beast types stay inside ws_listener.cpp and ws_session.cpp.
#pragma once

#include <atomic>
#include <cstddef>
#include <memory>

#include "metrics.h"
#include "server_options.h"
#include "service.h"

namespace tp::server {

class WsServer {
 public:
  WsServer(Service& service, Metrics& metrics, const ServerOptions& options);
  ~WsServer();
  WsServer(const WsServer&) = delete;
  WsServer& operator=(const WsServer&) = delete;

  // Binds host:ws_port and starts the I/O threads; throws std::runtime_error when it cannot bind.
  void start();
  // Stops accepting, closes connections, joins the threads. Idempotent.
  void stop();
  std::size_t connections() const;
  // The accept loop runs (from start() to stop()).
  bool listening() const;
  // Listening and the last accept succeeded (false while descriptors are exhausted).
  bool accepting() const;
  // Connections closed at once because --max-ws-connections were open.
  std::size_t refused_connections() const;
  // The bound port (useful with ws_port 0: any free port).
  unsigned short port() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tp::server
