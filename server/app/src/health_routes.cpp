// Liveness, readiness and metrics routes (see health_routes.h).
#include "health_routes.h"

#include <httplib.h>

#include "tensepose/protocol/version.h"

namespace tp::server {

void add_health_routes(httplib::Server& http, Service& service, Metrics& metrics,
                       ServerState& state) {
  // Liveness fails only when a listener stopped for good (a restart is the cure); exhausted
  // descriptors or a failing store are readiness matters.
  http.Get("/api/v1/health", [&state, &service](const httplib::Request&, httplib::Response& res) {
    const bool ws = state.ws_listening ? state.ws_listening() : false;
    const bool alive = state.draining || ws;
    res.status = alive ? 200 : 503;
    nlohmann::json body = {{"status", alive ? "ok" : "failing"},
                           {"version", TENSEPOSE_VERSION},
                           {"protocol", protocol::kProtocolVersion},
                           {"restore_pending", service.restore_pending()}};
    if (!alive) body["checks"] = {{"ws_listening", ws}};
    res.set_content(body.dump(), "application/json");
  });
  http.Get("/api/v1/ready", [&state, &service](const httplib::Request&, httplib::Response& res) {
    const nlohmann::json checks = {
        {"store_writable", service.store_ready()},
        {"http_listening", state.http_listening.load()},
        {"ws_accepting", state.ws_accepting ? state.ws_accepting() : false},
        {"draining", state.draining.load()}};
    const bool ready = checks["store_writable"] && checks["http_listening"] &&
                       checks["ws_accepting"] && !checks["draining"];
    res.status = ready ? 200 : 503;
    res.set_content(
        nlohmann::json{{"status", ready ? "ready" : "not_ready"}, {"checks", checks}}.dump(),
        "application/json");
  });
  http.Get("/api/v1/metrics", [&metrics](const httplib::Request&, httplib::Response& res) {
    res.set_content(metrics.render(), "text/plain; version=0.0.4");
  });
}

}  // namespace tp::server
