// WebSocket connection: upgrade with authentication, messages in, queued writes out.
#include "ws_session.h"

#include <boost/asio/post.hpp>

#include "log.h"
#include "origin_check.h"
#include "tensepose/protocol/messages.h"
#include "tensepose/protocol/version.h"

namespace tp::server {
namespace {

namespace http = beast::http;
namespace websocket = beast::websocket;
using protocol::Error;
using protocol::ErrorCode;

constexpr std::size_t kMaxQueuedTexts = 256;

// "/api/v1/sessions/{id}/stream?token=T" -> {id, token}; empty id when the path does not match.
struct Target {
  std::string id;
  std::optional<std::string> token, ticket;
};

Target parse_target(std::string_view target) {
  const std::string_view prefix = "/api/v1/sessions/";
  const std::string_view suffix = "/stream";
  std::string_view path = target.substr(0, target.find('?'));
  std::string_view query = path.size() < target.size() ? target.substr(path.size() + 1) : "";
  if (path.substr(0, prefix.size()) != prefix || path.size() <= prefix.size() + suffix.size() ||
      path.substr(path.size() - suffix.size()) != suffix) {
    return {};
  }
  Target out;
  out.id = path.substr(prefix.size(), path.size() - prefix.size() - suffix.size());
  while (!query.empty()) {
    std::string_view pair = query.substr(0, query.find('&'));
    query = pair.size() < query.size() ? query.substr(pair.size() + 1) : "";
    if (pair.substr(0, 6) == "token=") out.token = std::string(pair.substr(6));
    if (pair.substr(0, 7) == "ticket=") out.ticket = std::string(pair.substr(7));
  }
  return out;
}

}  // namespace

WsConnection::WsConnection(tcp::socket socket, WsContext& context)
    : context_(context), ws_(std::move(socket)), stats_timer_(ws_.get_executor()) {}

WsConnection::~WsConnection() = default;

void WsConnection::start() {
  beast::error_code ignored;
  beast::get_lowest_layer(ws_).socket().set_option(tcp::no_delay(true), ignored);
  beast::get_lowest_layer(ws_).expires_after(std::chrono::seconds(context_.options.read_timeout_s));
  request_.body().reserve(0);
  http::async_read(
      beast::get_lowest_layer(ws_), buffer_, request_,
      [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_request(ec); });
}

void WsConnection::shutdown() {
  net::post(ws_.get_executor(), [self = shared_from_this()] {
    self->close(websocket::close_code::going_away, "server shutdown");
  });
}

void WsConnection::on_request(beast::error_code ec) {
  if (ec) return;  // no request: nothing to answer
  auto [id, token, ticket] =
      parse_target(std::string_view(request_.target().data(), request_.target().size()));
  if (id.empty())
    return reject(http::status::not_found, {ErrorCode::kNotFound, "no such route", ""});
  if (!websocket::is_upgrade(request_)) {
    return reject(http::status::bad_request,
                  {ErrorCode::kInvalidField, "expected a WebSocket upgrade", ""});
  }
  const auto origin = request_[http::field::origin];
  const auto host = request_[http::field::host];
  if (!origin_allowed(std::string_view(origin.data(), origin.size()),
                      ui_origin(std::string_view(host.data(), host.size()), context_.options.port,
                                context_.options.public_stream_url),
                      context_.options.allowed_origins)) {
    return reject(http::status::forbidden,
                  {ErrorCode::kUnauthorized, "this page's Origin may not open a stream", "Origin"});
  }
  if (!token && !ticket) {
    return reject(http::status::unauthorized,
                  {ErrorCode::kUnauthorized, "a ?ticket= or ?token= is required", "?ticket"});
  }
  if (ticket) {
    session_ = context_.service.redeem_stream_ticket(id, *ticket);
    if (!session_)
      return reject(http::status::not_found, {ErrorCode::kNotFound, "no such session", ""});
  } else {
    auto found = context_.service.lookup(id, *token);
    if (!found) {
      const ErrorCode code = found.error().code;
      const bool retry = code == ErrorCode::kSessionMoving ||
                         code == ErrorCode::kStoreUnavailable ||
                         code == ErrorCode::kTooManySessions || code == ErrorCode::kMemoryBudget;
      return reject(retry ? http::status::service_unavailable : http::status::not_found,
                    retry ? found.error() : Error{ErrorCode::kNotFound, "no such session", ""});
    }
    session_ = found.value();
  }
  ws_.set_option(websocket::stream_base::decorator(
      [replica = context_.options.service.replica_id](websocket::response_type& response) {
        response.set("X-Tensepose-Replica", replica);
      }));
  beast::get_lowest_layer(ws_).expires_never();
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws_.read_message_max(context_.options.max_ws_message_bytes);
  ws_.async_accept(request_,
                   [self = shared_from_this()](beast::error_code e) { self->on_accept(e); });
}

void WsConnection::reject(http::status status, const Error& error) {
  context_.metrics.count_error(error.code);
  auto response = std::make_shared<http::response<http::string_body>>(status, request_.version());
  response->set(http::field::content_type, "application/json");
  response->set(http::field::cache_control, "no-store");
  response->set("X-Tensepose-Replica", context_.options.service.replica_id);
  if (error.code == ErrorCode::kSessionMoving) response->set(http::field::retry_after, "1");
  response->keep_alive(false);
  response->body() = protocol::to_json(error).dump();
  response->prepare_payload();
  log_event("info", "ws_rejected",
            {{"status", static_cast<int>(status)}, {"code", protocol::to_string(error.code)}});
  http::async_write(beast::get_lowest_layer(ws_), *response,
                    [self = shared_from_this(), response](beast::error_code, std::size_t) {
                      beast::error_code ignored;
                      beast::get_lowest_layer(self->ws_).socket().shutdown(
                          tcp::socket::shutdown_send, ignored);
                    });
}

void WsConnection::on_accept(beast::error_code ec) {
  if (ec) return;
  accepted_ = true;
  ++context_.connections;
  log_event("info", "ws_open", {{"session", session_->id()}});
  read();
  schedule_stats();
}

void WsConnection::read() {
  ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
    self->on_read(ec);
  });
}

void WsConnection::on_read(beast::error_code ec) {
  if (ec) return finish();  // closed, too big (Beast answers 1009), or reset
  session_->touch();
  if (!ws_.got_text()) {
    buffer_.consume(buffer_.size());
    send_error({ErrorCode::kInvalidField, "binary messages are not accepted; send JSON text", ""},
               std::nullopt);
    return read();
  }
  std::string text = beast::buffers_to_string(buffer_.data());
  buffer_.consume(buffer_.size());
  handle_text(text);
  if (!closing_) read();
}

void WsConnection::handle_text(const std::string& text) {
  auto json = protocol::parse_json(text);
  if (!json) return send_error(json.error(), std::nullopt);
  const auto seq = protocol::message_seq(json.value());
  auto message = protocol::client_message_from_json(json.value());
  if (!message) return send_error(message.error(), seq);
  if (auto* hello = std::get_if<protocol::HelloMessage>(&message.value())) {
    if (hello->protocol != protocol::kProtocolVersion) {
      send_error({ErrorCode::kProtocolVersion,
                  "this server speaks protocol " + std::to_string(protocol::kProtocolVersion),
                  "/protocol"},
                 std::nullopt);
      return close(websocket::close_code::protocol_error, "protocol version");
    }
    if (hello_)
      return send_error({ErrorCode::kConflict, "hello was sent already", "/type"}, std::nullopt);
    hello_ = true;
    enqueue_text(
        std::make_shared<const std::string>(protocol::to_json(session_->welcome()).dump()));
    session_->add_listener(weak_from_this());
    if (FramePtr frame = session_->latest_frame()) on_frame(frame);
    return;
  }
  auto& pose = std::get<protocol::PoseMessage>(message.value());
  if (!hello_) return send_error({ErrorCode::kConflict, "send hello first", "/type"}, seq);
  auto edit = session_->apply_edit(pose.pose, pose.seq);
  if (!edit) {
    Error e = edit.error();
    if (e.path.empty() || e.path[0] == '/') e.path = "/pose" + e.path;
    send_error(e, seq);
  }
}

void WsConnection::send_error(const Error& error, std::optional<std::uint32_t> seq) {
  context_.metrics.count_error(error.code);
  enqueue_text(std::make_shared<const std::string>(protocol::error_message(error, seq).dump()));
}

void WsConnection::on_frame(FramePtr frame) {
  net::post(ws_.get_executor(), [self = shared_from_this(), frame = std::move(frame)]() mutable {
    if (self->pending_frame_) {
      ++self->dropped_;
      self->context_.metrics.add(Metrics::Counter::kFramesDropped);
    }
    self->pending_frame_ = std::move(frame);
    self->write_next();
  });
}

void WsConnection::on_text(std::shared_ptr<const std::string> message) {
  net::post(ws_.get_executor(),
            [self = shared_from_this(), message = std::move(message)]() mutable {
              if (self->hello_) self->enqueue_text(std::move(message));
            });
}

void WsConnection::on_session_closed(const char* reason, bool going_away) {
  net::post(
      ws_.get_executor(), [self = shared_from_this(), reason = std::string(reason), going_away] {
        self->close(going_away ? websocket::close_code::going_away : websocket::close_code::normal,
                    reason);
      });
}

void WsConnection::enqueue_text(std::shared_ptr<const std::string> text) {
  if (texts_.size() >= kMaxQueuedTexts) texts_.pop_front();  // a reader this slow loses old news
  texts_.push_back(std::move(text));
  write_next();
}

void WsConnection::write_next() {
  if (writing_ || closing_ || !accepted_) return;
  auto done = [self = shared_from_this()](beast::error_code ec, std::size_t) {
    self->on_written(ec);
  };
  if (texts_.empty() && pending_frame_) {
    frame_in_flight_ = std::move(pending_frame_);
    pending_frame_.reset();
    ws_.binary(true);
    writing_ = true;
    ws_.async_write(net::buffer(frame_in_flight_->bytes), done);
    return;
  }
  if (texts_.empty()) return;
  text_in_flight_ = std::move(texts_.front());
  texts_.pop_front();
  ws_.text(true);
  writing_ = true;
  ws_.async_write(net::buffer(*text_in_flight_), done);
}

void WsConnection::on_written(beast::error_code ec) {
  writing_ = false;
  if (ec) return finish();
  if (text_in_flight_) {
    text_in_flight_.reset();
  } else if (frame_in_flight_) {
    frame_in_flight_.reset();
    ++sent_;
  }
  write_next();
}

void WsConnection::close(websocket::close_code code, const std::string& reason) {
  if (closing_ || finished_) return;
  closing_ = true;
  if (!accepted_) {
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().close(ignored);
    return finish();
  }
  // Let a write in progress finish; Beast allows one close alongside one write.
  ws_.async_close(websocket::close_reason(code, reason),
                  [self = shared_from_this()](beast::error_code) { self->finish(); });
}

void WsConnection::schedule_stats() {
  stats_timer_.expires_after(std::chrono::milliseconds(context_.options.stats_interval_ms));
  stats_timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
    if (ec || self->finished_ || self->closing_) return;
    if (self->hello_) {
      SessionStats now = self->session_->stats();
      const SessionStats& was = self->last_stats_;
      const double frames = static_cast<double>(now.frames - was.frames);
      auto mean = [&](double a, double b) { return frames > 0 ? (a - b) / frames : 0.0; };
      protocol::StatsMessage m;
      m.frames = now.frames;
      m.sent = self->sent_;
      m.dropped = self->dropped_;
      m.edits = now.edits;
      m.coalesced = now.coalesced;
      m.solve_ms = mean(now.solve_ms, was.solve_ms);
      m.blend_ms = mean(now.blend_ms, was.blend_ms);
      m.encode_ms = mean(now.encode_ms, was.encode_ms);
      m.edit_to_frame_ms = mean(now.edit_to_frame_ms, was.edit_to_frame_ms);
      self->last_stats_ = now;
      self->enqueue_text(std::make_shared<const std::string>(protocol::to_json(m).dump()));
    }
    self->schedule_stats();
  });
}

void WsConnection::finish() {
  if (finished_) return;
  finished_ = true;
  closing_ = true;
  stats_timer_.cancel();
  if (session_) session_->remove_listener(this);
  if (accepted_) {
    --context_.connections;
    log_event("info", "ws_close",
              {{"session", session_->id()}, {"sent", sent_}, {"dropped", dropped_}});
  }
}

}  // namespace tp::server
