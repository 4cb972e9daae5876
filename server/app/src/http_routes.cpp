// HTTP routes (protocol/README.md section 4): the server-wide ones (health, samples, session
// creation), limits and error answers here; the /sessions/{id} routes in session_routes.cpp.
#include "http_routes.h"

#include <algorithm>
#include <cctype>
#include <regex>

#include "connection_cap.h"
#include "health_routes.h"
#include "http_context.h"
#include "tensepose/protocol/version.h"

namespace tp::server {

using nlohmann::json;
using protocol::ErrorCode;

int http_status(ErrorCode code) {
  switch (code) {
    case ErrorCode::kParseError:
    case ErrorCode::kInvalidField:
    case ErrorCode::kProtocolVersion:
      return 400;
    case ErrorCode::kUnauthorized:
      return 401;
    case ErrorCode::kNotFound:
      return 404;
    case ErrorCode::kMethodNotAllowed:
      return 405;
    case ErrorCode::kTimeout:
      return 408;
    case ErrorCode::kConflict:
      return 409;
    case ErrorCode::kPayloadTooLarge:
      return 413;
    case ErrorCode::kUnsupportedFormat:
      return 415;
    case ErrorCode::kUnknownId:
    case ErrorCode::kInvalidArgument:
    case ErrorCode::kRayMiss:
    case ErrorCode::kLimitExceeded:
      return 422;
    case ErrorCode::kRateLimited:
      return 429;
    case ErrorCode::kTooManySessions:
    case ErrorCode::kStoreUnavailable:
    case ErrorCode::kServerBusy:
    case ErrorCode::kMemoryBudget:
    case ErrorCode::kSessionMoving:
      return 503;
    case ErrorCode::kInternal:
      return 500;
  }
  return 500;
}

namespace {

// Connections past --max-http-connections are answered 503 (connection_cap.h); gauges for them
// and for the heavy-work gate.
void limit_connections(httplib::Server& http, const ServerOptions& options, Metrics& metrics,
                       const std::shared_ptr<WorkGate>& gate) {
  auto connections = std::make_shared<std::atomic<std::size_t>>(0);
  auto shed = std::make_shared<std::atomic<std::size_t>>(0);
  auto overflow = std::make_shared<std::atomic<std::size_t>>(0);
  http.new_task_queue = [threads = static_cast<std::size_t>(options.http_threads),
                         cap = options.max_http_connections, connections, shed, overflow] {
    return new ConnectionCap(threads, cap, *connections, *shed, *overflow);
  };
  metrics.add_gauge("tensepose_http_connections", "HTTP connections queued or being served",
                    [connections] { return static_cast<double>(connections->load()); });
  metrics.add_gauge("tensepose_http_shed_connections",
                    "HTTP connections past --max-http-connections since start (answered 503)",
                    [shed] { return static_cast<double>(shed->load()); });
  metrics.add_gauge("tensepose_http_overflow_threads",
                    "HTTP connections served on threads beyond --http-threads now (slow clients)",
                    [overflow] { return static_cast<double>(overflow->load()); });
  metrics.add_gauge("tensepose_heavy_running", "HTTP requests doing heavy work now",
                    [gate] { return static_cast<double>(gate->running()); });
  metrics.add_gauge("tensepose_heavy_queue_depth", "HTTP requests waiting for a heavy-work slot",
                    [gate] { return static_cast<double>(gate->waiting()); });
  metrics.add_gauge("tensepose_heavy_refused", "HTTP requests refused with server_busy since start",
                    [gate] { return static_cast<double>(gate->refused()); });
}

// The error answers cpp-httplib produces itself (bad requests, timeouts, handler exceptions) in
// the wire error format, and the access log.
void add_error_handlers(httplib::Server& http, const std::shared_ptr<Routes>& routes,
                        Metrics& metrics) {
  // cpp-httplib calls this for every status >= 400, also ours: keep bodies we wrote.
  http.set_error_handler(
      httplib::Server::HandlerWithResponse([routes](const Request&, Response& res) {
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
        ErrorCode code = ErrorCode::kInternal;
        std::string message = "internal error";
        if (res.status == 404) code = ErrorCode::kNotFound, message = "not found";
        if (res.status == 413)
          code = ErrorCode::kPayloadTooLarge, message = "the request body is too large";
        if (res.status == 408) code = ErrorCode::kTimeout, message = "the request took too long";
        if (res.status == 400) code = ErrorCode::kParseError, message = "malformed HTTP request";
        if (res.status == 405) code = ErrorCode::kMethodNotAllowed, message = "method not allowed";
        const int status = res.status;
        routes->send_error(res, {code, message, ""});
        res.status = status;
        return httplib::Server::HandlerResponse::Handled;
      }));
  http.set_exception_handler([routes](const Request& req, Response& res, std::exception_ptr ep) {
    std::string what = "unknown";
    try {
      std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    log_event("error", "handler_exception", {{"path", req.path}, {"what", what}});
    routes->send_error(res, {ErrorCode::kInternal, "internal error", ""});
  });
  http.set_logger([&metrics](const Request& req, const Response& res) {
    metrics.count_http(res.status);
    log_event("info", "http",
              {{"method", req.method},
               {"path", req.path},
               {"status", res.status},
               {"bytes_in", req.body.size()},
               {"bytes_out", res.body.size()}});
  });
}

}  // namespace

void configure_http(httplib::Server& http, Service& service, Metrics& metrics,
                    const ServerOptions& options, ServerState& state) {
  auto routes = std::make_shared<Routes>(
      Routes{service, metrics, options,
             std::make_shared<WorkGate>(options.heavy_workers, options.heavy_queue,
                                        options.service.worker_nice),
             std::make_shared<CreationRate>(options.session_rate_per_minute)});
  limit_connections(http, options, metrics, routes->gate);
  http.set_tcp_nodelay(true);
  http.set_payload_max_length(options.max_body_bytes);
  http.set_read_timeout(options.read_timeout_s, 0);
  http.set_write_timeout(options.write_timeout_s, 0);
  http.set_keep_alive_timeout(5);
  http.set_keep_alive_max_count(1000);
  // Sessions, tokens and frames are private: no cache (browser or proxy) may keep a response.
  // Every response names the replica that gave it (a cluster's routing is visible).
  http.set_default_headers(
      {{"Cache-Control", "no-store"}, {"X-Tensepose-Replica", options.service.replica_id}});

  const Routes& r = *routes;
  add_health_routes(http, service, metrics, state);
  http.Get("/api/v1/samples", [&service](const Request&, Response& res) {
    Routes::send_json(res, service.samples());
  });
  BodyLimits bodies(http, options.max_body_bytes,
                    [routes](Response& res, int status, const char* message) {
                      ErrorCode code = ErrorCode::kPayloadTooLarge;
                      if (status == 400) code = ErrorCode::kParseError;
                      if (status == 405) code = ErrorCode::kMethodNotAllowed;
                      if (status == 415) code = ErrorCode::kUnsupportedFormat;
                      if (status == 503) code = ErrorCode::kServerBusy;
                      routes->send_error(res, {code, message, ""});
                      res.status = status;
                    });
  bodies.Post("/api/v1/sessions", [routes](const Request& req, Response& res) {
    int retry_after = 0;
    if (!routes->creations->take(req.remote_addr, CreationRate::Clock::now(), retry_after)) {
      res.set_header("Retry-After", std::to_string(retry_after));
      return routes->send_error(
          res, {ErrorCode::kRateLimited,
                "this client creates sessions faster than --session-rate per minute", ""});
    }
    routes->heavy(res, [&] { routes->create_session(req, res); });
  });

  add_session_routes(http, bodies, r);

  // Anything else under /api/: 405 for a known path with another method, else 404.
  auto fallback = [routes](const Request& req, Response& res) {
    static const std::regex kKnown(
        R"(/api/v1/(health|ready|metrics|samples|sessions(/[^/]+(/(mesh|pick|skeleton|weights|pose|export|rig|document|stream-ticket))?)?))");
    if (req.path.rfind("/api/", 0) != 0) {
      routes->send_error(res, {ErrorCode::kNotFound, "not found", ""});
    } else if (std::regex_match(req.path, kKnown)) {
      routes->send_error(res, {ErrorCode::kMethodNotAllowed, "method not allowed here", ""});
    } else {
      routes->send_error(res, {ErrorCode::kNotFound, "no such route", ""});
    }
  };
  http.Get(R"(/api/.*)", fallback);
  // Every method that carries a body goes through the bounded reader, on any path.
  bodies.Post(".*", fallback);
  bodies.Put(".*", fallback);
  bodies.Delete(".*", fallback);
  bodies.Patch(".*", fallback);

  if (!options.web_dir.empty() && !http.set_mount_point("/", options.web_dir)) {
    log_event("warn", "web_dir_missing", {{"dir", options.web_dir}});
  }

  add_error_handlers(http, routes, metrics);
}

}  // namespace tp::server
