// tensepose-server: posing sessions over HTTP (cpp-httplib) and WebSocket (Beast).
// Wiring only: flags, the service, the two transports, and a graceful stop on SIGTERM/SIGINT
// (stop accepting, close WebSockets, finish frame jobs, save unsaved poses).
// Project headers (Eigen) first: httplib.h pulls in <resolv.h>, whose `_res` macro breaks Eigen.
#include "http_routes.h"
#include "log.h"
#include "server_options.h"
#include "service.h"
#include "ws_server.h"

#include <httplib.h>
#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <thread>

int main(int argc, char** argv) {
  using namespace tp::server;
  std::string message;
  int exit_code = 0;
  auto options = parse_server_options(argc, argv, message, exit_code);
  if (!options) {
    std::fputs(message.c_str(), exit_code == 0 ? stdout : stderr);
    return exit_code;
  }

  // Signals are taken by sigwait below; every thread started from here inherits the mask.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  signal(SIGPIPE, SIG_IGN);

  try {
    Metrics metrics;
    Service service(options->service, metrics);
    const std::size_t restored = service.restore();
    WsServer ws(service, metrics, *options);
    metrics.set_gauges([&service] { return static_cast<double>(service.session_count()); },
                       [&ws] { return static_cast<double>(ws.connections()); });
    httplib::Server http;
    configure_http(http, service, metrics, *options);
    if (!http.bind_to_port(options->host.c_str(), options->port)) {
      log_event("error", "listen_failed", {{"host", options->host}, {"port", options->port}});
      return 1;
    }
    ws.start();
    std::thread http_thread([&http] { http.listen_after_bind(); });
    log_event("info", "listening",
              {{"host", options->host},
               {"port", options->port},
               {"ws_port", options->ws_port},
               {"data", options->service.data_dir},
               {"restored_sessions", restored}});

    int received = 0;
    sigwait(&signals, &received);
    log_event("info", "shutdown", {{"signal", received}});
    http.stop();
    http_thread.join();
    ws.stop();
    service.shutdown();
    log_event("info", "stopped");
  } catch (const std::exception& e) {
    log_event("error", "fatal", {{"what", e.what()}});
    return 1;
  }
  return 0;
}
