// Blocking Beast WebSocket client with timeouts (async operations run for a bounded time).
#include "ws_client.h"

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

namespace tp::test {

namespace beast = boost::beast;
namespace net = boost::asio;
using tcp = net::ip::tcp;

struct WsClient::Impl {
  net::io_context io;
  beast::websocket::stream<tcp::socket> ws{io};
  beast::flat_buffer buffer;
};

WsClient::WsClient() : impl_(std::make_unique<Impl>()) {}
WsClient::~WsClient() {
  beast::error_code ignored;
  impl_->ws.next_layer().close(ignored);
}

int WsClient::connect(int port, const std::string& target) {
  tcp::resolver resolver(impl_->io);
  net::connect(impl_->ws.next_layer(), resolver.resolve("127.0.0.1", std::to_string(port)));
  beast::websocket::response_type response;
  beast::error_code ec;
  impl_->ws.handshake(response, "127.0.0.1:" + std::to_string(port), target, ec);
  if (ec) {
    // Beast 1.74 does not hand over a declined upgrade's response: ask again over plain HTTP.
    tcp::socket probe(impl_->io);
    net::connect(probe, resolver.resolve("127.0.0.1", std::to_string(port)));
    beast::http::request<beast::http::empty_body> request(beast::http::verb::get, target, 11);
    request.set(beast::http::field::host, "127.0.0.1");
    request.set(beast::http::field::connection, "Upgrade");
    request.set(beast::http::field::upgrade, "websocket");
    request.set(beast::http::field::sec_websocket_version, "13");
    request.set(beast::http::field::sec_websocket_key, "dGhlIHNhbXBsZSBub25jZQ==");
    beast::http::write(probe, request);
    beast::flat_buffer buffer;
    beast::http::response<beast::http::string_body> refusal;
    beast::http::read(probe, buffer, refusal);
    refusal_body_ = refusal.body();
    return static_cast<int>(refusal.result_int());
  }
  impl_->ws.read_message_max(64u << 20);
  return 101;
}

void WsClient::send_text(const std::string& text) {
  impl_->ws.text(true);
  impl_->ws.write(net::buffer(text));
}

void WsClient::send_binary(const std::string& bytes) {
  impl_->ws.binary(true);
  impl_->ws.write(net::buffer(bytes));
}

std::optional<WsMessage> WsClient::read(std::chrono::milliseconds timeout) {
  if (closed_) return std::nullopt;
  beast::error_code result = net::error::would_block;
  impl_->ws.async_read(impl_->buffer, [&](beast::error_code ec, std::size_t) { result = ec; });
  impl_->io.restart();
  impl_->io.run_for(timeout);
  if (result == net::error::would_block) {
    // Timed out: cancel and let the handler run.
    impl_->ws.next_layer().cancel();
    impl_->io.restart();
    impl_->io.run();
    closed_ = true;  // a cancelled read leaves the stream unusable
    return std::nullopt;
  }
  if (result) {
    closed_ = true;
    close_code_ = impl_->ws.reason().code;
    return std::nullopt;
  }
  WsMessage m;
  m.binary = impl_->ws.got_binary();
  m.data = beast::buffers_to_string(impl_->buffer.data());
  impl_->buffer.consume(impl_->buffer.size());
  return m;
}

}  // namespace tp::test
