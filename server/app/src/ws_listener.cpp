// WebSocket listener: accepts on host:ws_port, one strand per connection, and remembers the
// connections so that stop() can close them. Accept errors are retried (see accept()).
#include <algorithm>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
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

  // One accept at a time, for ever: an error (EMFILE/ENFILE when descriptors run out,
  // ECONNABORTED, ENOBUFS...) leaves the pending connection in the kernel's queue; the loop waits
  // and tries again, backing off from 10 ms to 1 s, and /ready says it is not accepting
  // meanwhile. Past --max-ws-connections a new connection is closed at once.
  void accept() {
    if (stopped) return;
    acceptor.async_accept(net::make_strand(io), [this](beast::error_code ec, tcp::socket socket) {
      if (stopped || !acceptor.is_open()) return;
      if (ec) return retry_later(ec);
      if (backoff.count() > 0) log_event("info", "ws_accept_recovered");
      backoff = std::chrono::milliseconds(0);
      accept_failing = false;
      std::size_t open_now = 0;
      {
        std::lock_guard lock(mutex);
        std::erase_if(open, [](const auto& w) { return w.expired(); });
        open_now = open.size();
      }
      if (open_now >= options.max_ws_connections) {
        beast::error_code ignored;
        socket.close(ignored);
        refused.fetch_add(1);
        return accept();
      }
      auto connection = std::make_shared<WsConnection>(std::move(socket), context);
      {
        std::lock_guard lock(mutex);
        open.push_back(connection);
      }
      connection->start();
      accept();
    });
  }

  void retry_later(const beast::error_code& ec) {
    if (backoff.count() == 0) {
      log_event("error", "ws_accept_failed", {{"error", ec.message()}});
      backoff = std::chrono::milliseconds(10);
    } else {
      backoff = std::min(backoff * 2, std::chrono::milliseconds(1000));
    }
    accept_failing = true;
    retry.expires_after(backoff);
    retry.async_wait([this](beast::error_code e) {
      if (!e) accept();
    });
  }

  const ServerOptions& options;
  std::atomic<std::size_t> connections{0};
  WsContext context;
  net::io_context io;
  tcp::acceptor acceptor{io};
  net::steady_timer retry{io};
  std::chrono::milliseconds backoff{0};  // accept handlers only (one at a time)
  std::atomic<bool> accept_failing{false};
  std::atomic<std::size_t> refused{0};
  std::vector<std::thread> threads;
  std::mutex mutex;
  std::vector<std::weak_ptr<WsConnection>> open;
  std::atomic<bool> stopped{false};
  std::atomic<bool> listening{false};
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
  impl_->listening = true;
  impl_->accept();
  for (int i = 0; i < impl_->options.ws_threads; ++i) {
    impl_->threads.emplace_back([this] {
      // An exception out of a handler (bad_alloc...) ends that handler only: run again.
      for (;;) {
        try {
          impl_->io.run();
          return;
        } catch (const std::exception& e) {
          log_event("error", "ws_io_exception", {{"what", e.what()}});
        }
      }
    });
  }
}

void WsServer::stop() {
  if (impl_->stopped) return;
  impl_->stopped = true;
  net::post(impl_->io, [this] {
    beast::error_code ignored;
    impl_->acceptor.close(ignored);
    impl_->retry.cancel();
  });
  impl_->listening = false;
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

bool WsServer::listening() const { return impl_->listening.load(); }

bool WsServer::accepting() const {
  return impl_->listening.load() && !impl_->accept_failing.load();
}

std::size_t WsServer::refused_connections() const { return impl_->refused.load(); }

unsigned short WsServer::port() const {
  beast::error_code ec;
  return impl_->acceptor.local_endpoint(ec).port();
}

}  // namespace tp::server
