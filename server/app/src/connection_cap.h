// ConnectionCap: cpp-httplib's task queue for HTTP connections, with a cap on open ones
// (--max-http-connections). cpp-httplib 0.11 gives each accepted connection to its task queue,
// whose stock ThreadPool queues without bound; this one counts the connections queued or
// served by the --http-threads pool, and hands a connection past the cap to one shedding
// thread instead, on which every request is answered 503 server_busy with Connection: close
// (the pre-routing handler asks shedding(), body_limits.cpp) without reading its body.
// The cap bounds the memory and the queueing delay of accepted connections; a client that
// holds a connection open without sending (slowloris) holds a pool thread for --read-timeout.
#pragma once

#include <httplib.h>

#include <atomic>
#include <cstddef>
#include <functional>

namespace tp::server {

class ConnectionCap : public httplib::TaskQueue {
 public:
  // `open` and `shed` are counters the owner reads (gauges): open connections, shed ones.
  ConnectionCap(std::size_t threads, std::size_t max_connections, std::atomic<std::size_t>& open,
                std::atomic<std::size_t>& shed);

  void enqueue(std::function<void()> fn) override;
  void shutdown() override;

  // Whether the calling thread serves a connection past the cap.
  static bool shedding();

 private:
  httplib::ThreadPool pool_;
  httplib::ThreadPool shedder_;
  const std::size_t max_;
  std::atomic<std::size_t>& open_;
  std::atomic<std::size_t>& shed_;
};

}  // namespace tp::server
