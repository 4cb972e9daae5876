// What every HTTP handler shares (http_routes.cpp, session_routes.cpp): the service, the error
// answer (wire code -> HTTP status, counted in the metrics), JSON bodies, bearer-token
// authentication of /sessions/{id} routes, the stream URL, and the heavy-work gate
// (work_gate.h) that bounds uploads, skeletons, weights, poses and exports.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "body_limits.h"
#include "creation_rate.h"
#include "log.h"
#include "metrics.h"
#include "server_options.h"
#include "service.h"
#include "tensepose/bridge/load_report_json.h"
#include "tensepose/bridge/skeleton_convert.h"
#include "tensepose/core/rig.h"
#include "tensepose/protocol/error.h"
#include "tensepose/protocol/messages.h"
#include "work_gate.h"

// After Eigen (through service.h): httplib.h brings <resolv.h>, whose `_res` macro breaks Eigen.
#include <httplib.h>

namespace tp::server {

using Request = httplib::Request;
using Response = httplib::Response;
using SessionPtr = std::shared_ptr<Session>;

// The path of one session; its id is match 1.
inline const std::string kSession = R"(/api/v1/sessions/([^/]+))";

int http_status(protocol::ErrorCode code);

struct Routes {
  Service& service;
  Metrics& metrics;
  const ServerOptions& options;
  std::shared_ptr<WorkGate> gate;
  std::shared_ptr<CreationRate> creations;

  void send_error(Response& res, const protocol::Error& error) const {
    metrics.count_error(error.code);
    res.status = http_status(error.code);
    if (error.code == protocol::ErrorCode::kServerBusy ||
        error.code == protocol::ErrorCode::kSessionMoving) {
      res.set_header("Retry-After", "1");
    }
    res.set_content(protocol::to_json(error).dump(), "application/json");
  }

  static void send_json(Response& res, const nlohmann::json& body, int status = 200) {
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
      send_error(res, {protocol::ErrorCode::kUnauthorized,
                       "an Authorization: Bearer token is required", ""});
      return nullptr;
    }
    auto session = service.lookup(req.matches[1].str(), token);
    if (!session) {
      send_error(res, session.error());
      return nullptr;
    }
    return session.value();
  }

  std::optional<nlohmann::json> body_json(const Request& req, Response& res) const {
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
    protocol::Result<std::shared_ptr<Session>> created =
        protocol::Error{protocol::ErrorCode::kInternal, "", ""};
    std::string token;
    const std::string type = req.get_header_value("Content-Type");
    if (req.has_param("format")) {
      auto format = mesh_format_from_name(req.get_param_value("format"));
      if (!format.is_ok()) {
        return send_error(
            res, {protocol::ErrorCode::kUnsupportedFormat, format.error().message(), "?format"});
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
          res, {protocol::ErrorCode::kUnsupportedFormat,
                "give ?format=obj|off|ply|stl|drc|glb|gltf or a mesh Content-Type", "?format"});
    }
    if (!created) return send_error(res, created.error());
    const Session& s = *created.value();
    nlohmann::json summary = protocol::to_json(s.summary());
    nlohmann::json body = {{"id", s.id()},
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
  static std::optional<nlohmann::json> skin_skeleton(const std::string& body) {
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
      return send_error(res,
                        {protocol::ErrorCode::kInternal, "the frame was not computed in time", ""});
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
      return send_error(res, {protocol::ErrorCode::kUnsupportedFormat,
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

  // Runs `work` in a heavy-work slot on a background thread (work_gate.h), or answers 503
  // server_busy at once.
  template <typename F>
  void heavy(Response& res, F&& work) const {
    if (!gate->run(work)) {
      send_error(res, {protocol::ErrorCode::kServerBusy,
                       "every heavy-work slot and its queue are taken: retry later", ""});
    }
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

// The routes under /sessions/{id} (protocol/README.md section 4), all authenticated.
void add_session_routes(httplib::Server& http, BodyLimits& bodies, const Routes& r);

}  // namespace tp::server
