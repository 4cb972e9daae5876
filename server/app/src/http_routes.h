// HTTP transport: the /api/v1 routes of protocol/README.md section 4 on a cpp-httplib server,
// the static UI, and the mapping of wire error codes to HTTP statuses (only here).
#pragma once

#include "metrics.h"
#include "server_options.h"
#include "server_state.h"
#include "service.h"
#include "tensepose/protocol/error.h"

namespace httplib {
class Server;
}

namespace tp::server {

int http_status(protocol::ErrorCode code);

// Sets the routes, error handlers, limits (pool, body size, timeouts, TCP_NODELAY) and logger.
void configure_http(httplib::Server& http, Service& service, Metrics& metrics,
                    const ServerOptions& options, ServerState& state);

}  // namespace tp::server
