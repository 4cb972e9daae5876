// One WebSocket connection (Beast): authenticates the upgrade request, reads hello and pose
// messages, and writes with its own queue: text messages in order, at most one pending binary
// frame (a newer frame replaces an unsent one: latest frame wins; a frame carries its own joint
// states, protocol/README.md section 6). All state lives on the connection's strand;
// SessionListener calls from worker threads only post to it. Memory per client: one frame plus a
// bounded text queue.
#pragma once

#include <atomic>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <deque>
#include <memory>
#include <string>

#include "metrics.h"
#include "server_options.h"
#include "service.h"
#include "session.h"

namespace tp::server {

namespace beast = boost::beast;
namespace net = boost::asio;
using tcp = net::ip::tcp;

struct WsContext {
  Service& service;
  Metrics& metrics;
  const ServerOptions& options;
  std::atomic<std::size_t>& connections;
};

class WsConnection : public SessionListener, public std::enable_shared_from_this<WsConnection> {
 public:
  WsConnection(tcp::socket socket, WsContext& context);
  ~WsConnection() override;

  void start();
  // From any thread: closes the connection (server shutdown).
  void shutdown();

  void on_frame(FramePtr frame) override;
  void on_text(std::shared_ptr<const std::string> message) override;
  void on_session_closed(const char* reason, bool going_away) override;

 private:
  void on_request(beast::error_code ec);
  void reject(beast::http::status status, const protocol::Error& error);
  void on_accept(beast::error_code ec);
  void read();
  void on_read(beast::error_code ec);
  void handle_text(const std::string& text);
  void send_error(const protocol::Error& error, std::optional<std::uint32_t> seq);
  void enqueue_text(std::shared_ptr<const std::string> text);
  void write_next();
  void on_written(beast::error_code ec);
  void close(beast::websocket::close_code code, const std::string& reason);
  void schedule_stats();
  void finish();

  WsContext& context_;
  beast::websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  beast::http::request<beast::http::string_body> request_;
  net::steady_timer stats_timer_;
  std::shared_ptr<Session> session_;
  bool accepted_ = false;
  bool hello_ = false;
  bool closing_ = false;
  bool finished_ = false;

  // Write queue (strand only).
  std::deque<std::shared_ptr<const std::string>> texts_;
  FramePtr pending_frame_;
  std::shared_ptr<const std::string> text_in_flight_;
  FramePtr frame_in_flight_;  // the binary frame being written
  bool writing_ = false;

  std::uint64_t sent_ = 0, dropped_ = 0;
  SessionStats last_stats_;
};

}  // namespace tp::server
