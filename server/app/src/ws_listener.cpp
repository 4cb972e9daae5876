// WebSocket listener: accepts on host:ws_port, one strand per connection, and remembers the
// connections so that stop() can close them.
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "log.h"
#include "ws_server.h"
#include "ws_session.h"

namespace tp::server {

struct WsServer::Impl {
  Impl(Service& service, Metrics& metrics, const ServerOptions& server_options)
      : options(server_options), context{service, metrics, server_options, connections} {}

  void accept() {
    acceptor.async_accept(net::make_strand(io), [this](beast::error_code ec, tcp::socket socket) {
      if (ec) return;  // stopped
      auto connection = std::make_shared<WsConnection>(std::move(socket), context);
      {
        std::lock_guard lock(mutex);
        std::erase_if(open, [](const auto& w) { return w.expired(); });
        open.push_back(connection);
      }
      connection->start();
      accept();
    });
  }

  const ServerOptions& options;
  std::atomic<std::size_t> connections{0};
  WsContext context;
  net::io_context io;
  tcp::acceptor acceptor{io};
  std::vector<std::thread> threads;
  std::mutex mutex;
  std::vector<std::weak_ptr<WsConnection>> open;
  bool stopped = false;
};

WsServer::WsServer(Service& service, Metrics& metrics, const ServerOptions& options)
    : impl_(std::make_unique<Impl>(service, metrics, options)) {}

WsServer::~WsServer() { stop(); }

void WsServer::start() {
  beast::error_code ec;
  const auto address = net::ip::make_address(impl_->options.host, ec);
  if (ec) throw std::runtime_error("bad --host " + impl_->options.host);
  const tcp::endpoint endpoint(address, static_cast<unsigned short>(impl_->options.ws_port));
  impl_->acceptor.open(endpoint.protocol(), ec);
  if (!ec) impl_->acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) impl_->acceptor.bind(endpoint, ec);
  if (!ec) impl_->acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) {
    throw std::runtime_error("cannot listen on " + impl_->options.host + ":" +
                             std::to_string(impl_->options.ws_port) + ": " + ec.message());
  }
  impl_->accept();
  for (int i = 0; i < impl_->options.ws_threads; ++i) {
    impl_->threads.emplace_back([this] { impl_->io.run(); });
  }
}

void WsServer::stop() {
  if (impl_->stopped) return;
  impl_->stopped = true;
  net::post(impl_->io, [this] {
    beast::error_code ignored;
    impl_->acceptor.close(ignored);
  });
  std::vector<std::shared_ptr<WsConnection>> open;
  {
    std::lock_guard lock(impl_->mutex);
    for (auto& w : impl_->open) {
      if (auto c = w.lock()) open.push_back(std::move(c));
    }
  }
  for (auto& c : open) c->shutdown();
  // Give the close handshakes a moment, then stop the loop.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  impl_->io.stop();
  for (auto& t : impl_->threads) {
    if (t.joinable()) t.join();
  }
}

std::size_t WsServer::connections() const { return impl_->connections.load(); }

unsigned short WsServer::port() const {
  beast::error_code ec;
  return impl_->acceptor.local_endpoint(ec).port();
}

}  // namespace tp::server
