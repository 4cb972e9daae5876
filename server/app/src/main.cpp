// tensepose-server: posing sessions over HTTP (cpp-httplib) and WebSocket (Beast).
// Wiring only: flags, the service, the two transports (bound before the stored sessions load:
// service_restore.cpp), their liveness (an HTTP accept loop that cpp-httplib ends on an accept
// error is bound and started again), SIGHUP (reopen the log file) and the drain on
// SIGTERM/SIGINT: not ready at once, --drain-grace seconds of service, then stop accepting,
// close WebSockets (1001), finish frame jobs, save unsaved poses, write the queued log lines;
// all within --drain-timeout, else exit(1).
// Project headers (Eigen) first: httplib.h pulls in <resolv.h>, whose `_res` macro breaks Eigen.
#include "http_routes.h"
#include "log.h"
#include "process_stats.h"
#include "server_options.h"
#include "server_state.h"
#include "service.h"
#include "ws_server.h"

#include <httplib.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <thread>

namespace {

using namespace tp::server;

// The process-wide gauges of /metrics: sessions, connections, memory, descriptors, queues.
void add_process_gauges(Metrics& metrics, Service& service, WsServer& ws) {
  metrics.set_gauges([&service] { return static_cast<double>(service.session_count()); },
                     [&ws] { return static_cast<double>(ws.connections()); });
  metrics.add_gauge("tensepose_resident_memory_bytes", "resident set size of the process",
                    [] { return static_cast<double>(resident_memory_bytes()); });
  metrics.add_gauge("tensepose_open_fds", "open file descriptors of the process",
                    [] { return static_cast<double>(open_file_descriptors()); });
  metrics.add_gauge("tensepose_restore_pending_sessions", "stored sessions not loaded yet",
                    [&service] { return static_cast<double>(service.restore_pending()); });
  metrics.add_gauge("tensepose_memory_budget_used_bytes",
                    "estimated bytes of the sessions in memory (--memory-budget-mb)",
                    [&service] { return static_cast<double>(service.budget_used()); });
  metrics.add_gauge("tensepose_log_dropped_lines",
                    "log lines dropped since start because the log queue was full",
                    [] { return static_cast<double>(log_dropped_lines()); });
  metrics.add_gauge("tensepose_worker_queue_depth", "frame jobs waiting for a worker",
                    [&service] { return static_cast<double>(service.worker_queue_depth()); });
  metrics.add_gauge("tensepose_worker_job_exceptions",
                    "worker jobs that ended with an exception since start",
                    [&service] { return static_cast<double>(service.worker_failures()); });
  metrics.add_gauge("tensepose_ws_refused_connections",
                    "WebSocket connections closed at accept (--max-ws-connections) since start",
                    [&ws] { return static_cast<double>(ws.refused_connections()); });
}

// SIGTERM/SIGINT: not ready at once, --drain-grace seconds of service, then stop accepting,
// close WebSockets (1001), finish frame jobs and save poses; past --drain-timeout, exit(1).
void drain(const ServerOptions& options, ServerState& state, std::atomic<bool>& stopping,
           httplib::Server& http, std::thread& http_thread, WsServer& ws, Service& service) {
  state.draining = true;
  std::thread([timeout = options.drain_timeout_s] {
    std::this_thread::sleep_for(std::chrono::seconds(timeout));
    log_event("error", "drain_timeout", {{"seconds", timeout}});
    flush_log(std::chrono::seconds(1));
    ::_exit(1);
  }).detach();
  std::this_thread::sleep_for(std::chrono::seconds(options.drain_grace_s));
  stopping = true;
  http.stop();
  http_thread.join();
  ws.stop();
  service.shutdown();
}

}  // namespace

int main(int argc, char** argv) {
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
  sigaddset(&signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  signal(SIGPIPE, SIG_IGN);

  try {
    set_log_file(options->log_file);
    Metrics metrics;
    Service service(options->service, metrics);
    const std::size_t stored = service.index_stored();
    WsServer ws(service, metrics, *options);
    ServerState state;
    state.ws_listening = [&ws] { return ws.listening(); };
    state.ws_accepting = [&ws] { return ws.accepting(); };
    add_process_gauges(metrics, service, ws);
    httplib::Server http;
    configure_http(http, service, metrics, *options, state);
    if (!http.bind_to_port(options->host.c_str(), options->port)) {
      log_event("error", "listen_failed", {{"host", options->host}, {"port", options->port}});
      flush_log(std::chrono::seconds(2));
      return 1;
    }
    ws.start();
    service.start_restore();  // after binding: /health answers while stored sessions load
    std::atomic<bool> stopping{false};
    std::thread http_thread([&] {
      while (!stopping) {
        state.http_listening = true;
        http.listen_after_bind();
        state.http_listening = false;
        if (stopping) break;
        log_event("error", "http_listener_stopped");
        while (!stopping && !http.bind_to_port(options->host.c_str(), options->port)) {
          std::this_thread::sleep_for(std::chrono::seconds(1));
        }
      }
    });
    log_event("info", "listening",
              {{"host", options->host},
               {"port", options->port},
               {"ws_port", options->ws_port},
               {"data", options->service.data_dir},
               {"store", options->service.store_url.empty() ? "sqlite" : "postgresql"},
               {"replica", options->service.replica_id},
               {"stored_sessions", stored}});

    int received = 0;
    while (sigwait(&signals, &received) == 0 && received == SIGHUP) {
      reopen_log();
      log_event("info", "log_reopened");
    }
    log_event("info", "shutdown", {{"signal", received}});
    drain(*options, state, stopping, http, http_thread, ws, service);
    log_event("info", "stopped");
  } catch (const std::exception& e) {
    log_event("error", "fatal", {{"what", e.what()}});
    flush_log(std::chrono::seconds(2));
    return 1;
  }
  flush_log(std::chrono::seconds(2));
  return 0;
}
