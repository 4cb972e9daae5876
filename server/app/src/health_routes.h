// GET /health, /ready and /metrics: answered without touching a session or a worker, so they
// answer while every worker is busy (they still need a free HTTP thread).
#pragma once

#include "metrics.h"
#include "server_state.h"
#include "service.h"

namespace httplib {
class Server;
}

namespace tp::server {

void add_health_routes(httplib::Server& http, Service& service, Metrics& metrics,
                       ServerState& state);

}  // namespace tp::server
