// The routes under /api/v1/sessions/{id} (protocol/README.md section 4): the session itself,
// its skeleton, weights, painted regions and pose, and its exports and document.
#include "http_context.h"
#include "tensepose/protocol/messages.h"

namespace tp::server {
namespace {

using nlohmann::json;
using protocol::ErrorCode;

void add_session_itself(httplib::Server& http, BodyLimits& bodies, const Routes& r) {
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
  // The skin basis frames are predicted with (protocol/README.md section 6.2); its version is
  // the ETag, so a client that already has it gets 304 Not Modified.
  http.Get(kSession + "/skin", r.session_route([](const Routes& self, const SessionPtr& s,
                                                  const Request& req, Response& res) {
    auto skin = s->skin();
    if (!skin) {
      return self.send_error(res, {ErrorCode::kConflict, "the session has no weights yet", ""});
    }
    const std::string etag = "\"" + std::to_string(skin->basis.version) + "\"";
    res.set_header("ETag", etag);
    if (req.get_header_value("If-None-Match") == etag) {
      res.status = 304;
      return;
    }
    res.set_content(reinterpret_cast<const char*>(skin->bytes.data()), skin->bytes.size(),
                    "application/octet-stream");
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
}

void add_posing_routes(httplib::Server& http, BodyLimits& bodies, const Routes& r) {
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
  // The region brush: paint, erase or replace painted regions, then the weights job as above.
  bodies.Put(kSession + "/regions", r.heavy_route([](const Routes& self, const SessionPtr& s,
                                                     const Request& req, Response& res) {
    auto body = self.body_json(req, res);
    if (!body) return;
    auto request = protocol::regions_request_from_json(*body);
    if (!request) return self.send_error(res, request.error());
    auto result = s->paint_regions(request.value());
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
}

void add_export_routes(httplib::Server& http, BodyLimits& bodies, const Routes& r) {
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
}

}  // namespace

void add_session_routes(httplib::Server& http, BodyLimits& bodies, const Routes& r) {
  add_session_itself(http, bodies, r);
  add_posing_routes(http, bodies, r);
  add_export_routes(http, bodies, r);
}

}  // namespace tp::server
