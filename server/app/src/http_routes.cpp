// HTTP routes (protocol/README.md section 4).
#include "http_routes.h"

#include <httplib.h>

#include <algorithm>
#include <cctype>

#include "body_limits.h"
#include "connection_cap.h"
#include "creation_rate.h"
#include "health_routes.h"
#include "log.h"
#include "tensepose/bridge/load_report_json.h"
#include "tensepose/bridge/skeleton_convert.h"
#include "tensepose/core/rig.h"
#include "tensepose/protocol/messages.h"
#include "tensepose/protocol/version.h"
#include "work_gate.h"

namespace tp::server {
namespace {

using nlohmann::json;
using protocol::Error;
using protocol::ErrorCode;
using Request = httplib::Request;
using Response = httplib::Response;

const std::string kSession = R"(/api/v1/sessions/([^/]+))";

struct Routes {
  Service& service;
  Metrics& metrics;
  const ServerOptions& options;
  std::shared_ptr<WorkGate> gate;
  std::shared_ptr<CreationRate> creations;

  void send_error(Response& res, const Error& error) const {
    metrics.count_error(error.code);
    res.status = http_status(error.code);
    if (error.code == ErrorCode::kServerBusy) res.set_header("Retry-After", "1");
    res.set_content(protocol::to_json(error).dump(), "application/json");
  }

  static void send_json(Response& res, const json& body, int status = 200) {
    res.status = status;
    res.set_content(body.dump(), "application/json");
  }

  // The token of an "Authorization: Bearer TOKEN" header, empty without one.
  static std::string bearer_token(const Request& req) {
    const std::string header = req.get_header_value("Authorization");
    static const std::string kBearer = "Bearer ";
    if (header.size() <= kBearer.size() || header.compare(0, kBearer.size(), kBearer) != 0) {
      return "";
    }
    return header.substr(kBearer.size());
  }

  // The session of /sessions/{id}..., or nullptr after answering 401/404.
  std::shared_ptr<Session> authenticate(const Request& req, Response& res) const {
    const std::string token = bearer_token(req);
    if (token.empty()) {
      send_error(res, {ErrorCode::kUnauthorized, "an Authorization: Bearer token is required", ""});
      return nullptr;
    }
    auto session = service.lookup(req.matches[1].str(), token);
    if (!session) {
      send_error(res, session.error());
      return nullptr;
    }
    return session.value();
  }

  std::optional<json> body_json(const Request& req, Response& res) const {
    auto parsed = protocol::parse_json(req.body);
    if (!parsed) {
      send_error(res, parsed.error());
      return std::nullopt;
    }
    return std::move(parsed.value());
  }

  // The session's stream URL with `query` (token=... or ticket=...).
  std::string stream_url(const Request& req, const Session& session,
                         const std::string& query) const {
    const std::string tail =
        std::string(protocol::kApiBase) + "/sessions/" + session.id() + "/stream?" + query;
    if (!options.public_stream_url.empty()) {
      std::string base = options.public_stream_url;
      while (!base.empty() && base.back() == '/') base.pop_back();
      return base + tail;
    }
    std::string host = req.get_header_value("Host");
    if (!host.empty() && host[0] == '[') {
      host = host.substr(0, host.find(']') + 1);
    } else {
      host = host.substr(0, host.find(':'));
    }
    if (host.empty()) host = options.host;
    return "ws://" + host + ":" + std::to_string(options.ws_port) + tail;
  }

  static std::optional<MeshFormat> format_of_content_type(std::string type) {
    type = type.substr(0, type.find(';'));
    std::transform(type.begin(), type.end(), type.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    static const std::pair<const char*, MeshFormat> kTypes[] = {
        {"model/obj", MeshFormat::kObj},           {"model/x-off", MeshFormat::kOff},
        {"model/ply", MeshFormat::kPly},           {"application/x-ply", MeshFormat::kPly},
        {"model/stl", MeshFormat::kStl},           {"application/sla", MeshFormat::kStl},
        {"application/x-draco", MeshFormat::kDrc}, {"model/gltf-binary", MeshFormat::kGlb},
        {"model/gltf+json", MeshFormat::kGltf}};
    for (const auto& [name, format] : kTypes) {
      if (type == name) return format;
    }
    return std::nullopt;
  }

  void create_session(const Request& req, Response& res) const {
    Expected<std::shared_ptr<Session>> created = Error{ErrorCode::kInternal, "", ""};
    std::string token;
    const std::string type = req.get_header_value("Content-Type");
    if (req.has_param("format")) {
      auto format = mesh_format_from_name(req.get_param_value("format"));
      if (!format.is_ok()) {
        return send_error(res,
                          {ErrorCode::kUnsupportedFormat, format.status().message(), "?format"});
      }
      created = service.create_from_bytes(
          {reinterpret_cast<const std::uint8_t*>(req.body.data()), req.body.size()}, format.value(),
          &token);
    } else if (type.rfind("application/json", 0) == 0) {
      auto body = body_json(req, res);
      if (!body) return;
      auto sample = protocol::sample_request_from_json(*body);
      if (!sample) return send_error(res, sample.error());
      created = service.create_from_sample(sample.value(), &token);
    } else if (auto format = format_of_content_type(type)) {
      created = service.create_from_bytes(
          {reinterpret_cast<const std::uint8_t*>(req.body.data()), req.body.size()}, *format,
          &token);
    } else {
      return send_error(
          res, {ErrorCode::kUnsupportedFormat,
                "give ?format=obj|off|ply|stl|drc|glb|gltf or a mesh Content-Type", "?format"});
    }
    if (!created) return send_error(res, created.error());
    const Session& s = *created.value();
    json summary = protocol::to_json(s.summary());
    json body = {{"id", s.id()},
                 {"token", token},
                 {"vertices", summary["vertices"]},
                 {"faces", summary["faces"]},
                 {"bbox", summary["bbox"]},
                 {"stream", stream_url(req, s, "token=" + token)},
                 {"skeleton", summary["skeleton"]},
                 {"weights", summary["weights"]},
                 {"load_report", bridge::to_json(s.load_report())}};
    if (auto skin = skin_skeleton(req.body)) body["skin_skeleton"] = std::move(*skin);
    send_json(res, body, 201);
  }

  // The skeleton document of an uploaded skinned GLB (its first skin, tensepose/core/rig.h),
  // offered for PUT /skeleton; nothing for other uploads.
  static std::optional<json> skin_skeleton(const std::string& body) {
    if (body.rfind("glTF", 0) != 0) return std::nullopt;
    const auto skeleton =
        read_rig_skeleton({reinterpret_cast<const std::uint8_t*>(body.data()), body.size()});
    if (!skeleton.is_ok()) return std::nullopt;
    return protocol::to_json(bridge::to_doc(skeleton.value(), 1.0, 1.5));
  }

  void put_pose(Session& session, const Request& req, Response& res) const {
    auto body = body_json(req, res);
    if (!body) return;
    auto doc = protocol::pose_from_json(*body);
    if (!doc) return send_error(res, doc.error());
    auto ticket = session.apply_edit(doc.value(), std::nullopt);
    if (!ticket) return send_error(res, ticket.error());
    FramePtr frame = session.wait_for_frame(ticket.value(), std::chrono::seconds(30));
    if (!frame)
      return send_error(res, {ErrorCode::kInternal, "the frame was not computed in time", ""});
    if (req.get_header_value("Accept").find("application/octet-stream") != std::string::npos) {
      res.set_content(reinterpret_cast<const char*>(frame->bytes.data()), frame->bytes.size(),
                      "application/octet-stream");
      return;
    }
    send_json(res, {{"edit_seq", ticket->edit_seq},
                    {"frame", frame->number},
                    {"joints", protocol::to_json(frame->joints)}});
  }

  void export_mesh(Session& session, const Request& req, Response& res) const {
    const std::string name = req.has_param("format") ? req.get_param_value("format") : "obj";
    auto format = mesh_format_from_name(name);
    if (!format.is_ok() || format.value() == MeshFormat::kGltf) {
      return send_error(res, {ErrorCode::kUnsupportedFormat,
                              "export formats: obj, off, ply, stl, drc, glb", "?format"});
    }
    auto bytes = session.export_mesh(format.value());
    if (!bytes) return send_error(res, bytes.error());
    static const std::pair<MeshFormat, const char*> kTypes[] = {
        {MeshFormat::kObj, "model/obj"},           {MeshFormat::kOff, "model/x-off"},
        {MeshFormat::kPly, "model/ply"},           {MeshFormat::kStl, "model/stl"},
        {MeshFormat::kDrc, "application/x-draco"}, {MeshFormat::kGlb, "model/gltf-binary"}};
    const char* type = "application/octet-stream";
    for (const auto& [f, t] : kTypes) {
      if (f == format.value()) type = t;
    }
    res.set_header("Content-Disposition", "attachment; filename=\"tensepose-" +
                                              session.id().substr(0, 8) + "." +
                                              mesh_format_name(format.value()) + "\"");
    res.set_content(reinterpret_cast<const char*>(bytes->data()), bytes->size(), type);
  }

  void export_rig(Session& session, Response& res) const {
    auto bytes = session.export_rig();
    if (!bytes) return send_error(res, bytes.error());
    res.set_header("Content-Disposition",
                   "attachment; filename=\"tensepose-" + session.id().substr(0, 8) + "-rig.glb\"");
    res.set_content(reinterpret_cast<const char*>(bytes->data()), bytes->size(),
                    "model/gltf-binary");
  }

  // Runs `work` in a heavy-work slot (work_gate.h), or answers 503 server_busy at once.
  template <typename F>
  void heavy(Response& res, F&& work) const {
    auto slot = gate->enter();
    if (!slot) {
      return send_error(res, {ErrorCode::kServerBusy,
                              "every heavy-work slot and its queue are taken: retry later", ""});
    }
    work();
  }

  // Registers `handler` for an authenticated session route.
  template <typename F>
  httplib::Server::Handler session_route(F handler) const {
    return [this, handler](const Request& req, Response& res) {
      if (auto session = authenticate(req, res)) handler(*this, session, req, res);
    };
  }

  // An authenticated session route whose handler does heavy work.
  template <typename F>
  httplib::Server::Handler heavy_route(F handler) const {
    return [this, handler](const Request& req, Response& res) {
      if (auto session = authenticate(req, res)) {
        heavy(res, [&] { handler(*this, session, req, res); });
      }
    };
  }
};

using SessionPtr = std::shared_ptr<Session>;

}  // namespace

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
      return 503;
    case ErrorCode::kInternal:
      return 500;
  }
  return 500;
}

void configure_http(httplib::Server& http, Service& service, Metrics& metrics,
                    const ServerOptions& options, ServerState& state) {
  auto routes = std::make_shared<Routes>(
      Routes{service, metrics, options,
             std::make_shared<WorkGate>(options.heavy_workers, options.heavy_queue),
             std::make_shared<CreationRate>(options.session_rate_per_minute)});
  auto connections = std::make_shared<std::atomic<std::size_t>>(0);
  auto shed = std::make_shared<std::atomic<std::size_t>>(0);
  http.new_task_queue = [threads = static_cast<std::size_t>(options.http_threads),
                         cap = options.max_http_connections, connections,
                         shed] { return new ConnectionCap(threads, cap, *connections, *shed); };
  metrics.add_gauge("tensepose_http_connections", "HTTP connections queued or being served",
                    [connections] { return static_cast<double>(connections->load()); });
  metrics.add_gauge("tensepose_http_shed_connections",
                    "HTTP connections past --max-http-connections since start (answered 503)",
                    [shed] { return static_cast<double>(shed->load()); });
  metrics.add_gauge("tensepose_heavy_running", "HTTP requests doing heavy work now",
                    [gate = routes->gate] { return static_cast<double>(gate->running()); });
  metrics.add_gauge("tensepose_heavy_queue_depth", "HTTP requests waiting for a heavy-work slot",
                    [gate = routes->gate] { return static_cast<double>(gate->waiting()); });
  metrics.add_gauge("tensepose_heavy_refused", "HTTP requests refused with server_busy since start",
                    [gate = routes->gate] { return static_cast<double>(gate->refused()); });
  http.set_tcp_nodelay(true);
  http.set_payload_max_length(options.max_body_bytes);
  http.set_read_timeout(options.read_timeout_s, 0);
  http.set_write_timeout(options.write_timeout_s, 0);
  http.set_keep_alive_timeout(5);
  http.set_keep_alive_max_count(1000);
  // Sessions, tokens and frames are private: no cache (browser or proxy) may keep a response.
  http.set_default_headers({{"Cache-Control", "no-store"}});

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

  // With the stream URL as POST /sessions gives it, for this server's --ws-port now: a page
  // that resumes a session after a server restart takes it from here.
  http.Get(kSession, r.session_route([](const Routes& self, const SessionPtr& s, const Request& req,
                                        Response& res) {
    json body = protocol::to_json(s->summary());
    body["stream"] = self.stream_url(req, *s, "token=" + Routes::bearer_token(req));
    Routes::send_json(res, body);
  }));
  bodies.Delete(kSession, r.session_route([](const Routes& self, const SessionPtr& s,
                                             const Request&, Response& res) {
    if (auto error = self.service.remove(s)) return self.send_error(res, *error);
    res.status = 204;
  }));
  http.Get(kSession + "/mesh",
           r.session_route([](const Routes&, const SessionPtr& s, const Request&, Response& res) {
             auto bytes = s->mesh_draco();
             res.set_content(reinterpret_cast<const char*>(bytes->data()), bytes->size(),
                             "application/x-draco");
           }));
  bodies.Post(kSession + "/pick", r.session_route([](const Routes& self, const SessionPtr& s,
                                                     const Request& req, Response& res) {
    auto body = self.body_json(req, res);
    if (!body) return;
    auto ray = protocol::pick_request_from_json(*body);
    if (!ray) return self.send_error(res, ray.error());
    auto picked = s->pick(ray.value());
    if (!picked) return self.send_error(res, picked.error());
    Routes::send_json(res, protocol::to_json(picked.value()));
  }));
  bodies.Post(kSession + "/stream-ticket",
              r.session_route([](const Routes& self, const SessionPtr& s, const Request& req,
                                 Response& res) {
                const std::string ticket = self.service.issue_stream_ticket(*s);
                Routes::send_json(res,
                                  {{"ticket", ticket},
                                   {"stream", self.stream_url(req, *s, "ticket=" + ticket)},
                                   {"expires_in_s", self.service.stream_ticket_lifetime().count()}},
                                  201);
              }));
  http.Get(kSession + "/skeleton", r.session_route([](const Routes& self, const SessionPtr& s,
                                                      const Request&, Response& res) {
    auto doc = s->skeleton_doc();
    if (!doc)
      return self.send_error(res, {ErrorCode::kConflict, "the session has no skeleton", ""});
    Routes::send_json(res, protocol::to_json(*doc));
  }));
  bodies.Put(kSession + "/skeleton", r.heavy_route([](const Routes& self, const SessionPtr& s,
                                                      const Request& req, Response& res) {
    auto body = self.body_json(req, res);
    if (!body) return;
    auto doc = protocol::skeleton_from_json(*body);
    if (!doc) return self.send_error(res, doc.error());
    auto result = s->set_skeleton(doc.value());
    if (!result) return self.send_error(res, result.error());
    if (auto error = self.service.persist(*s)) return self.send_error(res, *error);
    Routes::send_json(res, protocol::to_json(result.value()));
  }));
  bodies.Post(kSession + "/weights", r.heavy_route([](const Routes& self, const SessionPtr& s,
                                                      const Request& req, Response& res) {
    protocol::WeightsRequest request;
    if (!req.body.empty()) {
      auto body = self.body_json(req, res);
      if (!body) return;
      auto parsed = protocol::weights_request_from_json(*body);
      if (!parsed) return self.send_error(res, parsed.error());
      request = std::move(parsed.value());
    }
    auto result = s->compute_weights(request);
    if (!result) return self.send_error(res, result.error());
    if (auto error = self.service.persist(*s)) return self.send_error(res, *error);
    Routes::send_json(res, protocol::to_json(result.value()));
  }));
  http.Get(kSession + "/weights", r.session_route([](const Routes& self, const SessionPtr& s,
                                                     const Request& req, Response& res) {
    if (req.has_param("joint")) {
      auto result = s->joint_weights(req.get_param_value("joint"));
      if (!result) return self.send_error(res, result.error());
      return Routes::send_json(res, protocol::to_json(result.value()));
    }
    auto result = s->weights();
    if (!result) return self.send_error(res, result.error());
    Routes::send_json(res, protocol::to_json(result.value()));
  }));
  http.Get(kSession + "/pose",
           r.session_route([](const Routes&, const SessionPtr& s, const Request&, Response& res) {
             Routes::send_json(res, protocol::to_json(s->pose()));
           }));
  bodies.Put(kSession + "/pose",
             r.heavy_route([](const Routes& self, const SessionPtr& s, const Request& req,
                              Response& res) { self.put_pose(*s, req, res); }));
  http.Get(kSession + "/export",
           r.heavy_route([](const Routes& self, const SessionPtr& s, const Request& req,
                            Response& res) { self.export_mesh(*s, req, res); }));
  http.Get(kSession + "/rig",
           r.heavy_route([](const Routes& self, const SessionPtr& s, const Request&,
                            Response& res) { self.export_rig(*s, res); }));
  http.Get(kSession + "/document",
           r.session_route([](const Routes&, const SessionPtr& s, const Request&, Response& res) {
             Routes::send_json(res, protocol::to_json(s->document()));
           }));
  bodies.Put(kSession + "/document", r.heavy_route([](const Routes& self, const SessionPtr& s,
                                                      const Request& req, Response& res) {
    auto body = self.body_json(req, res);
    if (!body) return;
    auto doc = protocol::session_from_json(*body);
    if (!doc) return self.send_error(res, doc.error());
    auto replaced = self.service.replace_with_document(s, doc.value());
    if (!replaced) return self.send_error(res, replaced.error());
    Routes::send_json(res, protocol::to_json(replaced.value()->summary()));
  }));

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

}  // namespace tp::server
